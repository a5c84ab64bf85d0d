#include "learning/ground_feature.h"

#include <cmath>

#include "perception/known_ground.h"
#include "perception/perception.h"

namespace amm {

namespace {
int bin(double d, double range) { return d <= range ? 0 : d <= 3 * range ? 1 : 2; }
}  // namespace

int ground_feature(const NnqlDef& def, const LocalMap& map, const Pose2& robot, const Pose2& frame) {
  if (def.ground == NnqlGround::None) return 0;
  KnownGround ground(map, kGroundCell);
  const double theta = def.ground == NnqlGround::Axis ? frame.theta : robot.theta;
  const Vec2 dir{std::cos(theta), std::sin(theta)};
  const double ahead = ground.unknown_along(robot.p, dir, kGroundSearch);
  if (def.ground == NnqlGround::Ahead || def.ground == NnqlGround::Axis) {
    if (ahead <= def.ground_range) return 0;
    const double behind = ground.unknown_along(robot.p, dir * -1.0, kGroundSearch);
    return ahead <= behind ? 1 : 2;  // both +infinity: 1
  }
  const double behind = ground.unknown_along(robot.p, dir * -1.0, kGroundSearch);
  return 3 * bin(ahead, def.ground_range) + bin(behind, def.ground_range);
}

GroundDistances ground_distances(const LocalMap& map, const Pose2& robot, const Pose2& frame) {
  KnownGround ground(map, kGroundCell);
  const Vec2 heading{std::cos(robot.theta), std::sin(robot.theta)};
  const Vec2 axis{std::cos(frame.theta), std::sin(frame.theta)};
  GroundDistances d;
  d.ahead = ground.unknown_along(robot.p, heading, kGroundSearch);
  d.behind = ground.unknown_along(robot.p, heading * -1.0, kGroundSearch);
  d.axis_ahead = ground.unknown_along(robot.p, axis, kGroundSearch);
  d.axis_behind = ground.unknown_along(robot.p, axis * -1.0, kGroundSearch);
  return d;
}

GroundDistances ground_distances(const Perception& perception) {
  return ground_distances(perception.local_map(), perception.robot(), perception.frame());
}

int ground_feature(const NnqlDef& def, const Perception& perception) {
  return ground_feature(def, perception.local_map(), perception.robot(), perception.frame());
}

}  // namespace amm
