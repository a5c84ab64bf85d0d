// The robot's physical and sensing parameters.
#pragma once

#include "core/def_check.h"
#include "sim/odometry.h"
#include "sim/range_finder.h"

namespace amm {

struct RobotDef {
  double radius = 0.3;  // m, the kinematic body's circle
  RangeFinderDef orf;
  OdometryDef odometry;
  void validate() const {  // radius positive and finite, and each part's
    check_positive(radius, "robot.radius");
    orf.validate();
    odometry.validate();
  }
};

}  // namespace amm
