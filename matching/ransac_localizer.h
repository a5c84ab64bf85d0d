// 2-point RANSAC map matching: the production localizer.
//
// Promise: each iteration samples one local pair (uniformly, without replacement, from
// the pairs of usable length) and hypothesises it against every map pair of matching
// length in both orientations; scoring, refinement and ranking are those of the
// exhaustive reference (same MapMatcher engine), so with enough iterations both give
// the same best hypothesis. Stops adaptively (RansacDef: stop_score, confidence), after
// max_iterations, or when every local pair has been tried. localize() draws exactly one
// number from the caller's Rng.
//
// With a floor (the step localizer's rival bound, docs/LOCALIZATION.md "Rival bound") only
// raw hypotheses with at least `floor` inliers are kept, and while none is, the adaptive
// stop asks the question the caller has: is there one? It stops once the iterations reach
// the bound for w = floor / n, by which a hypothesis with that many inliers, if there is
// one, has had an all-inlier sample with probability `confidence` (stop_score does not
// apply: the caller wants nothing weaker). Once one is kept, the plain rule applies.
// floor = 0 is the plain search.
#pragma once

#include <cstdint>
#include <vector>

#include "matching/localizer.h"
#include "matching/map_matcher.h"
#include "matching/ransac_def.h"
#include "sim/pole_map.h"

namespace amm {

// The standard RANSAC bound: samples needed to draw, with probability `confidence`, at
// least one pair of inliers when a fraction w of the landmarks are inliers (>= 1).
int ransac_iterations(double w, double confidence);

struct RansacStats {
  int iterations = 0;            // local pairs tried
  int local_pairs = 0;           // local pairs of usable length
  std::uint64_t hypotheses = 0;  // poses hypothesised (2 per matching map pair)
  std::uint64_t tests = 0;       // landmark lookups while scoring them
  int threshold = 0;             // inliers a raw hypothesis needed at the end to be kept
};

class RansacLocalizer : public Localizer {
 public:
  // Builds the pair table; throws LocalizeError (empty map, bad def, ...).
  explicit RansacLocalizer(std::vector<Vec2> map, const RansacDef& def = {});
  explicit RansacLocalizer(const PoleMap& map, const RansacDef& def = {});

  std::vector<PoseHypothesis> localize(const std::vector<Vec2>& local, Rng& rng) const override;
  // The same, also reporting the work done (for tests and benchmarks), with a floor.
  std::vector<PoseHypothesis> localize(const std::vector<Vec2>& local, Rng& rng, RansacStats& stats,
                                       int floor = 0) const;

  const MapMatcher& matcher() const { return matcher_; }

 private:
  MapMatcher matcher_;
};

}  // namespace amm
