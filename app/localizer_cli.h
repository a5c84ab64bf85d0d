// `amm localize --map MAP.csv --local LOCAL.csv [--top K]`: ranked pose hypotheses of a
// local landmark map against a map, as CSV.
//
// Promise: both files are pole CSV as for the `file` layout (sim/layout.h: columns x
// and y by header name, by position without a header). The
// output is the header `rank,x,y,theta_deg,score` and one row per distinct hypothesis,
// best first, rank from 1, at most K rows, 6 decimals, theta_deg in (-180, 180]; a
// local map with fewer than two landmarks gives the header alone. The RANSAC localizer
// runs with the default RansacDef (max_hypotheses raised to K when K is larger) and
// the fixed seed kLocalizeCliSeed, so the same files give the same bytes. Bad input
// throws LayoutError (unreadable or malformed CSV, naming file and line) or
// LocalizeError (bad K, a map the localizer cannot use). Budgets, checked before the
// localizer is built: the map at most RansacDef::max_pairs landmark pairs within
// max_pair_length, the local map at most kMaxLocalizeLocalPairs (docs/RELIABILITY.md).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "matching/localizer.h"
#include "sim/pole_map.h"

namespace amm {

inline constexpr std::uint64_t kLocalizeCliSeed = 20240607;
inline constexpr std::size_t kMaxLocalizeLocalPairs = 1'000'000;

// The hypotheses `amm localize` ranks (best first; it prints the first top_k): the RANSAC
// localizer with the default RansacDef (max_hypotheses raised to top_k) on Rng(seed).
// LocalizeError for a bad top_k or a map the localizer cannot use. The Python
// amm.localize() calls this (docs/PYTHON.md).
// `map_name` and `local_name` name the inputs in errors (e.g. their files).
std::vector<PoseHypothesis> localize_hypotheses(const PoleMap& map, const PoleMap& local, int top_k,
                                                std::uint64_t seed = kLocalizeCliSeed,
                                                const std::string& map_name = "map",
                                                const std::string& local_name = "local map");

// Writes the CSV to `out`; returns 0.
int run_localize(const std::string& map_csv, const std::string& local_csv, int top_k, std::ostream& out);

// The CSV text of ranked hypotheses (the first top_k), as run_localize writes it.
std::string hypotheses_csv(const std::vector<PoseHypothesis>& hyps, int top_k);

}  // namespace amm
