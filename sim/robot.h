// The robot's physical and sensing parameters.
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
