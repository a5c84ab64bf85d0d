// The stage cache of the runner (docs/DESIGN.md, "Runs, stages, figures"): the test
// episodes of one layout in one replicate, every method's per-episode outcomes, behind a
// header line with the stage hash and a checksum of the body. A file that fails any
// check is reported and recomputed, never trusted.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

#include "experiment/experiment.h"
#include "config/scenario.h"

namespace amm::runner_detail {

// The scenario reduced to what one layout's results depend on.
Scenario reduced(const Scenario& s, const LayoutDef& layout);
// to_yaml(s) without the named top-level sections (each from its "name:" line to the next
// line that starts a top-level key): what a stage or model hash reads.
std::string yaml_without(const Scenario& s, std::initializer_list<const char*> sections);
// Hash of what a test stage depends on: everything but the output section (figures,
// baselines, the bootstrap and its windows only read finished stages).
std::uint64_t stage_hash(const Scenario& s, const LayoutDef& layout);
std::string stage_path(const RunOptions& o, const LayoutDef& layout, std::uint64_t seed);
std::string encode_stage(std::uint64_t hash, const std::vector<MethodRun>& runs);
// What a stage of the scenario can hold besides its shape (episodes, steps + 1 counts per
// episode, the methods in order): each test environment's pole count, and the model
// lines' bounds (a method without a model reports zeros).
struct StageExpectation {
  int episodes = 0, steps = 0;
  std::vector<int> poles;       // per test environment; empty: not checked
  long max_train_steps = 0;     // planned_train_steps()
  std::size_t max_model_bytes_per_item = 0;  // memory bytes per item at most (and 64 KiB per action memory)
  int actions = 0;
};
StageExpectation stage_expectation(const Scenario& s, const EnvironmentSet* envs);
// Fills runs[m].episodes from the stage text; returns an empty string on success, else
// what was wrong.
std::string decode_stage(const std::string& text, std::uint64_t hash, const StageExpectation& e,
                         std::vector<MethodRun>& runs);

}  // namespace amm::runner_detail
