// The experiment runner (SPEC 7, 9): environments, training, test episodes with
// localization at every step, curves.
//
// Promise: run_experiment() is a pure function of the scenario: every environment and
// episode draws from streams named by (scenario seed, layout, stage, index), episodes
// run on `threads` threads into fixed slots, means are summed in episode order and
// Q-learning is one fixed-order sequence, so curves.csv and the models are
// byte-identical for any thread count. Every method starts test episode k from the same
// pose. With an output folder, finished stages are kept there (models/ and stages/,
// each written whole or not at all) and a re-run reuses those whose scenario hash
// matches, so an interrupted run resumes where it stopped and ends with the same bytes.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "agent/planner.h"
#include "eval/episode_record.h"
#include "eval/scenario.h"
#include "sim/environment.h"

namespace amm {

struct RunOptions {
  int threads = 0;          // 0: all hardware threads
  std::string out_dir;      // where stages and models are kept (empty: nothing kept)
  std::string models_dir;   // reuse models from here first (empty: out_dir/models)
};

struct StageSeconds {
  double explore = 0, cluster = 0, train = 0, test = 0;
  bool reused = false;  // loaded from a finished stage of an earlier run
};

struct MethodCurve {
  std::string layout;
  std::string method;
  std::vector<double> detected_pct;      // per step 0..T, mean over test episodes
  std::vector<double> localization_pct;  // per step 0..T, % of test episodes localized
  StageSeconds seconds;
  std::size_t model_items = 0;           // NNQL memory items (learned methods)
  std::size_t model_bytes = 0;
  long train_steps = 0;
};

struct ExperimentResult {
  std::vector<MethodCurve> curves;  // layouts in scenario order, methods in scenario order
  double total_seconds = 0;
};

// The seed of one layout's streams.
std::uint64_t layout_seed(const Scenario& s, const LayoutDef& layout);
// The layout's environment set (prototype from the layout seed).
EnvironmentSet make_environment_set(const Scenario& s, const LayoutDef& layout);
// The candidate maps of test environment k: its source (the a-priori map) first, then
// localization.dummy_maps other training environments (distinct, from stream
// "dummy-maps"). The result figure draws the same ones.
std::vector<int> candidate_maps(const Scenario& s, const EnvironmentSet& envs, std::uint64_t seed, int k);
// The episode setup of a method on a layout (its ICS mode set).
EpisodeSetup method_setup(const Scenario& s, const LayoutDef& layout, const std::string& method);
// Hash of everything a (layout, method) model depends on.
std::uint64_t model_hash(const Scenario& s, const LayoutDef& layout, const std::string& method);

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

std::string curves_csv(const ExperimentResult& r);
std::string summary_json(const Scenario& s, const ExperimentResult& r);
// Writes scenario.yaml, curves.csv and summary.json into `dir` (created), each atomically.
void write_outputs(const std::string& dir, const Scenario& s, const ExperimentResult& r);

}  // namespace amm
