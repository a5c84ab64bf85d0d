#include "episode/planner.h"

namespace amm {

int RandomPlanner::choose(const PlanContext& ctx, Rng& rng) {
  const auto& exec = *ctx.executable;
  std::uint64_t pick = rng.below(static_cast<std::uint64_t>(ctx.executable_count));
  for (std::size_t a = 0; a < exec.size(); ++a) {
    if (exec[a] && pick-- == 0) return static_cast<int>(a);
  }
  return -1;  // unreachable when executable_count is right
}

}  // namespace amm
