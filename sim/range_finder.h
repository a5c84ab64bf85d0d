// The omni-directional range finder (ORF).
//
// Promise: ray k points at robot-frame angle k * resolution (ray 0 along the heading,
// counter-clockwise); it returns the closest pole hit within max_range, its range and
// end point, or a miss (range = max_range, pole = -1). Three implementations agree ray
// by ray (grazing rays aside):
//   cast()          one Box2D AABB query, exact ray-circle tests only on the rays each
//                   nearby pole's angular extent covers (production);
//   cast_per_ray()  one b2World::RayCast per ray (Box2D's own, the baseline);
//   cast_reference  analytic ray-circle against every pole (obviously right, for tests).
// Noise and dropout are applied separately by corrupt(), from the caller's Rng.
#pragma once

#include <cstdint>
#include <vector>

#include "core/rng.h"
#include "sim/pole_map.h"

namespace amm {

class World;

struct RangeFinderDef {
  int rays = 360;
  double resolution_deg = 1.0;
  double max_range = 10.0;   // m
  double range_noise = 0.0;  // std dev (m) of Gaussian noise added to hit ranges
  double dropout = 0.0;      // probability that a ray returns nothing at all
  // Throws InputError unless rays in [1, 36000], resolution_deg in (0, 360], max_range
  // positive, range_noise at least 0 and dropout in [0, 1].
  void validate() const;
};

struct Scan {
  Pose2 pose;             // the true pose the scan was taken from (world frame)
  double resolution = 0;  // rad
  double max_range = 0;
  std::vector<float> range;
  std::vector<std::int32_t> pole;   // hit pole id, or -1
  std::vector<std::uint8_t> valid;  // 0: dropped (no return; says nothing about free space)

  int rays() const { return static_cast<int>(range.size()); }
  double angle(int k) const { return k * resolution; }  // robot frame
  Vec2 end_point(int k) const;                          // world frame
  bool hit(int k) const { return pole[static_cast<std::size_t>(k)] >= 0; }
};

class RangeFinder {
 public:
  explicit RangeFinder(const RangeFinderDef& def);  // def.validate() first
  const RangeFinderDef& def() const { return def_; }

  void cast(const World& world, const Pose2& pose, Scan& out) const;
  void cast_per_ray(const World& world, const Pose2& pose, Scan& out) const;
  // Gaussian range noise on hits (clamped to [0, max_range]) and per-ray dropout.
  void corrupt(Scan& scan, Rng& rng) const;

 private:
  void reset(const Pose2& pose, Scan& out) const;

  RangeFinderDef def_;
  double resolution_;              // rad
  std::vector<double> cos_, sin_;  // robot-frame ray directions
  bool full_circle_ = false;       // rays * resolution = 360 degrees
  mutable std::vector<int> near_;  // scratch for cast() (a RangeFinder is used by one thread)
  mutable std::vector<double> best_;
};

void cast_reference(const PoleMap& map, double pole_radius, const RangeFinderDef& def, const Pose2& pose, Scan& out);

// Distance along a unit ray from `origin` to a circle, or a negative value for a miss.
// The origin must lie outside the circle.
double ray_circle(Vec2 origin, Vec2 dir, Vec2 center, double radius);

}  // namespace amm
