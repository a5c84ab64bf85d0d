// Odometry: the robot's own estimate of its motion.
//
// Promise: the estimate lives in the odometry frame (the true pose at t = 0 is its
// origin); with zero noise it equals the true pose expressed in that frame exactly.
// Noise per move: translation std = translation_noise * distance moved, rotation std
// = rotation_noise_deg, drawn from the caller's Rng.
#pragma once

#include "core/def_check.h"
#include "core/geometry.h"
#include "core/rng.h"

namespace amm {

struct OdometryDef {
  double translation_noise = 0.0;   // std dev per metre moved (fraction)
  double rotation_noise_deg = 0.0;  // std dev per move (degrees)
  void validate() const {           // both at least 0 and finite
    check_at_least(translation_noise, 0, "odometry.translation_noise");
    check_at_least(rotation_noise_deg, 0, "odometry.rotation_noise_deg");
  }
};

class Odometry {
 public:
  explicit Odometry(const OdometryDef& def) : def_(validated(def)) {}
  void reset() { estimate_ = Pose2{}; }
  // The robot moved from true pose `from` to `to`.
  void move(const Pose2& from, const Pose2& to, Rng& rng);
  const Pose2& estimate() const { return estimate_; }

 private:
  OdometryDef def_;
  Pose2 estimate_;
};

}  // namespace amm
