// The experiment runner: environments, training, test episodes with localization at
// every step, replicates, curves with confidence intervals and paired comparisons.
//
// Promise: run_experiment() is a pure function of the scenario: every environment and
// episode draws from streams named by (replicate seed, layout, stage, index), models
// train side by side and episodes run on `threads` threads into fixed slots, means are
// summed in episode order and Q-learning is one fixed-order sequence per model, so every
// output and model is byte-identical for any thread count. Replicate k (scenario key
// `seeds`) is the run with seed + k: value for value what a one-replicate run with that
// seed gives. Every method starts test episode k of a replicate from the same pose. With
// an output folder, finished stages are kept there (models/ and stages/, named by
// layout, method and seed, each written whole or not at all, checksummed) and a re-run
// reuses those whose scenario hash matches, so an interrupted run resumes where it
// stopped and ends with the same bytes (docs/DESIGN.md, "Runs, stages, figures").
#pragma once

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "config/scenario.h"
#include "core/statistics.h"
#include "episode/episode_record.h"
#include "episode/planner.h"
#include "sim/environment.h"

namespace amm {

class Executor;

struct RunOptions {
  int threads = 0;         // 0: all hardware threads
  std::string out_dir;     // where stages and models are kept (empty: nothing kept)
  std::string models_dir;  // reuse models from here first (empty: out_dir/models)
  // The processes that share the run: the executor its phases are handed to
  // (cluster/executor.h; null: this one alone). Every rank calls run_experiment() with
  // the same scenario; rank 0 alone reads and writes files and returns the whole result
  // (the others: the seeds only). Same bytes for any rank count (docs/SCALING.md).
  Executor* executor = nullptr;
  // A model trained because none was found is also kept in models_dir, as
  // <layout>__<method>__seed<S>.ammmodel (`amm render --models DIR`): that path must be a
  // regular file or new and the folder writable, checked before training (IoError).
  bool keep_in_models_dir = false;
  // Other runs' output folders: a method's stage missing from out_dir is taken from the
  // first of these whose stage of it reads under this scenario's hash (and written into
  // out_dir); `amm sweep` gives each point its earlier points, so a method a point's
  // overrides do not touch (random and the reference policies in a sweep over a learning
  // setting: experiment/stages.h, stage_hash()) is tested once. A model missing from
  // models_dir and out_dir/models is looked for in their models/ last, taken when it loads
  // under this scenario's model hash (the figures replay episodes with models).
  std::vector<std::string> stage_sources = {};
};

struct StageSeconds {
  double explore = 0, cluster = 0, train = 0;
  double test = 0;         // this method's test episodes (their wall times summed over threads)
  double test_layout = 0;  // the wall time of the test stage of its layout and replicate (every method tested then)
  bool reused = false;     // loaded from a finished stage of an earlier run
};

// What one test episode of one method gave, step by step (steps 0..T).
struct EpisodeOutcome {
  int poles = 0;                        // poles in the test environment
  std::vector<int> detected;            // poles detected in steps 0..t
  std::vector<std::uint8_t> localized;  // step t localized (0/1)
  // Step t's reported pose on the a-priori map: its position error (m) and heading error
  // (degrees, absolute); NaN when the localizer reported no pose on the a-priori map.
  std::vector<float> position_error, heading_error;
  // Step t's own pose error (m): the robot's pose in its local-map frame, mapped to the
  // world by the start pose, against the true pose (the local map's drift).
  std::vector<float> own_error;
  double seconds = 0;  // wall time of the episode (not kept in stage files)
  double detected_pct(std::size_t t) const { return poles ? 100.0 * detected[t] / poles : 0.0; }
};

// One method on one layout in one replicate.
struct MethodRun {
  std::uint64_t seed = 0;  // the replicate's scenario seed (scenario seed + k)
  std::string layout, method;
  std::vector<EpisodeOutcome> episodes;  // test environments 0..n-1
  StageSeconds seconds;
  std::size_t model_items = 0;  // NNQL memory items (learned methods)
  std::size_t model_bytes = 0;
  long train_steps = 0;  // Q-learning steps the model was trained with
  // Means over the episodes, per step 0..T (summed in episode order).
  std::vector<double> detected_pct() const;
  std::vector<double> localization_pct() const;    // % of episodes localized at step t
  std::vector<double> localized_ever_pct() const;  // % localized at least once by step t
};

// A method's curves over the replicates: the mean of the per-replicate means and its
// 95 % percentile bootstrap interval over replicates (core/statistics.h,
// replicate_bootstrap: within [0, 100]; lo = hi = mean for one replicate, "no interval").
struct MethodCurve {
  std::string layout;
  std::string method;
  std::size_t replicates = 0;                                              // n, the replicates behind each mean
  std::vector<double> detected_pct, detected_lo, detected_hi;              // per step 0..T
  std::vector<double> localization_pct, localization_lo, localization_hi;  // per step 0..T
  std::vector<double> localized_ever_pct, localized_ever_lo, localized_ever_hi;
  // The mean over steps 0..T of each replicate's curve, as an interval over replicates
  // (the same resamples as the curves).
  Interval detected_mean, localization_mean;
  StageSeconds seconds;         // summed over replicates; reused only if every one was
  std::size_t model_items = 0;  // replicate 0's model
  std::size_t model_bytes = 0;
  long train_steps = 0;
};

// A paired comparison of a method with a baseline on one layout (comparisons.csv).
struct Comparison {
  std::string layout, method, baseline;
  std::string metric;               // "detected" or "localization"
  std::string window;               // "final" (t = T) or "mean" (mean over steps 0..T)
  double diff = 0, lo = 0, hi = 0;  // mean paired difference (points) and its 95 % CI
};

// How well localization held, pooled over every replicate's test episodes of one layout
// and method (summary.json "localization_quality"; docs/LOCALIZATION.md "Metrics").
// Percentiles are nearest-rank over the pooled values; NaN where there is no value.
struct LocalizationQuality {
  double error_median_m = NAN, error_p95_m = NAN;          // position error of localized steps
  double heading_median_deg = NAN, heading_p95_deg = NAN;  // heading error of localized steps
  double first_localized_step_mean = NAN;                  // over the episodes localized at some step
  double never_localized_pct = NAN;                        // episodes never localized
  double losses_per_episode = NAN;                         // steps t with t-1 localized and t not, per episode
  double held_10_pct = NAN;  // of steps t localized (t + 10 <= T): localized at t + 10 too
  double own_error_median_final_m = NAN, own_error_p95_final_m = NAN;  // own pose error at t = T
};

// Where a run's wall time went (amm run prints it at the end; summary.json "timing").
// Models train side by side, one thread each, so the layouts' model seconds add up to
// more than the models' wall time; test episodes run on every thread, so a method's test
// seconds (MethodCurve::seconds.test) add up to about threads x the layout's wall time.
struct RunTiming {
  double environments = 0;  // building every (replicate, layout)'s environment set
  double stages_read = 0;   // finding and checking finished test stages
  double models = 0;        // loading and training the models still needed (wall)
  int models_trained = 0, models_loaded = 0;
  struct Layout {
    std::string name;
    double explore = 0, cluster = 0, train = 0;  // summed over the models trained
    double test = 0;                             // wall time of its test stages
    int stages_run = 0, stages_reused = 0;       // (replicate, method) stages
  };
  std::vector<Layout> layouts;  // in scenario order
  double aggregate = 0;         // curves, intervals, comparisons
  double figures = 0;           // set by the caller that draws them
};

struct ExperimentResult {
  std::vector<std::uint64_t> seeds;  // replicate k's seed
  // Replicate-major, then layouts in scenario order, then methods in scenario order.
  std::vector<MethodRun> runs;
  std::vector<MethodCurve> curves;  // layouts in scenario order, methods in scenario order
  std::vector<Comparison> comparisons;
  double total_seconds = 0;
  RunTiming timing;
};

// An episode's value of a metric ("detected" or "localization", %) over a window
// (docs/DESIGN.md, "Statistics"): "final" (t = T), "mean" (over 0..T) or "early" (over
// 0..min(early_steps, T)). What the paired comparisons difference, episode by episode.
double episode_value(const EpisodeOutcome& o, const std::string& metric, const std::string& window, int early_steps);

LocalizationQuality localization_quality(const Scenario& s, const ExperimentResult& r, std::size_t l, std::size_t m);

// Replicate k's run of layout l and method m.
inline const MethodRun& run_at(const Scenario& s, const ExperimentResult& r, std::size_t k, std::size_t l,
                               std::size_t m) {
  return r.runs[(k * s.layouts.size() + l) * s.methods.size() + m];
}

// The seed of one layout's streams.
std::uint64_t layout_seed(const Scenario& s, const LayoutDef& layout);
// The layout's environment set (prototype from the layout seed).
EnvironmentSet make_environment_set(const Scenario& s, const LayoutDef& layout);
// The candidate maps of test environment k: its source (the a-priori map) first, then
// localization.dummy_maps other training environments (distinct, from stream
// "dummy-maps"). The result figure draws the same ones.
std::vector<int> candidate_maps(const Scenario& s, const EnvironmentSet& envs, std::uint64_t seed, int k);
// min(localization.dummy_maps, N - 1) distinct training environments other than `own`,
// drawn from `rng` (the dummy maps of a test episode, own = its source, and of a training
// episode under a localizing reward, own = its environment).
std::vector<int> dummy_environments(const Scenario& s, const EnvironmentSet& envs, int own, Rng& rng);
// The episode setup of a method on a layout (its ICS mode set).
EpisodeSetup method_setup(const Scenario& s, const LayoutDef& layout, const std::string& method);
// The layouts whose environments train `method`'s model when it is tested on `layout`:
// `layout` itself, a transfer NAME@SOURCE's layout SOURCE of `s`, or a cross-layout
// transfer NAME@A+B's layouts A, B, in that order (config/method.h).
std::vector<const LayoutDef*> training_layouts(const Scenario& s, const LayoutDef& layout, const std::string& method);
// Hash of everything a (layout, method) model depends on (not the test-only settings:
// test environments, localization unless nnql.reward localizes, nnql.unseen).
std::uint64_t model_hash(const Scenario& s, const LayoutDef& layout, const std::string& method);
// The same for a model trained on several layouts at once (a cross-layout transfer's),
// in their order; it differs from every one-layout model's hash.
std::uint64_t model_hash(const Scenario& s, const std::vector<const LayoutDef*>& layouts, const std::string& method);

ExperimentResult run_experiment(const Scenario& s, const RunOptions& options);

// Test episode k of `method` on `layout`, replayed exactly as run_experiment() plays it
// (models loaded from options' folders when they match, trained otherwise), recorded.
EpisodeRecord record_test_episode(const Scenario& s, const LayoutDef& layout, const std::string& method, int k,
                                  const RunOptions& options);

// `amm train`: trains one learned method on one layout and saves its model file.
struct TrainedModelInfo {
  std::size_t items = 0, bytes = 0;
  long steps = 0;
  double seconds = 0;
};
TrainedModelInfo train_and_save(const Scenario& s, const LayoutDef& layout, const std::string& method,
                                const std::string& path, const RunOptions& options);

// The scenario of replicate k: everything of `s` with seed s.seed + k and one replicate.
Scenario replicate_scenario(const Scenario& s, int k);
// Curves and comparisons from the runs (run_experiment() calls it; exposed for tests).
void aggregate(const Scenario& s, ExperimentResult& r, int threads);
// The baselines every method is compared with: `random` when the scenario runs it,
// then output.baselines, without repeats.
std::vector<std::string> comparison_baselines(const Scenario& s);

std::string curves_csv(const ExperimentResult& r);
std::string curves_by_seed_csv(const ExperimentResult& r);
std::string comparisons_csv(const ExperimentResult& r);
// `with_seconds` false leaves out every wall time (what depends on the machine).
std::string summary_json(const Scenario& s, const ExperimentResult& r, bool with_seconds = true);
// The final table with CIs, as `amm run` prints it.
std::string results_table(const ExperimentResult& r);
// Where the time went, as `amm run` prints it: each part's wall seconds, per layout the
// models' seconds by kind and the test stages' wall time with each method's share.
std::string timing_table(const Scenario& s, const ExperimentResult& r);
// Writes scenario.yaml, curves.csv, curves_by_seed.csv, comparisons.csv and summary.json
// into `dir` (created), each atomically.
void write_outputs(const std::string& dir, const Scenario& s, const ExperimentResult& r);

}  // namespace amm
