// `amm run`: the whole experiment.
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/cli_env.h"
#include "cli/command.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "experiment/experiment.h"
#include "figures/experiment_figures.h"

namespace amm::cli {

namespace {

namespace fs = std::filesystem;

struct RunArgs {
  std::string scenario, out_dir, models_dir, seeds;
  std::vector<std::string> reuse;
  bool no_figures = false;
};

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

// Under MPI rank 0 reads the scenario and the others get its resolved text, so only
// rank 0 needs the file (docs/SCALING.md).
Scenario load_shared(const std::string& path, const Common& c, Executor& executor) {
  std::optional<Scenario> s;
  executor.on_root([&] { s = load(path, c); }, [&] { return to_yaml(*s); },
                   [&](std::string_view text) { s = load_scenario_text(std::string(text), "<scenario from rank 0>"); });
  return std::move(*s);
}

int cmd_run(const RunArgs& a, const Common& c, Executor& executor) {
  const std::string& models_dir = a.models_dir;
  const bool figures = !a.no_figures;
  std::string out_dir = a.out_dir;
  const std::string& scenario = a.scenario;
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
  executor.on_root([&] { options.stage_sources = reuse_sources(a.reuse); });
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

}  // namespace

Command add_run(CLI::App& app, Common& c) {
  auto a = std::make_shared<RunArgs>();
  Command cmd;
  cmd.app = app.add_subcommand("run", "Run a whole experiment (default: the built-in quick scenario)");
  cmd.app->add_option("scenario", a->scenario, "Scenario file");
  cmd.app->add_option("--out", a->out_dir, "Output folder (default: output.dir, else out/<scenario name>)");
  cmd.app->add_option("--models", a->models_dir,
                      "Reuse trained models from this folder (else OUT/models; trained when missing)");
  cmd.app->add_option("--reuse", a->reuse,
                      "Another run's or sweep's folder: a stage missing from OUT is taken from it when it was "
                      "played under this scenario's settings (repeatable; docs/SWEEPS.md)");
  add_common(cmd.app, c);
  cmd.app->add_option("--seeds", a->seeds, "Replicates: replicate k uses seed + k (the same as --set seeds=N)");

  cmd.app->add_flag("--no-figures", a->no_figures, "Skip fig5.png and the episode figures and videos");
  cmd.prepare = [a, &c] {
    if (!a->seeds.empty()) c.sets.push_back("seeds=" + checked_seeds(a->seeds));
  };
  cmd.run = [a, &c](Executor& executor) { return cmd_run(*a, c, executor); };
  cmd.splits_work = true;
  return cmd;
}

}  // namespace amm::cli
