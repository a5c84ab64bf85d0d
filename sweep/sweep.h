// Sweeps: one base scenario run at many points, each a list of --set overrides
// (docs/SWEEPS.md).
//
// Promise: load_sweep_file() either returns every point with its scenario loaded and
// validated, or throws ScenarioError "FILE:LINE:COL: ..." naming the sweep file's node
// (a bad override of a point names the point and the scenario loader's message). The
// file is read by the scenario's own YAML tree and typed reader (config/yaml_tree.h,
// config/reader.h), with their limits and checks. Sizes are capped. run_sweep() runs the
// points in order, point K in OUT/pointK exactly as `amm run` would (so a re-run reuses
// its stages and models), on every rank of the executor when there is one; sweep_csv()
// has one row per point, layout and method.
#pragma once

#include <string>
#include <vector>

#include "config/scenario.h"
#include "experiment/experiment.h"

namespace amm {

struct SweepPoint {
  std::vector<std::string> overrides;  // the point's own (the sweep's `set` applies to every point)
  Scenario scenario;
};

struct Sweep {
  std::string name;
  std::vector<SweepPoint> points;
  // `paired_with: K`: every other point's methods are compared, episode by episode, with
  // the same method at point K (sweep_pairs_csv); -1: not given. Every point then has point
  // K's test episodes: the same seed, seeds, layouts, domain_shift, robot and episode
  // sections (checked by load_sweep_file).
  int paired_with = -1;
};

// Whether `path` is a sweep file: a YAML map with a top-level 'scenario' key (a scenario has
// none). A file that does not read as YAML is not: the scenario loader says why.
bool is_sweep_file(const std::string& path);
// `extra`: overrides applied after every point's (the command line's --set).
Sweep load_sweep_file(const std::string& path, const std::vector<std::string>& extra = {});
// The sweep as bytes (rank 0 sends it to the others, which need no file) and back.
std::string encode_sweep(const Sweep& sweep);
Sweep decode_sweep(const std::string& bytes);

std::string point_dir(const std::string& out_dir, std::size_t point);
// Runs every point; rank 0 writes each point's outputs (no figures) and returns every
// result, the other ranks return empty results.
std::vector<ExperimentResult> run_sweep(const Sweep& sweep, const std::string& out_dir, const RunOptions& options,
                                        bool progress);
// point,overrides,layout,method,seeds,detected_final,detected_lo,detected_hi,
// localization_final,localization_lo,localization_hi,detected_mean,detected_mean_lo,
// detected_mean_hi,localization_mean,localization_mean_lo,localization_mean_hi
std::string sweep_csv(const Sweep& sweep, const std::vector<ExperimentResult>& results);
// sweep_summary.csv: per point, method, metric (detected, localization) and window (final:
// t = T; mean: over steps 0..T), rliable's aggregates over the point's layouts (tasks) and
// replicates (runs) of the per-replicate values (core/run_metrics.h): the interquartile
// mean with its 95 % stratified bootstrap interval, and the probability that the method
// improves on random, P(method > random), with its interval (empty for random, or when the
// point has no random). Each statistic draws from its own stream (seed, name, 0), the same
// at every point: a point whose values equal another's gets the same numbers.
std::string sweep_summary_csv(const Sweep& sweep, const std::vector<ExperimentResult>& results);
// sweep_pairs.csv (sweep.paired_with given; empty otherwise): per point other than K,
// layout, method that point K also runs, metric (detected, localization) and window
// (final, mean), the mean paired difference point - point K in points with its 95 %
// two-level paired bootstrap interval over replicates and episodes (core/statistics.h,
// as comparisons.csv; stream (seed, "sweep-paired/LAYOUT/METHOD/METRIC/WINDOW", point)):
// point,overrides,layout,method,metric,window,seeds,diff,lo,hi
std::string sweep_pairs_csv(const Sweep& sweep, const std::vector<ExperimentResult>& results);

}  // namespace amm
