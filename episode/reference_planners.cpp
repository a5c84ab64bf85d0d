#include "episode/reference_planners.h"

#include <stdexcept>

#include "episode/action_set.h"
#include "sim/world.h"

namespace amm {

int ForwardPlanner::choose(const PlanContext& ctx, Rng&) {
  if (!ctx.actions) throw std::logic_error("ForwardPlanner needs the action set in its context");
  const auto& exec = *ctx.executable;
  int best = -1;
  double best_d2 = 0;
  for (int a = 0; a < ctx.actions->size(); ++a) {
    if (!exec[static_cast<std::size_t>(a)]) continue;
    const double d2 = ((*ctx.actions)[a].translation - forward_).norm2();
    if (best < 0 || d2 < best_d2) {
      best = a;
      best_d2 = d2;
    }
  }
  return best;
}

int GreedyOraclePlanner::choose(const PlanContext& ctx, Rng& rng) {
  if (!ctx.world || !ctx.orf || !ctx.destinations || !ctx.detected) {
    throw std::logic_error("GreedyOraclePlanner needs the world, range finder, destinations and detections");
  }
  const auto& exec = *ctx.executable;
  const std::vector<std::uint8_t>& detected = *ctx.detected;
  // The marks are cleared after each action, so the buffer only needs the right size.
  if (counted_.size() != detected.size()) counted_.assign(detected.size(), 0);
  best_.clear();
  int most = -1;
  for (std::size_t a = 0; a < exec.size(); ++a) {
    if (!exec[a]) continue;
    ctx.orf->cast(*ctx.world, (*ctx.destinations)[a], scan_);
    int fresh = 0;
    // Count each pole once (a pole is hit by several rays), then clear the marks.
    for (const std::int32_t id : scan_.pole) {
      if (id < 0) continue;
      const std::size_t i = static_cast<std::size_t>(id);
      if (!detected[i] && !counted_[i]) {
        counted_[i] = 1;
        ++fresh;
      }
    }
    for (const std::int32_t id : scan_.pole) {
      if (id >= 0) counted_[static_cast<std::size_t>(id)] = 0;
    }
    if (fresh > most) {
      most = fresh;
      best_.assign(1, static_cast<int>(a));
    } else if (fresh == most) {
      best_.push_back(static_cast<int>(a));
    }
  }
  if (best_.empty()) return -1;
  if (best_.size() == 1) return best_.front();
  return best_[static_cast<std::size_t>(rng.below(best_.size()))];
}

}  // namespace amm
