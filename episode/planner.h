// The planner interface: users plug their own NBV policy in here.
//
// Promise to planners: choose() is called once per step that has an executable action,
// with them marked; it must return the index of an executable action (the episode
// checks), and may draw randomness only from the Rng it is given, so episodes are
// reproducible. explain() draws no randomness and changes nothing choose() returns: a
// caller may ask it before any choose() (amm render --trace does) and get the same episode.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/rng.h"

namespace amm {

class Perception;
class ActionSet;
class World;
class RangeFinder;

// What a planner sees before it chooses the action of step `step`.
struct PlanContext {
  int step = 0;                                           // 1..T
  const std::vector<std::uint8_t>* executable = nullptr;  // one flag per action
  int executable_count = 0;
  std::uint64_t code = 0;                  // the local map descriptor (LMD)
  const Perception* perception = nullptr;  // local map and ICS (null when not perceiving)
  const ActionSet* actions = nullptr;      // the action set (translations in the action frame)
  // Ground truth, for reference policies only (a learned planner must not read it): the
  // simulator's world, its range finder, the true destination pose of every action,
  // which poles (by world id) were detected so far, the true pose and the action frame
  // placed in the world (its heading is what ActionSet::destination reads).
  const World* world = nullptr;
  const RangeFinder* orf = nullptr;
  const std::vector<Pose2>* destinations = nullptr;
  const std::vector<std::uint8_t>* detected = nullptr;
  Pose2 pose{};
  Pose2 frame{};
};

// What a planner weighed for one executable action (Planner::explain): NNQL's Q(s, a)
// and the neighbours of s in engine a it averages; a reference policy's own score and
// count (docs/DESIGN.md, "Reference policies"; support -1 when it has no count).
struct ActionScore {
  int action = -1;
  double value = 0;
  int support = -1;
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
  // What choose() would weigh in `ctx`, one entry per executable action in action order;
  // false (and `out` empty) when the planner has nothing to show (random, forward).
  virtual bool explain(const PlanContext& /*ctx*/, std::vector<ActionScore>& out) {
    out.clear();
    return false;
  }
};

// Uniform over the executable actions.
class RandomPlanner final : public Planner {
 public:
  std::string name() const override { return "random"; }
  int choose(const PlanContext& ctx, Rng& rng) override;
};

}  // namespace amm
