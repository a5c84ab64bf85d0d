#include "episode/action_set.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "core/def_check.h"

namespace amm {

void ActionSetDef::validate() const {
  if (translation_steps.empty()) fail_def("actions.translation_steps", "must not be empty");
  if (rotations_deg.empty()) fail_def("actions.rotations_deg", "must not be empty");
  for (double s : translation_steps) check_positive(s, "actions.translation_steps");
  for (double r : rotations_deg) check_closed(r, -360, 360, "actions.rotations_deg");
}

ActionSet::ActionSet(const ActionSetDef& def) {
  def.validate();
  std::set<double> offsets{0.0};
  for (double s : def.translation_steps) {
    offsets.insert(s);
    offsets.insert(-s);
  }
  for (double x : offsets) {
    for (double y : offsets) {
      if (x == 0 && y == 0) continue;
      for (double r : def.rotations_deg) {
        actions_.push_back({{x, y}, deg2rad(r)});
        reach_ = std::max(reach_, std::hypot(x, y));
      }
    }
  }
}

Pose2 ActionSet::destination(const Pose2& from, const Pose2& frame, int a) const {
  const Action& act = (*this)[a];
  const Vec2 move = rotate(act.translation, frame.theta);
  return {from.p + move, wrap_angle(std::atan2(move.y, move.x) + act.rotation)};
}

}  // namespace amm
