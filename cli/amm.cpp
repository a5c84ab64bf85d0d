// The `amm` command-line program: argument parsing and calls into the libraries below.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <new>
#include <optional>
#include <string_view>

#include "app/cli_env.h"
#include "app/localizer_cli.h"
#include "bench/bench.h"
#include "cluster/executor.h"
#include "cluster/work_split.h"
#include "config/limits.h"
#include "config/method.h"
#include "core/atomic_file.h"
#include "core/cancel.h"
#include "core/error.h"
#include "core/progress.h"
#include "core/text.h"
#include "experiment/experiment.h"
#include "figures/episode_viewer.h"
#include "figures/experiment_figures.h"
#include "figures/sweep_figures.h"
#include "matching/localizer.h"
#include "perception/perception.h"
#include "render/figure_file.h"
#include "render/image.h"
#include "render/video.h"
#include "sim/layout.h"
#include "sim/range_finder.h"
#include "sim/world.h"
#include "sweep/sweep.h"

namespace {

using namespace amm;
namespace fs = std::filesystem;

// "a, b, c" with `last` before the last name (", " or " or ").
std::string name_list(const std::vector<std::string>& names, const char* last) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i == 0 ? "" : i + 1 == names.size() ? last : ", ") + names[i];
  return out;
}

// Output folders are checked before any work: an existing folder we may write into, or
// a new path whose nearest existing ancestor is one.
void check_out_dir(const std::string& dir, const std::string& flag) {
  std::error_code ec;
  const fs::path p = fs::absolute(fs::path(dir), ec);
  if (ec) throw UsageError(flag + " " + dir + ": " + ec.message());
  fs::path a = p;
  while (!a.empty() && !fs::exists(a, ec)) {
    if (a == a.parent_path()) break;
    a = a.parent_path();
  }
  if (!fs::is_directory(a, ec)) throw UsageError(flag + " " + dir + ": " + a.string() + " is not a folder");
  if (::access(a.c_str(), W_OK | X_OK) != 0)
    throw UsageError(flag + " " + dir + ": cannot write in " + a.string() + ": " + std::strerror(errno));
}

// Every file `amm run` writes inside OUT, checked before any work: a top-level output
// must be a regular file or a new path (a FIFO, device or folder there would only fail
// at the end), and models/, stages/ and episodes/ folders (or new) whose outputs are
// regular files. Temporary files of runs that were killed (SIGKILL, a power cut) are
// removed here.
void check_run_outputs(const std::string& dir, bool figures) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return;  // a new folder: check_out_dir() checked its parent
  std::vector<std::string> files = {"scenario.yaml", "curves.csv", "curves_by_seed.csv", "comparisons.csv",
                                    "summary.json"};
  if (figures) files.insert(files.end(), {"fig5.png", "fig5.svg", "fig5.pdf"});
  for (const std::string& f : files) {
    const std::string p = dir + "/" + f;
    if (fs::exists(fs::symlink_status(p, ec))) check_output_path(p, false);
  }
  remove_stale_temp_files(dir);
  for (const char* sub : {"models", "stages", "episodes"}) {
    const std::string p = dir + "/" + sub;
    if (!fs::exists(fs::symlink_status(p, ec))) continue;
    if (!fs::is_directory(p, ec)) throw UsageError("--out " + dir + ": " + p + " is not a folder");
    if (::access(p.c_str(), W_OK | X_OK) != 0)
      throw UsageError("--out " + dir + ": cannot write in " + p + ": " + std::strerror(errno));
    remove_stale_temp_files(p);
    for (const auto& e : fs::directory_iterator(p, ec)) {
      const std::string name = e.path().filename().string();
      for (const char* ext : {".ammmodel", ".test.csv", ".png", ".mp4", ".webm", ".avi"}) {
        if (name.size() > std::strlen(ext) && name.ends_with(ext)) {
          check_output_path(e.path().string(), false);
          break;
        }
      }
    }
  }
}

// --video: the extension chooses the container (and so the codecs tried).
std::vector<VideoCodec> video_codecs_for(const std::string& path) {
  // .mp4: H.264, then VP9/.webm, then MJPG/.avi; .webm: VP9, VP8, then MJPG/.avi; .avi: MJPG.
  std::vector<VideoCodec> codecs = video_codecs_for_extension(fs::path(path).extension().string());
  if (codecs.empty())
    throw UsageError("--video " + path +
                     ": expected a .mp4, .webm or .avi file name (the extension chooses the container)");
  return codecs;
}

// --models: an existing folder (a file or a missing folder is an error, not ignored).
void check_models_dir(const std::string& dir) {
  if (dir.empty()) return;
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw UsageError("--models " + dir + ": no such folder");
  if (!fs::is_directory(dir, ec)) throw UsageError("--models " + dir + ": not a folder");
}

struct Common {
  std::vector<std::string> sets;
  int threads = 0;
  bool quiet = false;
};

void add_common(CLI::App* cmd, Common& c) {
  cmd->add_option("--set", c.sets, "Override one scenario value, KEY.PATH=VALUE (repeatable)");
}

Scenario load(const std::string& path, const Common& c) {
  return path.empty() ? builtin_scenario(c.sets) : load_scenario_file(path, c.sets);
}

int cmd_validate(const std::vector<std::string>& files, const Common& c) {
  int status = 0;
  for (const std::string& f : files) {
    try {
      if (is_sweep_file(f)) {
        const Sweep sweep = load_sweep_file(f, c.sets);  // every point's scenario loaded and checked
        std::cout << "ok " << f << " (sweep, " << sweep.points.size() << " points)\n";
        continue;
      }
      load_scenario_file(f, c.sets);
      std::cout << "ok " << f << "\n";
    } catch (const ScenarioError& e) {
      std::cerr << "amm: " << one_line(e.what()) << "\n";
      status = 2;
    }
  }
  return status;
}

int cmd_poles(const std::string& scenario, const std::string& env, const std::string& layout, const Common& c) {
  const Scenario s = load(scenario, c);
  const LayoutDef& l = pick_layout(s, layout);
  const EnvRef ref = parse_env_ref(env, s.domain_shift);
  const PoleMap map = resolve_env(make_environment_set(s, l), ref);
  std::string out = "pole,x,y\n";
  for (std::size_t i = 0; i < map.size(); ++i) {
    out += std::to_string(i) + "," + format_fixed(map.poles[i].x) + "," + format_fixed(map.poles[i].y) + "\n";
  }
  std::cout << out;
  return 0;
}

int cmd_scan(const std::string& scenario, const std::string& env, const std::string& pose_text,
             const std::string& layout, const Common& c) {
  const Scenario s = load(scenario, c);
  const LayoutDef& l = pick_layout(s, layout);
  const EnvRef ref = parse_env_ref(env, s.domain_shift);
  const Pose2 pose = parse_pose(pose_text);
  const Scan scan = scan_at(s, l, resolve_env(make_environment_set(s, l), ref), pose);
  std::string out = "ray,angle_deg,range,hit_x,hit_y,pole\n";
  for (int k = 0; k < scan.rays(); ++k) {
    const Vec2 e = scan.end_point(k);
    out += std::to_string(k) + "," + format_fixed(rad2deg(scan.angle(k))) + "," +
           format_fixed(scan.range[static_cast<std::size_t>(k)]) + "," + format_fixed(e.x) + "," + format_fixed(e.y) +
           "," + std::to_string(scan.pole[static_cast<std::size_t>(k)]) + "\n";
  }
  std::cout << out;
  return 0;
}

IcsMode parse_ics_mode(const std::string& text) {
  for (IcsMode m : {IcsMode::None, IcsMode::Axis, IcsMode::AxisOrigin}) {
    if (text == ics_mode_name(m)) return m;
  }
  throw UsageError("--ics: expected none, axis or axis+origin, got '" + text + "'");
}

int cmd_describe(const std::string& scenario, const std::string& env, const std::string& pose_text,
                 const std::string& layout, const std::string& ics, const Common& c) {
  const Scenario s = load(scenario, c);
  const LayoutDef& l = pick_layout(s, layout);
  const EnvRef ref = parse_env_ref(env, s.domain_shift);
  const Pose2 pose = parse_pose(pose_text);
  const IcsMode mode = parse_ics_mode(ics);
  const Scan scan = scan_at(s, l, resolve_env(make_environment_set(s, l), ref), pose);
  // A fresh local map: the odometry frame is the pose itself.
  Perception perception(s.episode_setup(l, mode).perception);
  perception.update(scan, Pose2{});
  const Pose2 frame = pose.compose(perception.frame());
  double axis = std::fmod(rad2deg(frame.theta), 180.0);
  if (axis < 0) axis += 180.0;
  if (axis >= 180.0) axis -= 180.0;
  char code[24];
  std::snprintf(code, sizeof code, "0x%016llx", static_cast<unsigned long long>(perception.code()));
  std::cout << "{\"origin\":[" << format_fixed(frame.p.x) << "," << format_fixed(frame.p.y)
            << "],\"axis_deg\":" << format_fixed(axis) << ",\"landmarks\":" << perception.local_map().landmarks().size()
            << ",\"code\":\"" << code << "\"}\n";
  return 0;
}

// Under MPI rank 0 reads the scenario and the others get its resolved text, so only
// rank 0 needs the file (docs/SCALING.md).
Scenario load_shared(const std::string& path, const Common& c, Executor& executor) {
  std::optional<Scenario> s;
  executor.on_root([&] { s = load(path, c); }, [&] { return to_yaml(*s); },
                   [&](std::string_view text) { s = load_scenario_text(std::string(text), "<scenario from rank 0>"); });
  return std::move(*s);
}

int cmd_run(const std::string& scenario, std::string out_dir, const std::string& models_dir, bool figures,
            const Common& c, Executor& executor) {
  const Scenario s = load_shared(scenario, c, executor);
  if (out_dir.empty()) out_dir = s.output.dir.empty() ? "out/" + s.name : s.output.dir;
  // Rank 0 writes every output, so it alone checks the paths; a refusal there is
  // raised on every rank (one message, no rank left waiting).
  executor.on_root([&] {
    check_out_dir(out_dir, "--out");
    check_run_outputs(out_dir, figures);
    check_models_dir(models_dir);
  });
  RunOptions options{c.threads, out_dir, models_dir, &executor};
  ExperimentResult r = run_experiment(s, options);
  if (!executor.root()) return 0;  // rank 0 writes every output
  options.executor = nullptr;
  write_outputs(out_dir, s, r);
  RunFigures fig;
  if (figures) {
    const auto t0 = std::chrono::steady_clock::now();
    fig = write_run_figures(out_dir, s, r, options);
    r.timing.figures = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    write_file_atomic(out_dir + "/summary.json", summary_json(s, r));  // now with the figures' time
  }
  if (!c.quiet) {
    std::fprintf(stderr,
                 "wrote %s/{scenario.yaml,curves.csv,curves_by_seed.csv,comparisons.csv,summary.json%s} in %.2f s "
                 "(%zu replicate%s)\n",
                 out_dir.c_str(), figures ? ",fig5.{png,svg,pdf},episodes/" : "", r.total_seconds, r.seeds.size(),
                 r.seeds.size() == 1 ? "" : "s");
    for (const std::string& note : fig.notes) std::fprintf(stderr, "  note: %s\n", note.c_str());
    std::fputs(results_table(r).c_str(), stderr);
    std::fputs(timing_table(s, r).c_str(), stderr);
  }
  return 0;
}

int cmd_sweep(const std::string& file, std::string out_dir, bool figures, const Common& c, Executor& executor) {
  // Rank 0 reads and checks the sweep and its scenarios; the others get them as bytes.
  std::optional<Sweep> loaded;
  executor.on_root([&] { loaded = load_sweep_file(file, c.sets); }, [&] { return encode_sweep(*loaded); },
                   [&](std::string_view bytes) { loaded = decode_sweep(std::string(bytes)); });
  const Sweep sweep = std::move(*loaded);
  if (out_dir.empty()) out_dir = "out/" + sweep.name;
  const RunOptions options{c.threads, "", "", &executor};
  const std::vector<ExperimentResult> results = run_sweep(sweep, out_dir, options, !c.quiet);
  if (!executor.root()) return 0;
  write_file_atomic(out_dir + "/sweep.csv", sweep_csv(sweep, results));
  write_file_atomic(out_dir + "/sweep_summary.csv", sweep_summary_csv(sweep, results));
  if (figures) {
    std::vector<std::vector<std::string>> overrides;
    for (const SweepPoint& p : sweep.points) overrides.push_back(p.overrides);
    write_sweep_figures(out_dir, sweep.name, overrides, results);
  }
  if (!c.quiet)
    std::fprintf(stderr, "wrote %s/sweep.csv, sweep_summary.csv%s (%zu points)\n", out_dir.c_str(),
                 figures ? ", sweep.png and sweep.svg" : "", sweep.points.size());
  return 0;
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
  const bool transfer_ok =
      base && base->learned &&
      std::any_of(s.layouts.begin(), s.layouts.end(), [&](const LayoutDef& x) { return x.name == name.trained_on; });
  if (!base || (a.method.find('@') != std::string::npos && !transfer_ok))
    throw UsageError("--method: unknown method '" + a.method +
                     "' (a registered method, or NAME@LAYOUT: a learned method and a layout of the scenario)");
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

int cmd_train(const std::string& scenario, const std::string& method, const std::string& out, const std::string& layout,
              const Common& c) {
  const Scenario s = load(scenario, c);
  const LayoutDef& l = pick_layout(s, layout);
  const MethodSpec* spec = find_method_spec(method);
  if (!spec || !spec->learned) {
    throw UsageError("--method: '" + method + "' is not a learned method (" + name_list(learned_method_names(), ", ") +
                     ")");
  }
  check_output_path(out, true);  // before training, not after
  const TrainedModelInfo info = train_and_save(s, l, method, out, RunOptions{c.threads, "", ""});
  if (!c.quiet) {
    std::fprintf(stderr, "wrote %s: %zu memory items, %zu bytes in memory, %ld training steps in %.2f s\n", out.c_str(),
                 info.items, info.bytes, info.steps, info.seconds);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // OpenCV's and GStreamer's own messages are not ours to print (a user's setting wins).
  ::setenv("OPENCV_LOG_LEVEL", "ERROR", 0);
  ::setenv("OPENCV_VIDEOIO_PRIORITY_GSTREAMER", "0", 0);
  ::setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);
  install_interrupt_handler();  // first thing: Ctrl-C is 130 from here on
  CLI::App app{"amm: active map-matching simulator and learning engine"};
  app.set_version_flag("--version", std::string("amm ") + AMM_VERSION);
  app.require_subcommand(1);
  app.fallthrough();  // --threads and --quiet may also follow the subcommand
  Common common;
  app.add_option("--threads", common.threads, "Worker threads (0 = all cores); results do not depend on it")
      ->check(CLI::Range(0, 1024));
  app.add_flag("--quiet,-q", common.quiet, "No progress output");

  std::vector<std::string> validate_files;
  auto* validate =
      app.add_subcommand("validate", "Check scenario and sweep files; prints 'ok FILE' for each valid one");
  validate->add_option("files", validate_files, "Scenario files")->required();
  add_common(validate, common);

  std::string scenario, env = "prototype", pose, layout, out_dir;
  auto* poles = app.add_subcommand("poles", "Print an environment's poles as CSV (pole,x,y)");
  poles->add_option("scenario", scenario, "Scenario file")->required();
  poles->add_option("--env", env, "prototype, train:K, test:K or source:K")->capture_default_str();
  poles->add_option("--layout", layout, "Layout name (default: the scenario's first)");
  add_common(poles, common);

  auto* scan = app.add_subcommand("scan", "One ORF scan as CSV (ray,angle_deg,range,hit_x,hit_y,pole)");
  scan->add_option("scenario", scenario, "Scenario file")->required();
  scan->add_option("--env", env, "prototype, train:K, test:K or source:K")->capture_default_str();
  scan->add_option("--pose", pose, "X,Y,THETA_DEG in the world frame")->required();
  scan->add_option("--layout", layout, "Layout name (default: the scenario's first)");
  add_common(scan, common);

  std::string ics = "axis+origin";
  auto* describe = app.add_subcommand("describe", "ICS and local map descriptor of one scan at a pose, as JSON");
  describe->add_option("scenario", scenario, "Scenario file")->required();
  describe->add_option("--env", env, "prototype, train:K, test:K or source:K")->capture_default_str();
  describe->add_option("--pose", pose, "X,Y,THETA_DEG in the world frame")->required();
  describe->add_option("--ics", ics, "none, axis or axis+origin")->capture_default_str();
  describe->add_option("--layout", layout, "Layout name (default: the scenario's first)");
  add_common(describe, common);

  auto* run = app.add_subcommand("run", "Run a whole experiment (default: the built-in quick scenario)");
  run->add_option("scenario", scenario, "Scenario file");
  run->add_option("--out", out_dir, "Output folder (default: output.dir, else out/<scenario name>)");
  std::string models_dir;
  run->add_option("--models", models_dir,
                  "Reuse trained models from this folder (else OUT/models; trained when missing)");
  add_common(run, common);
  std::string seeds;
  run->add_option("--seeds", seeds, "Replicates: replicate k uses seed + k (the same as --set seeds=N)");

  bool no_figures = false;
  run->add_flag("--no-figures", no_figures, "Skip fig5.png and the episode figures and videos");

  RenderArgs render_args;
  auto* render = app.add_subcommand("render",
                                    "Draw a test episode: a figure like Fig. 3 (PNG, SVG or PDF), a video (H.264 MP4), "
                                    "a trace (CSV) and/or a browser viewer (HTML)");
  render->add_option("scenario", scenario, "Scenario file")->required();
  render->add_option("--episode", render_args.episode, "test:K")->capture_default_str();
  render->add_option("--method", render_args.method, "Method")->capture_default_str();
  render->add_option("--layout", layout, "Layout name (default: the scenario's first)");
  render->add_option("--models", render_args.models,
                     "Use trained models from this folder (trained when missing, and kept there)");
  render->add_option("--steps", render_args.steps, "Steps of the figure's frames, e.g. 1,4,6,9,19,26,28,29,31");
  render->add_option("--figure", render_args.figure,
                     "Episode figure to write: PNG, SVG or PDF (--format, else the extension, chooses)");
  render->add_option("--format", render_args.format, "png, svg or pdf: the --figure file's format");
  render->add_option("--png", render_args.png, "Episode figure to write as PNG (--figure FILE --format png)");
  render->add_option("--video", render_args.video,
                     "Episode video to write: .mp4 (H.264; else VP9 .webm, else Motion-JPEG .avi), .webm or .avi");
  render->add_option("--size", render_args.size, "WxH: the figure fits in it; video frames are min(W,H) square");
  render->add_flag("--rays", render_args.rays, "Draw the rays of each frame's step");
  render->add_option("--trace", render_args.trace,
                     "Episode trace to write (CSV per step: pose, move, new poles, detected, localized)");
  render->add_option("--html", render_args.html,
                     "Episode viewer to write: one self-contained HTML page that plays the episode step by step");
  add_common(render, common);

  std::string method, model_out;
  auto* train = app.add_subcommand("train", "Train one method's model on one layout and write the model file");
  train->add_option("scenario", scenario, "Scenario file")->required();
  train->add_option("--method", method, "Method: " + name_list(learned_method_names(), " or "))->required();
  train->add_option("--out", model_out, "Model file to write")->required();
  train->add_option("--layout", layout, "Layout name (default: the scenario's first)");
  add_common(train, common);

  std::string map_csv, local_csv;
  int top_k = 10;
  auto* localize = app.add_subcommand("localize", "Match local landmarks against a map: ranked pose hypotheses as CSV");
  localize->add_option("--map", map_csv, "Map CSV (x,y per line; a header names the columns: x,y or pole,x,y)")
      ->required();
  localize->add_option("--local", local_csv, "Local landmarks CSV (as --map)")->required();
  localize->add_option("--top", top_k, "Hypotheses to print")->check(CLI::Range(1, 1000))->capture_default_str();

  std::string sweep_file, sweep_out, sweep_seeds;
  auto* sweep =
      app.add_subcommand("sweep",
                         "Run every point of a sweep file (a base scenario and --set overrides); writes sweep.csv, "
                         "sweep_summary.csv and the figure sweep.png/.svg");
  sweep->add_option("sweep", sweep_file, "Sweep file (docs/SWEEPS.md)")->required();
  sweep->add_option("--out", sweep_out, "Output folder (default: out/<sweep name>); point K runs in OUT/pointK");
  sweep->add_option("--seeds", sweep_seeds, "Replicates of every point (the same as --set seeds=N)");
  bool sweep_no_figures = false;
  sweep->add_flag("--no-figures", sweep_no_figures, "Skip sweep.png and sweep.svg");
  add_common(sweep, common);

  BenchOptions bench_options;
  auto* bench = app.add_subcommand("bench", "Measure the simulator against its baselines (same run)");
  bench->add_option("--scans", bench_options.scans, "Scans per layout and implementation")
      ->check(CLI::Range(1, 10000000));
  bench->add_option("--episodes", bench_options.episodes, "Random-policy episodes")->check(CLI::Range(1, 1000000));
  bench->add_option("--poles-csv", bench_options.pole_csv, "Also measure a real pole map (x,y CSV)");
  bench->add_flag("--localization", bench_options.localization,
                  "Instead: the step localizer's tracking against the full search on --episodes road test episodes");
  bench
      ->add_option("--noisy-episodes", bench_options.noisy_episodes,
                   "--localization: also this many episodes with odometry noise")
      ->check(CLI::Range(0, 1000000));

  // An unknown subcommand is named (CLI11 would only say that one is required).
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--threads") {
      ++i;
      continue;
    }
    if (arg.empty() || arg[0] == '-') continue;
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
      names.push_back(sub->get_name());
    if (std::find(names.begin(), names.end(), arg) != names.end()) break;
    if (launcher_rank() == 0) {
      const auto near = closest_match(arg, names);
      std::cerr << "amm: unknown subcommand '" << one_line(arg, 200) << "'"
                << (near ? "; did you mean '" + *near + "'?" : "; subcommands: " + name_list(names, ", "))
                << " (see amm --help)\n";
    }
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    if (launcher_rank() == 0) std::cerr << "amm: " << one_line(e.what()) << " (see amm --help)\n";
    return 2;
  }
  // --seeds N is --set seeds=N, but its errors name --seeds (checked before any rank
  // starts; rank 0 alone says it).
  for (std::string* text : {&seeds, &sweep_seeds}) {
    if (text->empty()) continue;
    const auto n = parse_int(*text);
    if (!n || *n < 1 || *n > scenario_detail::kMaxSeeds) {
      if (launcher_rank() == 0)
        std::cerr << "amm: --seeds: expected a whole number of replicates in [1, " << scenario_detail::kMaxSeeds
                  << "], got '" << one_line(*text, 200) << "'\n";
      return 2;
    }
    *text = std::to_string(*n);
  }

  // Under mpirun or srun only run and sweep split their work; every other command runs
  // on rank 0 alone (the others would print the same output again, or write one file
  // together), and the other ranks exit 0 at once.
  if (!(*run || *sweep) && launcher_rank() > 0) return 0;

  // Commands that print their result only when it is complete stop at the first Ctrl-C.
  set_interrupt_exits(*validate || *poles || *scan || *describe || *localize);
  if (common.quiet) set_progress_mode(ProgressMode::Off);
  // Under mpirun or srun the run and sweep commands split their work over the ranks.
  std::unique_ptr<Cluster> cluster =
      (*run || *sweep) ? make_cluster(argc, argv) : std::unique_ptr<Cluster>(std::make_unique<LocalCluster>());
  if (!cluster->root()) set_progress_mode(ProgressMode::Off);  // rank 0 speaks for the run
  // What run and sweep hand their phases to (cluster/executor.h).
  const std::unique_ptr<Executor> executor = make_executor(*cluster);
  // An error's kind is its exit status (core/error.h): bad usage or input 2 with the
  // message alone, anything else (our failure) 1 with "error: ". The message is one
  // line, escaped and cut (docs/RELIABILITY.md). A rank other than 0 that fails alone
  // (not a failure the ranks settled together) ends them all.
  const auto fail = [&](const std::exception& e, int status, bool ours) {
    if (!cluster->root()) {
      std::cerr << "amm: rank " << cluster->rank() << ": " << one_line(e.what()) << "\n";
      cluster->abort(status);
    }
    std::cerr << "amm: " << (ours ? "error: " : "") << one_line(e.what()) << "\n";
    return status;
  };
  try {
    if (*validate) return cmd_validate(validate_files, common);
    if (*poles) return cmd_poles(scenario, env, layout, common);
    if (*scan) return cmd_scan(scenario, env, pose, layout, common);
    if (*describe) return cmd_describe(scenario, env, pose, layout, ics, common);
    if (*run) {
      if (!seeds.empty()) common.sets.push_back("seeds=" + seeds);
      return cmd_run(scenario, out_dir, models_dir, !no_figures, common, *executor);
    }
    if (*sweep) {
      if (!sweep_seeds.empty()) common.sets.push_back("seeds=" + sweep_seeds);
      return cmd_sweep(sweep_file, sweep_out, !sweep_no_figures, common, *executor);
    }
    if (*render) return cmd_render(scenario, layout, render_args, common);
    if (*train) return cmd_train(scenario, method, model_out, layout, common);
    if (*localize) return run_localize(map_csv, local_csv, top_k, std::cout);
    if (*bench) {
      bench_options.threads = common.threads;
      return bench_options.localization ? run_localization_bench(bench_options) : run_bench(bench_options);
    }
  } catch (const Cancelled&) {
    if (cluster->root()) std::cerr << "amm: interrupted; finished outputs were kept, nothing partial was written\n";
    return 130;
  } catch (const RankFailed& e) {
    // Every rank stops together; rank 0 prints the failing rank's message.
    if (cluster->root()) std::cerr << "amm: " << (e.input ? "" : "error: ") << e.what() << "\n";
    return e.input ? 2 : 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "amm: error: out of memory\n";
    return 1;
  } catch (const InputError& e) {
    return fail(e, 2, false);
  } catch (const fs::filesystem_error& e) {  // a path the user gave
    return fail(e, 2, false);
  } catch (const RenderError& e) {  // says what could not be drawn or encoded
    return fail(e, 1, false);
  } catch (const std::exception& e) {
    return fail(e, 1, true);
  }
  return 2;
}
