// `amm sweep`: a base scenario at every point of a sweep file.
#include "sweep/sweep.h"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli/command.h"
#include "core/atomic_file.h"
#include "experiment/experiment.h"
#include "figures/sweep_figures.h"

namespace amm::cli {

namespace {

namespace fs = std::filesystem;

struct SweepArgs {
  std::string file, out_dir, seeds;
  std::vector<std::string> reuse;
  bool no_figures = false;
};

int cmd_sweep(const SweepArgs& a, const Common& c, Executor& executor) {
  const std::string& file = a.file;
  std::string out_dir = a.out_dir;
  const bool figures = !a.no_figures;
  // Rank 0 reads and checks the sweep and its scenarios; the others get them as bytes.
  std::optional<Sweep> loaded;
  executor.on_root([&] { loaded = load_sweep_file(file, c.sets); }, [&] { return encode_sweep(*loaded); },
                   [&](std::string_view bytes) { loaded = decode_sweep(std::string(bytes)); });
  const Sweep sweep = std::move(*loaded);
  if (out_dir.empty()) out_dir = "out/" + sweep.name;
  RunOptions options{c.threads, "", "", &executor};
  executor.on_root([&] { options.stage_sources = reuse_sources(a.reuse); });
  const std::vector<ExperimentResult> results = run_sweep(sweep, out_dir, options, !c.quiet);
  if (!executor.root()) return 0;
  write_file_atomic(out_dir + "/sweep.csv", sweep_csv(sweep, results));
  write_file_atomic(out_dir + "/sweep_summary.csv", sweep_summary_csv(sweep, results));
  if (sweep.paired_with >= 0) write_file_atomic(out_dir + "/sweep_pairs.csv", sweep_pairs_csv(sweep, results));
  if (figures) {
    std::vector<std::vector<std::string>> overrides;
    for (const SweepPoint& p : sweep.points) overrides.push_back(p.overrides);
    write_sweep_figures(out_dir, sweep.name, overrides, results);
  }
  if (!c.quiet)
    std::fprintf(stderr, "wrote %s/sweep.csv, sweep_summary.csv%s%s (%zu points)\n", out_dir.c_str(),
                 sweep.paired_with >= 0 ? ", sweep_pairs.csv" : "", figures ? ", sweep.png and sweep.svg" : "",
                 sweep.points.size());
  return 0;
}

}  // namespace

Command add_sweep(CLI::App& app, Common& c) {
  auto a = std::make_shared<SweepArgs>();
  Command cmd;
  cmd.app =
      app.add_subcommand("sweep",
                         "Run every point of a sweep file (a base scenario and --set overrides); writes sweep.csv, "
                         "sweep_summary.csv and the figure sweep.png/.svg");
  cmd.app->add_option("sweep", a->file, "Sweep file (docs/SWEEPS.md)")->required();
  cmd.app->add_option("--out", a->out_dir, "Output folder (default: out/<sweep name>); point K runs in OUT/pointK");
  cmd.app->add_option("--seeds", a->seeds, "Replicates of every point (the same as --set seeds=N)");
  cmd.app->add_flag("--no-figures", a->no_figures, "Skip sweep.png and sweep.svg");
  cmd.app->add_option("--reuse", a->reuse,
                      "Another run's or sweep's folder: a point's stage missing from its folder is taken from it "
                      "when it was played under that point's settings (repeatable; docs/SWEEPS.md)");
  add_common(cmd.app, c);
  cmd.prepare = [a, &c] {
    if (!a->seeds.empty()) c.sets.push_back("seeds=" + checked_seeds(a->seeds));
  };
  cmd.run = [a, &c](Executor& executor) { return cmd_sweep(*a, c, executor); };
  cmd.splits_work = true;
  return cmd;
}

}  // namespace amm::cli
