#include "matching/ransac_localizer.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <utility>

namespace amm {

int ransac_iterations(double w, double confidence) {
  if (w >= 1.0) return 1;
  const double p = w * w;  // both sampled landmarks are inliers
  if (!(p > 0)) return INT_MAX;
  const double n = std::ceil(std::log(1.0 - confidence) / std::log1p(-p));
  if (!(n < static_cast<double>(INT_MAX))) return INT_MAX;
  return std::max(1, static_cast<int>(n));
}

RansacLocalizer::RansacLocalizer(std::vector<Vec2> map, const RansacDef& def) : matcher_(std::move(map), def) {}
RansacLocalizer::RansacLocalizer(const PoleMap& map, const RansacDef& def) : matcher_(pole_positions(map), def) {}

std::vector<PoseHypothesis> RansacLocalizer::localize(const std::vector<Vec2>& local, Rng& rng) const {
  RansacStats stats;
  return localize(local, rng, stats);
}

std::vector<PoseHypothesis> RansacLocalizer::localize(const std::vector<Vec2>& local, Rng& rng, RansacStats& stats,
                                                      int floor) const {
  stats = {};
  // One draw from the caller, always: the caller's stream does not depend on our work.
  Rng r(rng.next_u64());
  if (local.size() < 2) return {};
  const RansacDef& d = matcher_.def();
  HypothesisSearch search(matcher_, local, floor);
  std::vector<std::pair<int, int>> pairs = search.local_pairs();
  stats.local_pairs = static_cast<int>(pairs.size());
  const double n = static_cast<double>(local.size());
  for (std::size_t k = 0; k < pairs.size() && stats.iterations < d.max_iterations; ++k) {
    // Partial Fisher-Yates: a uniform pair among those not tried yet.
    std::swap(pairs[k], pairs[k + r.below(pairs.size() - k)]);
    search.try_pair(pairs[k].first, pairs[k].second);
    ++stats.iterations;
    const int best = search.best_inliers();
    if (best < floor) {
      // Nothing reaches the floor yet: stop once a hypothesis that did would have shown.
      if (stats.iterations >= ransac_iterations(floor / n, d.confidence)) break;
      continue;
    }
    const double w = best / n;
    if (w >= d.stop_score && stats.iterations >= ransac_iterations(w, d.confidence)) break;
  }
  stats.hypotheses = search.hypotheses_tried();
  stats.tests = search.tests();
  stats.threshold = search.threshold();
  return search.finish();
}

}  // namespace amm
