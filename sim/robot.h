// The robot's physical and sensing parameters (SPEC 3).
#pragma once

#include "sim/odometry.h"
#include "sim/range_finder.h"

namespace amm {

struct RobotDef {
  double radius = 0.3;  // m, the kinematic body's circle
  RangeFinderDef orf;
  OdometryDef odometry;
};

}  // namespace amm
