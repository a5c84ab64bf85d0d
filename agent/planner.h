// The planner interface: users plug their own NBV policy in here (SPEC 4, 6).
//
// Promise to planners: choose() is called once per step with the executable actions
// marked; it must return the index of an executable action (the episode checks), and
// may draw randomness only from the Rng it is given, so episodes are reproducible.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/rng.h"

namespace amm {

struct PlanContext {
  int step = 0;  // 1..T
  const std::vector<std::uint8_t>* executable = nullptr;  // one flag per action
  int executable_count = 0;
};

class Planner {
 public:
  virtual ~Planner() = default;
  virtual std::string name() const = 0;
  virtual void begin_episode() {}
  // Called only when at least one action is executable.
  virtual int choose(const PlanContext& ctx, Rng& rng) = 0;
  // The outcome of the chosen action: the reward (newly detected poles).
  virtual void observe(int /*action*/, double /*reward*/) {}
};

// Uniform over the executable actions.
class RandomPlanner final : public Planner {
 public:
  std::string name() const override { return "random"; }
  int choose(const PlanContext& ctx, Rng& rng) override;
};

}  // namespace amm
