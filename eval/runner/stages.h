// The stage cache of the runner (docs/DESIGN.md, "Runs, stages, figures"): the test
// episodes of one layout in one replicate, every method's per-episode outcomes, behind a
// header line with the stage hash and a checksum of the body. A file that fails any
// check is reported and recomputed, never trusted.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "eval/runner/experiment.h"
#include "eval/scenario.h"

namespace amm::runner_detail {

// The scenario reduced to what one layout's results depend on.
Scenario reduced(const Scenario& s, const LayoutDef& layout);
std::uint64_t stage_hash(const Scenario& s, const LayoutDef& layout);
std::string stage_path(const RunOptions& o, const LayoutDef& layout, std::uint64_t seed);
std::string encode_stage(std::uint64_t hash, const std::vector<MethodRun>& runs);
// Fills runs[m].episodes from the stage text; returns an empty string on success, else
// what was wrong.
std::string decode_stage(const std::string& text, std::uint64_t hash, int episodes, int steps,
                         std::vector<MethodRun>& runs);

}  // namespace amm::runner_detail
