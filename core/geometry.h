// Plane geometry in the world frame: x right, y up, metres, radians.
#pragma once

#include <cmath>

namespace amm {

struct Vec2 {
  double x = 0, y = 0;
  Vec2 operator+(Vec2 o) const { return {x + o.x, y + o.y}; }
  Vec2 operator-(Vec2 o) const { return {x - o.x, y - o.y}; }
  Vec2 operator*(double s) const { return {x * s, y * s}; }
  double dot(Vec2 o) const { return x * o.x + y * o.y; }
  double norm2() const { return x * x + y * y; }
  double norm() const { return std::sqrt(norm2()); }
  bool operator==(const Vec2&) const = default;
};

inline Vec2 rotate(Vec2 v, double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  return {c * v.x - s * v.y, s * v.x + c * v.y};
}

// Angle wrapped to (-pi, pi].
inline double wrap_angle(double a) {
  a = std::remainder(a, 2.0 * M_PI);
  return a <= -M_PI ? a + 2.0 * M_PI : a;
}

inline double deg2rad(double d) { return d * (M_PI / 180.0); }
inline double rad2deg(double r) { return r * (180.0 / M_PI); }

// A robot pose: position and heading (the direction of its x-axis).
struct Pose2 {
  Vec2 p;
  double theta = 0;
  // A point given in this pose's frame, expressed in the parent frame.
  Vec2 apply(Vec2 local) const { return p + rotate(local, theta); }
  // A parent-frame point expressed in this pose's frame.
  Vec2 inverse_apply(Vec2 world) const { return rotate(world - p, -theta); }
  Pose2 compose(const Pose2& rel) const { return {apply(rel.p), wrap_angle(theta + rel.theta)}; }
  // The parent frame in this pose's frame: compose(inverse()) is the identity.
  Pose2 inverse() const { return {inverse_apply(Vec2{0, 0}), -theta}; }
  bool operator==(const Pose2&) const = default;
};

// Axis-aligned box.
struct Box {
  Vec2 lo, hi;
  Box grown(double m) const { return {{lo.x - m, lo.y - m}, {hi.x + m, hi.y + m}}; }
};

}  // namespace amm
