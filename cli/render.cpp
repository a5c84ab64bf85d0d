// `amm render`: a test episode as a figure, video, trace or browser viewer.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "app/cli_env.h"
#include "cli/command.h"
#include "config/method.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/text.h"
#include "experiment/experiment.h"
#include "figures/episode_viewer.h"
#include "figures/experiment_figures.h"
#include "render/figure_file.h"
#include "render/video.h"

namespace amm::cli {

namespace {

namespace fs = std::filesystem;

// --video: the extension chooses the container (and so the codecs tried).
std::vector<VideoCodec> video_codecs_for(const std::string& path) {
  // .mp4: H.264, then VP9/.webm, then MJPG/.avi; .webm: VP9, VP8, then MJPG/.avi; .avi: MJPG.
  std::vector<VideoCodec> codecs = video_codecs_for_extension(fs::path(path).extension().string());
  if (codecs.empty())
    throw UsageError("--video " + path +
                     ": expected a .mp4, .webm or .avi file name (the extension chooses the container)");
  return codecs;
}

std::vector<int> parse_steps(const std::string& text) {
  std::vector<int> steps;
  for (auto part : split(text, ',')) {
    const auto v = parse_int(part);
    if (!v || *v < 0 || *v > 1000000) throw UsageError("--steps: expected step numbers like 1,4,6, got '" + text + "'");
    steps.push_back(static_cast<int>(*v));
  }
  return steps;
}

struct RenderArgs {
  std::string scenario, layout;
  std::string episode = "test:0", method = "lmd_rrt_axis_origin", models, steps, png, figure, format, video, size,
              trace, html;
  bool rays = false;
};

// --figure FILE [--format F] or --png FILE (the same as --figure FILE --format png): the
// figure's file and format (render/figure_file.h: a given format decides, and must not
// contradict a .png/.svg/.pdf extension; else the extension decides).
std::optional<std::pair<std::string, FigureFormat>> figure_output(const RenderArgs& a) {
  if (!a.png.empty() && !a.figure.empty()) throw UsageError("--png and --figure: give one of the two");
  if (!a.format.empty() && a.png.empty() && a.figure.empty()) throw UsageError("--format: give --figure FILE too");
  if (!a.png.empty()) {
    if (!a.format.empty() && a.format != "png")
      throw UsageError("--format " + a.format + " contradicts --png (use --figure FILE --format " + a.format + ")");
    return std::make_pair(a.png, figure_format(a.png, "png"));
  }
  if (a.figure.empty()) return std::nullopt;
  return std::make_pair(a.figure, figure_format(a.figure, a.format));
}

int cmd_render(const std::string& scenario, const std::string& layout, const RenderArgs& a, const Common& c) {
  const Scenario s = load(scenario, c);
  const LayoutDef& l = pick_layout(s, layout);
  const EnvRef ref = parse_env_ref(a.episode, s.domain_shift, "--episode");
  if (ref.kind != EnvRef::Test) throw UsageError("--episode: expected test:K, got '" + a.episode + "'");
  // A registered method, or a transfer NAME@LAYOUT of this scenario (config/method.h).
  const MethodName name = split_method(a.method);
  const MethodSpec* base = find_method_spec(name.base);
  std::vector<std::string> layout_names;
  for (const LayoutDef& x : s.layouts) layout_names.push_back(x.name);
  if (!base || (a.method.find('@') != std::string::npos && !transfer_error(a.method, layout_names).empty()))
    throw UsageError("--method: unknown method '" + a.method +
                     "' (a registered method, or NAME@LAYOUT: a learned method and a layout of the scenario, or "
                     "several joined by '+')");
  const auto figure = figure_output(a);
  if (!figure && a.video.empty() && a.trace.empty() && a.html.empty())
    throw UsageError(
        "nothing to write: give --figure FILE (or --png FILE), --video FILE, --trace FILE and/or --html FILE");
  check_models_dir(a.models);
  // Outputs are checked before the episode is replayed (which may train a model).
  if (figure) check_output_path(figure->first, true);
  std::vector<VideoCodec> codecs;
  if (!a.video.empty()) {
    codecs = video_codecs_for(a.video);
    check_output_path(a.video, false);
  }
  if (!a.trace.empty()) check_output_path(a.trace, true);
  if (!a.html.empty()) check_output_path(a.html, true);
  EpisodeFigureDef fig;
  if (!a.steps.empty()) {
    fig.steps = parse_steps(a.steps);
    for (const int t : fig.steps) {
      if (t > s.episode.steps)
        throw UsageError("--steps: step " + std::to_string(t) +
                         " is past the episode's last step (episode.steps = " + std::to_string(s.episode.steps) + ")");
    }
  }
  fig.show_rays = a.rays;
  int width = 0, height = 0;
  if (!a.size.empty()) {
    const auto parts = split(a.size, 'x');
    const auto w = parts.size() == 2 ? parse_int(parts[0]) : std::nullopt;
    const auto h = parts.size() == 2 ? parse_int(parts[1]) : std::nullopt;
    if (!w || !h || *w < 64 || *h < 64 || *w > 8192 || *h > 8192) {
      throw UsageError("--size: expected WxH in pixels (64..8192), got '" + a.size + "'");
    }
    width = static_cast<int>(*w);
    height = static_cast<int>(*h);
  }
  // --models DIR: a model trained because DIR had none that matches is kept there, so the
  // next render reuses it (checked before training: experiment/models.h).
  RunOptions options{c.threads, "", a.models};
  options.keep_in_models_dir = !a.models.empty();
  const EpisodeRecord record = record_test_episode(s, l, a.method, ref.index, options);
  const EpisodeHistory input = episode_figure_history(s, l, record);
  {
    // The caption names this episode; steps and rays as asked.
    const EpisodeFigureDef named = episode_figure_def(s, l, record);
    fig.caption = named.caption;
  }
  if (!a.trace.empty()) {
    write_file_atomic(a.trace, episode_trace_csv(record));
    if (!c.quiet) std::fprintf(stderr, "wrote %s\n", a.trace.c_str());
  }
  if (!a.html.empty()) {
    // The browser viewer, from the very record the trace is written from.
    EpisodeViewerDef view;
    view.method_label = method_display(a.method);
    view.orf_range = s.robot.orf.max_range;
    view.success_radius = s.localization.success_radius;
    write_file_atomic(a.html, episode_viewer_html(record, view));
    if (!c.quiet)
      std::fprintf(stderr, "wrote %s (open it in a browser; it loads nothing from the network)\n", a.html.c_str());
  }
  if (figure) {
    if (width > 0) {
      // The figure (frames, legend, caption) fits in WxH: square frames, `columns` per row.
      const int frames = static_cast<int>(episode_figure_steps(input, fig).size());
      const int cols = std::max(1, std::min(fig.columns, frames));
      const int rows = std::max(1, (frames + cols - 1) / cols);
      fig.frame_size = std::max(64, std::min(width / cols, height / rows));
      while (fig.frame_size > 64 && episode_figure_size(input, fig).y > height) fig.frame_size -= 4;
    }
    const auto canvas = make_figure_canvas(figure->second);
    draw_episode_figure(*canvas, input, fig);
    write_figure(*canvas, figure->second, figure->first);
    if (!c.quiet) std::fprintf(stderr, "wrote %s\n", figure->first.c_str());
  }
  if (!a.video.empty()) {
    VideoDef vd;
    vd.codecs = codecs;
    vd.frame.show_rays = a.rays;
    if (width > 0) vd.frame_size = std::min(width, height);
    const VideoResult v = write_episode_video(a.video, input, vd);
    if (!c.quiet) {
      std::fprintf(stderr, "wrote %s (%d frames, %dx%d, codec %s '%s'%s)\n", v.path.c_str(), v.frames, v.width,
                   v.height, v.codec.c_str(), v.fourcc.c_str(), v.fallback ? ", a fallback" : "");
    }
  }
  return 0;
}

}  // namespace

Command add_render(CLI::App& app, Common& c) {
  auto a = std::make_shared<RenderArgs>();
  Command cmd;
  cmd.app = app.add_subcommand("render",
                               "Draw a test episode: a figure like Fig. 3 (PNG, SVG or PDF), a video (H.264 MP4), "
                               "a trace (CSV) and/or a browser viewer (HTML)");
  cmd.app->add_option("scenario", a->scenario, "Scenario file")->required();
  cmd.app->add_option("--episode", a->episode, "test:K")->capture_default_str();
  cmd.app->add_option("--method", a->method, "Method")->capture_default_str();
  cmd.app->add_option("--layout", a->layout, "Layout name (default: the scenario's first)");
  cmd.app->add_option("--models", a->models,
                      "Use trained models from this folder (trained when missing, and kept there)");
  cmd.app->add_option("--steps", a->steps, "Steps of the figure's frames, e.g. 1,4,6,9,19,26,28,29,31");
  cmd.app->add_option("--figure", a->figure,
                      "Episode figure to write: PNG, SVG or PDF (--format, else the extension, chooses)");
  cmd.app->add_option("--format", a->format, "png, svg or pdf: the --figure file's format");
  cmd.app->add_option("--png", a->png, "Episode figure to write as PNG (--figure FILE --format png)");
  cmd.app->add_option("--video", a->video,
                      "Episode video to write: .mp4 (H.264; else VP9 .webm, else Motion-JPEG .avi), .webm or .avi");
  cmd.app->add_option("--size", a->size, "WxH: the figure fits in it; video frames are min(W,H) square");
  cmd.app->add_flag("--rays", a->rays, "Draw the rays of each frame's step");
  cmd.app->add_option("--trace", a->trace,
                      "Episode trace to write (CSV per step: pose, move, new poles, detected, localized)");
  cmd.app->add_option("--html", a->html,
                      "Episode viewer to write: one self-contained HTML page that plays the episode step by step");
  add_common(cmd.app, c);
  cmd.run = [a, &c](Executor&) { return cmd_render(a->scenario, a->layout, *a, c); };
  return cmd;
}

}  // namespace amm::cli
