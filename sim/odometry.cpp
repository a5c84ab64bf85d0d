#include "sim/odometry.h"

namespace amm {

void Odometry::move(const Pose2& from, const Pose2& to, Rng& rng) {
  // The true motion in the robot's frame at `from`.
  Vec2 d = from.inverse_apply(to.p);
  double dtheta = wrap_angle(to.theta - from.theta);
  if (def_.translation_noise > 0) {
    const double sigma = def_.translation_noise * d.norm();
    d.x += rng.normal(0, sigma);
    d.y += rng.normal(0, sigma);
  }
  if (def_.rotation_noise_deg > 0) dtheta += rng.normal(0, deg2rad(def_.rotation_noise_deg));
  estimate_ = estimate_.compose({d, dtheta});
}

}  // namespace amm
