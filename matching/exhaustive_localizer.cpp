#include "matching/exhaustive_localizer.h"

#include <utility>

namespace amm {

ExhaustiveLocalizer::ExhaustiveLocalizer(std::vector<Vec2> map, const RansacDef& def) : matcher_(std::move(map), def) {}
ExhaustiveLocalizer::ExhaustiveLocalizer(const PoleMap& map, const RansacDef& def)
    : matcher_(pole_positions(map), def) {}

std::vector<PoseHypothesis> ExhaustiveLocalizer::localize(const std::vector<Vec2>& local, Rng&) const {
  if (local.size() < 2) return {};
  HypothesisSearch search(matcher_, local);
  for (const auto& [i, j] : search.local_pairs()) search.try_pair(i, j);
  return search.finish();
}

}  // namespace amm
