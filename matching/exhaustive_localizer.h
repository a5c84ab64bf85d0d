// The exhaustive map matcher: the reference the RANSAC localizer is tested against.
//
// Promise: tries every local pair of usable length against every map pair of matching
// length, in both orientations, in a fixed order (no sampling, no early stop), then
// refines and ranks exactly as RansacLocalizer does (same RansacDef fields; the
// sampling ones, max_iterations, stop_score and confidence, are ignored). It draws
// nothing from the Rng. Cost: O(local pairs x matching map pairs x local landmarks).
#pragma once

#include <vector>

#include "matching/localizer.h"
#include "matching/map_matcher.h"
#include "matching/ransac_def.h"
#include "sim/pole_map.h"

namespace amm {

class ExhaustiveLocalizer : public Localizer {
 public:
  explicit ExhaustiveLocalizer(std::vector<Vec2> map, const RansacDef& def = {});
  explicit ExhaustiveLocalizer(const PoleMap& map, const RansacDef& def = {});

  std::vector<PoseHypothesis> localize(const std::vector<Vec2>& local, Rng& rng) const override;

  const MapMatcher& matcher() const { return matcher_; }

 private:
  MapMatcher matcher_;
};

}  // namespace amm
