// The experiment runner (SPEC 7, 9): environments, methods, test episodes, curves.
//
// Promise: run_experiment() is a pure function of the scenario: every environment and
// episode draws from streams named by (scenario seed, layout, stage, index), episodes
// run on `threads` threads into fixed slots, and means are summed in episode order, so
// curves_csv() is byte-identical for any thread count. Start poses do not depend on the
// method: every method starts test episode k from the same pose.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "agent/planner.h"
#include "eval/scenario.h"
#include "sim/environment.h"

namespace amm {

struct RunOptions {
  int threads = 0;  // 0: all hardware threads
};

struct MethodCurve {
  std::string layout;
  std::string method;
  std::vector<double> detected_pct;      // per step 0..T, mean over test episodes
  std::vector<double> localization_pct;  // per step; empty until the localizer exists
  double test_seconds = 0;               // wall time of the test episodes
};

struct ExperimentResult {
  std::vector<MethodCurve> curves;  // layouts in scenario order, methods in scenario order
  double total_seconds = 0;
};

// The seed of one layout's streams.
std::uint64_t layout_seed(const Scenario& s, const LayoutDef& layout);
// The layout's environment set (prototype from the layout seed).
EnvironmentSet make_environment_set(const Scenario& s, const LayoutDef& layout);
// A planner for a method name (ScenarioError for an unknown one).
std::unique_ptr<Planner> make_planner(const std::string& method);

ExperimentResult run_experiment(const Scenario& s, const RunOptions& options);

std::string curves_csv(const ExperimentResult& r);
std::string summary_json(const Scenario& s, const ExperimentResult& r);
// Writes scenario.yaml, curves.csv and summary.json into `dir` (created), each atomically.
void write_outputs(const std::string& dir, const Scenario& s, const ExperimentResult& r);

}  // namespace amm
