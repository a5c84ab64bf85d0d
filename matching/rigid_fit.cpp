#include "matching/rigid_fit.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace amm {

std::optional<Pose2> fit_rigid_2d(const std::vector<Vec2>& from, const std::vector<Vec2>& to) {
  const std::size_t n = from.size();
  if (n < 2 || to.size() != n) return std::nullopt;
  Eigen::Vector2d mf = Eigen::Vector2d::Zero(), mt = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    mf += Eigen::Vector2d(from[i].x, from[i].y);
    mt += Eigen::Vector2d(to[i].x, to[i].y);
  }
  mf /= static_cast<double>(n);
  mt /= static_cast<double>(n);
  // Cross-covariance H = sum (f - mf)(t - mt)^T. The rotation maximising
  // sum (t - mt) . R (f - mf) is theta = atan2(H01 - H10, H00 + H11): the 2D case of
  // Umeyama's SVD solution, written in closed form (it can never be a reflection).
  Eigen::Matrix2d h = Eigen::Matrix2d::Zero();
  double spread = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d f = Eigen::Vector2d(from[i].x, from[i].y) - mf;
    const Eigen::Vector2d t = Eigen::Vector2d(to[i].x, to[i].y) - mt;
    h += f * t.transpose();
    spread += f.squaredNorm();
  }
  const double sn = h(0, 1) - h(1, 0), cs = h(0, 0) + h(1, 1);
  if (!(spread > 0) || (sn == 0 && cs == 0)) return std::nullopt;
  const double theta = std::atan2(sn, cs);
  const Eigen::Vector2d t = mt - Eigen::Rotation2Dd(theta) * mf;
  return Pose2{{t.x(), t.y()}, wrap_angle(theta)};
}

}  // namespace amm
