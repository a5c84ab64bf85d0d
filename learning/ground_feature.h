// NNQL's new-ground feature (learning/nnql.h, NnqlGround; docs/DESIGN.md, "NNQL: a state
// that shows new ground"): what the agent's own local map says about unexplored ground
// straight ahead of and behind the robot. A learned planner's input: it reads only the
// perception (the local map and the robot's pose in it), never the world.
//
// Promise: with d_ahead and d_behind the distances from the robot's position, along its
// heading and against it, to the first unknown cell of the local map's 1 m lattice
// (perception/known_ground.h, KnownGround::unknown_along, out to kGroundSearch metres;
// +infinity when none), ground_feature() is, for `ahead`: 0 when d_ahead <= ground_range,
// else 1 when d_ahead <= d_behind (also when neither is found), else 2; for
// `ahead_behind`: 3 bin(d_ahead) + bin(d_behind) with bin(d) = 0 for d <= ground_range,
// 1 for d <= 3 ground_range, else 2; for `axis`: as `ahead` with the distances along the
// action frame's +x axis and against it (`frame`'s heading) in place of the robot's
// heading; for `none`: 0. A pure function of the local map and the two poses.
#pragma once

#include "learning/nnql.h"

namespace amm {

class Perception;
struct Pose2;
class LocalMap;

inline constexpr double kGroundCell = 1.0;      // m, the lattice (the frontier policy's cell)
inline constexpr double kGroundSearch = 200.0;  // m, how far along each ray unknown ground is sought

// The four distances the features read, for an observer that wants them whole (the Python
// Env's `ground` observation, docs/PYTHON.md): from robot.p to the first unknown cell
// along robot's heading (ahead) and against it (behind), and along frame's heading and
// against it (axis_ahead, axis_behind), each as KnownGround::unknown_along out to
// kGroundSearch metres, +infinity when none. ground_feature() is a function of them.
struct GroundDistances {
  double ahead = 0, behind = 0, axis_ahead = 0, axis_behind = 0;
};
GroundDistances ground_distances(const LocalMap& map, const Pose2& robot, const Pose2& frame);
GroundDistances ground_distances(const Perception& perception);

// The feature of a robot at `robot` with the action frame `frame` (both in the
// local-map frame; only frame's heading is read) in `map`.
int ground_feature(const NnqlDef& def, const LocalMap& map, const Pose2& robot, const Pose2& frame);
// The same for the perception's local map, robot pose and frame.
int ground_feature(const NnqlDef& def, const Perception& perception);

}  // namespace amm
