// The planner interface: users plug their own NBV policy in here.
//
// Promise to planners: choose() is called once per step that has an executable action,
// with them marked; it must return the index of an executable action (the episode
// checks), and may draw randomness only from the Rng it is given, so episodes are
// reproducible.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/rng.h"

namespace amm {

class Perception;
class ActionSet;
class World;
class RangeFinder;
struct Pose2;

// What a planner sees before it chooses the action of step `step`.
struct PlanContext {
  int step = 0;  // 1..T
  const std::vector<std::uint8_t>* executable = nullptr;  // one flag per action
  int executable_count = 0;
  std::uint64_t code = 0;                 // the local map descriptor (LMD)
  const Perception* perception = nullptr; // local map and ICS (null when not perceiving)
  const ActionSet* actions = nullptr;     // the action set (translations in the action frame)
  // Ground truth, for reference policies only (a learned planner must not read it): the
  // simulator's world, its range finder, the true destination pose of every action,
  // and which poles (by world id) were detected so far.
  const World* world = nullptr;
  const RangeFinder* orf = nullptr;
  const std::vector<Pose2>* destinations = nullptr;
  const std::vector<std::uint8_t>* detected = nullptr;
};

class Planner {
 public:
  virtual ~Planner() = default;
  virtual std::string name() const = 0;
  virtual void begin_episode() {}
  // Called only when at least one action is executable.
  virtual int choose(const PlanContext& ctx, Rng& rng) = 0;
  // The outcome of the chosen action: the reward (newly detected poles). The next
  // state arrives with the next choose() (a step with nothing executable is skipped:
  // the robot stays and no action is observed), or end_episode() after the last step.
  virtual void observe(int /*action*/, double /*reward*/) {}
  virtual void end_episode() {}
};

// Uniform over the executable actions.
class RandomPlanner final : public Planner {
 public:
  std::string name() const override { return "random"; }
  int choose(const PlanContext& ctx, Rng& rng) override;
};

}  // namespace amm
