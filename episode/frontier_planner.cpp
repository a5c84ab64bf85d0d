// FrontierPlanner (episode/reference_planners.h): frontier exploration on the agent's
// own local map. Reads the context's perception, actions and executable flags only.
#include <cmath>
#include <limits>
#include <stdexcept>

#include "episode/action_set.h"
#include "episode/reference_planners.h"
#include "perception/perception.h"

namespace amm {

FrontierPlanner::FrontierPlanner(double cell, double search_radius) : cell_(cell), search_radius_(search_radius) {
  if (!(cell > 0) || !std::isfinite(cell) || !(search_radius >= 0) || !std::isfinite(search_radius))
    throw std::invalid_argument("FrontierPlanner: cell must be positive and search_radius non-negative, both finite");
}

void FrontierPlanner::score(const PlanContext& ctx) {
  if (!ctx.perception || !ctx.actions || !ctx.executable)
    throw std::logic_error("FrontierPlanner needs the perception, the action set and the executable flags");
  const Perception& perception = *ctx.perception;
  ground_.emplace(perception.local_map(), cell_);
  KnownGround& ground = *ground_;
  const double range = perception.def().ics.range;  // the ORF range (make_episode_setup)
  const Pose2& own = perception.robot();
  const auto& exec = *ctx.executable;
  gain_.assign(exec.size(), -1);
  reaches_.assign(exec.size(), 0);
  dest_.assign(exec.size(), Vec2{});
  for (std::size_t a = 0; a < exec.size(); ++a) {
    if (!exec[a]) continue;
    const Vec2 d = ctx.actions->destination(own, perception.frame(), static_cast<int>(a)).p;
    dest_[a] = d;
    int unknown = 0;
    bool reaches = false;
    for (std::int64_t y = ground.cell_of(d.y - range); y <= ground.cell_of(d.y + range); ++y) {
      for (std::int64_t x = ground.cell_of(d.x - range); x <= ground.cell_of(d.x + range); ++x) {
        if ((ground.centre(x, y) - d).norm2() > range * range) continue;
        if (ground.state(x, y) == GroundCell::Unknown)
          ++unknown;
        else if (!reaches && ground.frontier(x, y))
          reaches = true;
      }
    }
    gain_[a] = unknown;
    reaches_[a] = reaches;
  }
}

int FrontierPlanner::choose(const PlanContext& ctx, Rng&) {
  score(ctx);
  const std::size_t n = gain_.size();
  int best = -1;
  double best_score = 0;
  for (std::size_t a = 0; a < n; ++a) {
    if (gain_[a] < 0 || !reaches_[a]) continue;
    const double per_metre = gain_[a] * cell_ * cell_ / (*ctx.actions)[static_cast<int>(a)].translation.norm();
    if (best < 0 || per_metre > best_score) {
      best = static_cast<int>(a);
      best_score = per_metre;
    }
  }
  if (best >= 0) return best;
  // No destination sees a frontier: head for the frontier cell nearest the robot,
  // searched ring by ring (Chebyshev radius r in cells) until no nearer one can follow.
  const Vec2 own = ctx.perception->robot().p;
  KnownGround& ground = *ground_;
  const std::int64_t ox = ground.cell_of(own.x), oy = ground.cell_of(own.y);
  const auto rings = static_cast<std::int64_t>(std::ceil(search_radius_ / cell_));
  double nearest = std::numeric_limits<double>::infinity();
  Vec2 target{};
  for (std::int64_t r = 0; r <= rings && (r - 1) * cell_ <= nearest; ++r) {
    for (std::int64_t y = oy - r; y <= oy + r; ++y) {
      const bool edge_row = y == oy - r || y == oy + r;
      for (std::int64_t x = ox - r; x <= ox + r; x += edge_row || r == 0 ? 1 : 2 * r) {
        if (!ground.frontier(x, y)) continue;
        const Vec2 centre = ground.centre(x, y);
        const double dist = (centre - own).norm();
        if (dist < nearest) {  // ties: the first in ring order (rows up, then x ascending)
          nearest = dist;
          target = centre;
        }
      }
    }
  }
  double best_d2 = 0;
  for (std::size_t a = 0; a < n; ++a) {
    if (gain_[a] < 0) continue;
    const double d2 = std::isfinite(nearest) ? (dest_[a] - target).norm2() : 0.0;
    if (best < 0 || d2 < best_d2) {
      best = static_cast<int>(a);
      best_d2 = d2;
    }
  }
  return best;
}

bool FrontierPlanner::explain(const PlanContext& ctx, std::vector<ActionScore>& out) {
  score(ctx);
  out.clear();
  for (std::size_t a = 0; a < gain_.size(); ++a) {
    if (gain_[a] < 0) continue;
    const double per_metre = gain_[a] * cell_ * cell_ / (*ctx.actions)[static_cast<int>(a)].translation.norm();
    out.push_back({static_cast<int>(a), reaches_[a] ? per_metre : -1.0, gain_[a]});
  }
  return true;
}

}  // namespace amm
