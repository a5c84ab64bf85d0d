#include "figures/experiment_figures.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "config/method.h"
#include "core/cancel.h"
#include "core/progress.h"
#include "core/text.h"
#include "render/canvas.h"
#include "render/figure_file.h"
#include "render/image.h"
#include "render/video.h"

namespace amm {

namespace {

// The layout's line, for the road and the rectangle (their poles stand 0..spacing m
// apart along it, too close to draw one by one in a 200 m window).
void set_geometry(ResultColumn& col, const LayoutDef& layout) {
  const std::string apart = "poles 0-" + format_fixed(layout.spacing, layout.spacing < 1 ? 2 : 0) + " m apart";
  if (layout.type == LayoutType::Road) {
    col.geometry = {layout.road_start, {layout.road_end_x, layout.road_start.y}};
    col.geometry_closed = false;
  } else if (layout.type == LayoutType::Rectangular) {
    const Vec2 a = layout.rect_min, b = layout.rect_max;
    col.geometry = {a, {b.x, a.y}, b, {a.x, b.y}};
    col.geometry_closed = true;
  } else {
    return;
  }
  col.geometry_hide_m = 0.05;
  col.geometry_label = "Road / rectangle line: " + apart + " on every map";
}

}  // namespace

std::string interval_caption(const ExperimentResult& result) {
  if (result.seeds.size() < 2) return "n = 1, no interval";
  return "mean of " + std::to_string(result.seeds.size()) + " seeds, 95 % bootstrap interval";
}

const char* const kFigureNames =
    "LMD: local map descriptor; ICS: invariant coordinate system (adjust axis, axis+origin); RRF: reciprocal-rank "
    "features; NNQL: nearest-neighbour Q-learning; RRT: reciprocal rank transfer, the paper's VPR-to-NBV knowledge "
    "transfer (not a rapidly-exploring random tree).";

ResultFigureDef result_figure_def(const Scenario& s, const ExperimentResult& result) {
  ResultFigureDef def;
  const std::size_t n = result.seeds.size();
  const std::string episodes = std::to_string(s.domain_shift.test_environments) + " test episodes";
  def.title = s.name + ": mean of " + std::to_string(n) + (n == 1 ? " seed" : " seeds") + " x " + episodes +
              (n == 1 ? " (n = 1 seed: no interval)" : ", shaded: 95 % bootstrap interval over the seeds");
  def.caption =
      "Top: the a-priori environment map, the target environment (test episode 0) and two dummy "
      "environments (candidate maps that are not the robot's) inside the window. Middle: the environment's "
      "poles detected by step t. Bottom: test episodes localized at step t. " +
      std::string(kFigureNames);
  if (result.seeds.size() < 2) def.x_label += " (" + interval_caption(result) + ")";
  return def;
}

ResultFigureInput result_figure_input(const Scenario& s, const ExperimentResult& result) {
  ResultFigureInput in;
  for (const LayoutDef& layout : s.layouts) {
    ResultColumn col;
    col.title = upper_case(layout.name);
    const EnvironmentSet envs = make_environment_set(s, layout);
    const Box b = envs.prototype().bounds();
    const Vec2 c{(b.lo.x + b.hi.x) / 2, (b.lo.y + b.hi.y) / 2};
    // The layout and 20 m around it (the rectangle's sides inside the frame), at most 240 m
    // across (the road: a portion).
    const double half = std::min(120.0, std::max(b.hi.x - b.lo.x, b.hi.y - b.lo.y) / 2 + 20.0);
    col.view = {{c.x - half, c.y - half}, {c.x + half, c.y + half}};
    set_geometry(col, layout);
    const std::vector<int> maps = candidate_maps(s, envs, layout_seed(s, layout), 0);
    col.map = envs.train(maps[0]).map.positions();
    col.target = envs.test(0).map.positions();
    if (maps.size() > 1) col.dummy1 = envs.train(maps[1]).map.positions();
    if (maps.size() > 2) col.dummy2 = envs.train(maps[2]).map.positions();
    // One seed has no interval: no band (the title says so).
    const bool bands = result.seeds.size() > 1;
    const std::vector<double> none;
    for (const MethodCurve& curve : result.curves) {
      if (curve.layout != layout.name) continue;
      const MethodSpec& spec = method_spec(curve.method);
      const std::string label = method_display(curve.method);
      col.detected.push_back({label, curve.detected_pct, std::nullopt, bands ? curve.detected_lo : none,
                              bands ? curve.detected_hi : none, spec.reference});
      col.localized.push_back({label, curve.localization_pct, std::nullopt, bands ? curve.localization_lo : none,
                               bands ? curve.localization_hi : none, spec.reference});
    }
    in.columns.push_back(std::move(col));
  }
  return in;
}

EpisodeHistory episode_figure_history(const Scenario& s, const LayoutDef& layout, const EpisodeRecord& record) {
  EpisodeHistory h = record.history;
  // The robot's own estimate: its local-map frame is the odometry frame, whose origin is
  // the start pose (as the trace's frame_* columns).
  h.estimated.clear();
  if (!record.steps.empty()) {
    const Pose2 start = record.steps.front().pose;
    for (const EpisodeStep& step : record.steps) h.estimated.push_back(start.compose(step.local));
  }
  const EnvironmentSet envs = make_environment_set(s, layout);
  const std::vector<int> maps = candidate_maps(s, envs, layout_seed(s, layout), record.test_index);
  h.dummy_poles.clear();
  for (std::size_t m = 1; m < maps.size(); ++m) {
    const std::vector<Vec2> poles = envs.train(maps[m]).map.positions();
    h.dummy_poles.insert(h.dummy_poles.end(), poles.begin(), poles.end());
  }
  return h;
}

EpisodeFigureDef episode_figure_def(const Scenario& s, const LayoutDef& layout, const EpisodeRecord& record) {
  EpisodeFigureDef def;
  def.caption = s.name + ", layout " + layout.name + ", test episode " + std::to_string(record.test_index) + ", " +
                method_display(record.method) +
                ". Frames follow the robot (80 m windows); hypotheses are robot poses on the a-priori "
                "map, the dummy-map poles those of the " +
                std::to_string(s.localization.dummy_maps) +
                " other candidate maps that stand where this environment has no pole. " + kFigureNames;
  return def;
}

RunFigures write_run_figures(const std::string& dir, const Scenario& s, const ExperimentResult& result,
                             const RunOptions& options) {
  RunFigures out;
  auto canvas = make_canvas();
  std::unique_ptr<Canvas> vector_canvas;
  const ResultFigureInput fig = result_figure_input(s, result);
  const ResultFigureDef def = result_figure_def(s, result);
  for (FigureFormat f : {FigureFormat::png, FigureFormat::svg, FigureFormat::pdf}) {
    if (f != FigureFormat::png && !vector_canvas) vector_canvas = make_figure_canvas(f);
    Canvas& c = f == FigureFormat::png ? *canvas : *vector_canvas;
    draw_result_figure(c, fig, def);
    const std::string path = dir + "/fig5." + figure_format_name(f);
    write_figure(c, f, path);
    out.files.push_back(path);
  }
  const int episodes = std::min(s.output.episodes, s.domain_shift.test_environments);
  if (episodes <= 0) return out;
  std::filesystem::create_directories(dir + "/episodes");
  ProgressBar bar("figures and videos", s.layouts.size() * s.methods.size() * static_cast<std::size_t>(episodes));
  for (const LayoutDef& layout : s.layouts) {
    for (const std::string& method : s.methods) {
      for (int k = 0; k < episodes; ++k) {
        throw_if_cancelled();
        const EpisodeRecord record = record_test_episode(s, layout, method, k, options);
        const EpisodeHistory input = episode_figure_history(s, layout, record);
        const std::string stem = dir + "/episodes/" + layout.name + "__" + method + "__test" + std::to_string(k);
        write_png(render_episode_figure(input, episode_figure_def(s, layout, record), canvas.get()), stem + ".png");
        out.files.push_back(stem + ".png");
        const VideoResult video = write_episode_video(stem + ".mp4", input, VideoDef{}, canvas.get());
        out.files.push_back(video.path);
        if (video.fallback) out.notes.push_back(video.path + ": codec " + video.fourcc + " (fallback)");
        bar.advance();
      }
    }
  }
  bar.finish();
  return out;
}

}  // namespace amm
