// The NBV action set.
//
// Promise: actions are translations (x, y) with x, y in {0, ±s : s in translation_steps}
// and |x| + |y| > 0 (24 actions by default), each combined with every extra rotation in
// rotations_deg (default {0}); listed in a fixed order (x ascending, then y, then
// rotation). A translation is expressed in a frame (the robot's, or the ICS); after it
// the robot faces the direction it moved, plus the action's extra rotation.
#pragma once

#include <vector>

#include "core/geometry.h"

namespace amm {

struct ActionSetDef {
  std::vector<double> translation_steps{10, 20};  // m
  std::vector<double> rotations_deg{0};
  // Throws InputError unless there is at least one translation step, each positive and
  // finite, and at least one rotation, each in [-360, 360] degrees.
  void validate() const;
};

struct Action {
  Vec2 translation;     // in the action frame
  double rotation = 0;  // rad, added to the heading of the move
};

class ActionSet {
 public:
  explicit ActionSet(const ActionSetDef& def);  // def.validate() first
  int size() const { return static_cast<int>(actions_.size()); }
  const Action& operator[](int i) const { return actions_[static_cast<std::size_t>(i)]; }
  const std::vector<Action>& all() const { return actions_; }
  // Longest translation, m.
  double reach() const { return reach_; }
  // Pose after taking action `a` expressed in `frame` (its heading matters, its position
  // is ignored) from robot pose `from`.
  Pose2 destination(const Pose2& from, const Pose2& frame, int a) const;

 private:
  std::vector<Action> actions_;
  double reach_ = 0;
};

}  // namespace amm
