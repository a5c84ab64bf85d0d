// Reference policies (docs/DESIGN.md, "Reference policies"): hand-written planners that
// bound what a learned planner can reach with the same action set. They are methods of
// the experiment (drawn dashed, listed apart), never counted as the paper's methods.
//
// Promise: both are deterministic given the context and the Rng; ForwardPlanner never
// draws from the Rng; GreedyOraclePlanner draws one number only when several actions
// tie for the most new poles.
#pragma once

#include <vector>

#include "episode/planner.h"
#include "sim/range_finder.h"

namespace amm {

// Moves `forward` (default +20 m along the action frame's x-axis: with the ICS, "along
// the structure, the way the robot faces") when that action is executable; otherwise
// the executable action whose translation is closest (Euclidean) to it, the smallest
// action index among equals.
class ForwardPlanner final : public Planner {
 public:
  explicit ForwardPlanner(Vec2 forward = {20.0, 0.0}) : forward_(forward) {}
  std::string name() const override { return "forward"; }
  int choose(const PlanContext& ctx, Rng& rng) override;

 private:
  Vec2 forward_;
};

// Looks ahead with the true map: the executable action whose noise-free scan at its
// destination hits the most poles not detected yet; ties uniformly by the Rng.
class GreedyOraclePlanner final : public Planner {
 public:
  std::string name() const override { return "greedy_oracle"; }
  int choose(const PlanContext& ctx, Rng& rng) override;

 private:
  Scan scan_;
  std::vector<int> best_;
  std::vector<std::uint8_t> counted_;
};

}  // namespace amm
