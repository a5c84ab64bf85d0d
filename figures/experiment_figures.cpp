#include "figures/experiment_figures.h"

#include <algorithm>
#include <cctype>

#include <filesystem>

#include "core/cancel.h"
#include "core/progress.h"
#include "config/method.h"
#include "render/canvas.h"
#include "render/image.h"
#include "render/video.h"

namespace amm {

namespace {

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}
}  // namespace

std::string interval_caption(const ExperimentResult& result) {
  if (result.seeds.size() < 2) return "n = 1, no interval";
  return "mean of " + std::to_string(result.seeds.size()) + " seeds, 95 % bootstrap interval";
}

ResultFigureDef result_figure_def(const ExperimentResult& result) {
  ResultFigureDef def;
  if (result.seeds.size() < 2) def.x_label += " (" + interval_caption(result) + ")";
  return def;
}

ResultFigureInput result_figure_input(const Scenario& s, const ExperimentResult& result) {
  ResultFigureInput in;
  const bool one = result.seeds.size() < 2;
  for (const LayoutDef& layout : s.layouts) {
    ResultColumn col;
    col.title = upper(layout.name);
    const EnvironmentSet envs = make_environment_set(s, layout);
    const Box b = envs.prototype().bounds();
    const Vec2 c{(b.lo.x + b.hi.x) / 2, (b.lo.y + b.hi.y) / 2};
    const double half = std::min(100.0, std::max(b.hi.x - b.lo.x, b.hi.y - b.lo.y) / 2 + 20.0);
    col.view = {{c.x - half, c.y - half}, {c.x + half, c.y + half}};
    const std::vector<int> maps = candidate_maps(s, envs, layout_seed(s, layout), 0);
    col.map = envs.train(maps[0]).map.positions();
    col.target = envs.test(0).map.positions();
    if (maps.size() > 1) col.dummy1 = envs.train(maps[1]).map.positions();
    if (maps.size() > 2) col.dummy2 = envs.train(maps[2]).map.positions();
    for (const MethodCurve& curve : result.curves) {
      if (curve.layout != layout.name) continue;
      const MethodSpec& spec = method_spec(curve.method);
      // One replicate: no band (lo = hi = mean says nothing), and the title says why.
      const auto band = [one](const std::vector<double>& v) { return one ? std::vector<double>{} : v; };
      col.detected.push_back({spec.display, curve.detected_pct, std::nullopt, band(curve.detected_lo),
                              band(curve.detected_hi), spec.reference});
      col.localized.push_back({spec.display, curve.localization_pct, std::nullopt, band(curve.localization_lo),
                               band(curve.localization_hi), spec.reference});
    }
    in.columns.push_back(std::move(col));
  }
  return in;
}

RunFigures write_run_figures(const std::string& dir, const Scenario& s, const ExperimentResult& result,
                             const RunOptions& options) {
  RunFigures out;
  auto canvas = make_canvas();
  write_png(render_result_figure(result_figure_input(s, result), result_figure_def(result), canvas.get()),
            dir + "/fig5.png");
  out.files.push_back(dir + "/fig5.png");
  const int episodes = std::min(s.output.episodes, s.domain_shift.test_environments);
  if (episodes <= 0) return out;
  std::filesystem::create_directories(dir + "/episodes");
  ProgressBar bar("figures and videos", s.layouts.size() * s.methods.size() * static_cast<std::size_t>(episodes));
  for (const LayoutDef& layout : s.layouts) {
    for (const std::string& method : s.methods) {
      for (int k = 0; k < episodes; ++k) {
        throw_if_cancelled();
        const EpisodeRecord record = record_test_episode(s, layout, method, k, options);
        const EpisodeHistory& input = record.history;
        const std::string stem = dir + "/episodes/" + layout.name + "__" + method + "__test" + std::to_string(k);
        write_png(render_episode_figure(input, EpisodeFigureDef{}, canvas.get()), stem + ".png");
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
