#include "episode/reference_planners.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "core/def_check.h"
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

void GreedyOraclePlanner::count_fresh(const PlanContext& ctx) {
  if (!ctx.world || !ctx.orf || !ctx.destinations || !ctx.detected) {
    throw std::logic_error("GreedyOraclePlanner needs the world, range finder, destinations and detections");
  }
  const auto& exec = *ctx.executable;
  const std::vector<std::uint8_t>& detected = *ctx.detected;
  // The marks are cleared after each action, so the buffer only needs the right size.
  if (counted_.size() != detected.size()) counted_.assign(detected.size(), 0);
  fresh_.assign(exec.size(), -1);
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
    fresh_[a] = fresh;
  }
}

int GreedyOraclePlanner::choose(const PlanContext& ctx, Rng& rng) {
  count_fresh(ctx);
  best_.clear();
  int most = -1;
  for (std::size_t a = 0; a < fresh_.size(); ++a) {
    const int fresh = fresh_[a];
    if (fresh < 0) continue;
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

bool GreedyOraclePlanner::explain(const PlanContext& ctx, std::vector<ActionScore>& out) {
  count_fresh(ctx);
  out.clear();
  for (std::size_t a = 0; a < fresh_.size(); ++a) {
    if (fresh_[a] >= 0) out.push_back({static_cast<int>(a), static_cast<double>(fresh_[a]), -1});
  }
  return true;
}

// ---------------------------------------------------------------------------------
// LookaheadOraclePlanner

void ReferenceDef::validate() const { check_closed(horizon, 1, kMaxHorizon, "reference.horizon"); }

LookaheadOraclePlanner::LookaheadOraclePlanner(int horizon) : horizon_(horizon) {
  ReferenceDef def;
  def.horizon = horizon;
  def.validate();
}

void LookaheadOraclePlanner::begin_episode() {
  memo_.clear();
  free_memo_.clear();
  world_ = nullptr;
}

std::size_t LookaheadOraclePlanner::PoseKeyHash::operator()(const PoseKey& k) const {
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a over the three bit patterns
  for (const std::uint64_t v : k.bits) {
    h ^= v;
    h *= 1099511628211ULL;
  }
  return static_cast<std::size_t>(h ^ (h >> 29));
}

LookaheadOraclePlanner::PoseKey LookaheadOraclePlanner::key_of(double x, double y, double theta) {
  PoseKey k;
  std::memcpy(&k.bits[0], &x, sizeof x);
  std::memcpy(&k.bits[1], &y, sizeof y);
  std::memcpy(&k.bits[2], &theta, sizeof theta);
  return k;
}

void LookaheadOraclePlanner::prepare(const PlanContext& ctx) {
  if (!ctx.world || !ctx.orf || !ctx.destinations || !ctx.detected || !ctx.actions) {
    throw std::logic_error(
        "LookaheadOraclePlanner needs the world, range finder, actions, destinations and detections");
  }
  // A new episode (or a context from another world): the memo is stale. (explain()
  // and choose() of one decision share a step.)
  if (ctx.world != world_ || ctx.step < last_step_) {
    memo_.clear();
    free_memo_.clear();
  }
  world_ = ctx.world;
  last_step_ = ctx.step;
  ctx_ = &ctx;
  range_ = ctx.orf->def().max_range;
  detected_ = *ctx.detected;
  marked_.clear();
  if (levels_.size() != static_cast<std::size_t>(horizon_) + 1) levels_.resize(static_cast<std::size_t>(horizon_) + 1);
}

const std::vector<std::int32_t>& LookaheadOraclePlanner::poles_seen(const Pose2& pose) {
  auto [it, added] = memo_.try_emplace(key_of(pose.p.x, pose.p.y, pose.theta));
  std::vector<std::int32_t>& poles = it->second;
  if (added) {
    ctx_->orf->cast(*world_, pose, scan_);
    for (const std::int32_t id : scan_.pole)
      if (id >= 0) poles.push_back(id);
    std::sort(poles.begin(), poles.end());
    poles.erase(std::unique(poles.begin(), poles.end()), poles.end());
  }
  return poles;
}

bool LookaheadOraclePlanner::is_free(Vec2 p) {
  auto [it, added] = free_memo_.try_emplace(key_of(p.x, p.y, 0.0));
  if (added) it->second = world_->is_free(p);
  return it->second;
}

int LookaheadOraclePlanner::fresh(const std::vector<std::int32_t>& poles) const {
  int n = 0;
  for (const std::int32_t id : poles) n += !detected_[static_cast<std::size_t>(id)];
  return n;
}

int LookaheadOraclePlanner::mark(const std::vector<std::int32_t>& poles) {
  int n = 0;
  for (const std::int32_t id : poles) {
    if (!detected_[static_cast<std::size_t>(id)]) {
      detected_[static_cast<std::size_t>(id)] = 1;
      marked_.push_back(id);
      ++n;
    }
  }
  return n;
}

void LookaheadOraclePlanner::unmark(int n) {
  for (; n > 0; --n) {
    detected_[static_cast<std::size_t>(marked_.back())] = 0;
    marked_.pop_back();
  }
}

int LookaheadOraclePlanner::bound(Vec2 p, int steps_left) {
  // A pole counts when a ray hits its surface within range: its centre lies within
  // range + pole radius of a pose the sequence reaches.
  const double radius = steps_left * ctx_->actions->reach() + range_ + world_->def().pole_radius;
  world_->poles_near(p, radius, near_, /*sorted=*/false);
  int n = 0;
  for (const int id : near_) n += !detected_[static_cast<std::size_t>(id)];
  return n;
}

int LookaheadOraclePlanner::search(const Pose2& pose, int steps_left, int depth) {
  Level& level = levels_[static_cast<std::size_t>(depth)];
  const int n = mark_executable_with(*world_, *ctx_->actions, range_, pose, ctx_->frame, detected_, level.executable,
                                     level.destinations, scratch_, [this](Vec2 p) { return is_free(p); });
  if (n == 0) return 0;  // the robot stays: a noise-free scan from the same pose sees nothing new
  level.order.clear();
  level.fresh.assign(level.executable.size(), 0);
  for (std::size_t a = 0; a < level.executable.size(); ++a) {
    if (!level.executable[a]) continue;
    level.fresh[a] = fresh(poles_seen(level.destinations[a]));
    level.order.push_back(static_cast<int>(a));
  }
  // Most new poles first, so the bound prunes early; equal counts in index order.
  std::stable_sort(level.order.begin(), level.order.end(), [&level](int a, int b) {
    return level.fresh[static_cast<std::size_t>(a)] > level.fresh[static_cast<std::size_t>(b)];
  });
  if (steps_left == 1) return level.fresh[static_cast<std::size_t>(level.order.front())];
  int best = 0;
  for (const int a : level.order) {
    const std::size_t i = static_cast<std::size_t>(a);
    const Pose2 dest = level.destinations[i];
    const int f = mark(poles_seen(dest));
    if (f + bound(dest.p, steps_left - 1) > best) best = std::max(best, f + search(dest, steps_left - 1, depth + 1));
    unmark(f);
  }
  return best;
}

void LookaheadOraclePlanner::evaluate(const PlanContext& ctx, bool exact) {
  prepare(ctx);
  const auto& exec = *ctx.executable;
  const auto& dest = *ctx.destinations;
  root_value_.assign(exec.size(), -1);
  root_fresh_.assign(exec.size(), -1);
  std::vector<int>& order = levels_[0].order;
  order.clear();
  for (std::size_t a = 0; a < exec.size(); ++a) {
    if (!exec[a]) continue;
    root_fresh_[a] = fresh(poles_seen(dest[a]));
    order.push_back(static_cast<int>(a));
  }
  std::stable_sort(order.begin(), order.end(), [this](int a, int b) {
    return root_fresh_[static_cast<std::size_t>(a)] > root_fresh_[static_cast<std::size_t>(b)];
  });
  int best = -1;
  for (const int a : order) {
    const std::size_t i = static_cast<std::size_t>(a);
    const int f = mark(poles_seen(dest[i]));
    // Without `exact`, an action that cannot even tie the best is left at -1.
    if (horizon_ == 1) {
      root_value_[i] = f;
    } else if (exact || f + bound(dest[i].p, horizon_ - 1) >= best) {
      root_value_[i] = f + search(dest[i], horizon_ - 1, 1);
    }
    best = std::max(best, root_value_[i]);
    unmark(f);
  }
}

int LookaheadOraclePlanner::choose(const PlanContext& ctx, Rng& rng) {
  evaluate(ctx, /*exact=*/false);
  const std::size_t n = root_value_.size();
  int best = -1, best_fresh = -1;
  for (std::size_t a = 0; a < n; ++a) {
    if (root_value_[a] > best || (root_value_[a] == best && root_fresh_[a] > best_fresh)) {
      best = root_value_[a];
      best_fresh = root_fresh_[a];
    }
  }
  if (best < 0) return -1;
  tied_.assign(n, 0);
  int count = 0;
  for (std::size_t a = 0; a < n; ++a) {
    if (root_value_[a] == best && root_fresh_[a] == best_fresh) {
      tied_[a] = 1;
      ++count;
    }
  }
  PlanContext among = ctx;
  among.executable = &tied_;
  among.executable_count = count;
  return forward_.choose(among, rng);
}

bool LookaheadOraclePlanner::explain(const PlanContext& ctx, std::vector<ActionScore>& out) {
  evaluate(ctx, /*exact=*/true);
  out.clear();
  for (std::size_t a = 0; a < root_value_.size(); ++a) {
    if (root_value_[a] >= 0) out.push_back({static_cast<int>(a), static_cast<double>(root_value_[a]), root_fresh_[a]});
  }
  return true;
}

}  // namespace amm
