#include "sim/range_finder.h"

#include <box2d/box2d.h>

#include <algorithm>
#include <cmath>

#include "core/def_check.h"
#include "sim/world.h"

namespace amm {

Vec2 Scan::end_point(int k) const {
  const double a = pose.theta + angle(k);
  const double r = range[static_cast<std::size_t>(k)];
  return {pose.p.x + r * std::cos(a), pose.p.y + r * std::sin(a)};
}

double ray_circle(Vec2 origin, Vec2 dir, Vec2 center, double radius) {
  // |origin + t*dir - center|^2 = r^2 with |dir| = 1: t^2 + 2bt + c = 0.
  const Vec2 s = origin - center;
  const double b = s.dot(dir);
  const double c = s.norm2() - radius * radius;
  const double disc = b * b - c;
  if (disc < 0) return -1;
  const double t = -b - std::sqrt(disc);
  return t >= 0 ? t : -1;
}

void RangeFinderDef::validate() const {
  check_closed(rays, 1, 36000, "orf.rays");
  check_positive(resolution_deg, 360, "orf.resolution_deg");
  check_positive(max_range, "orf.max_range");
  check_at_least(range_noise, 0, "orf.range_noise");
  check_closed(dropout, 0, 1, "orf.dropout");
}

RangeFinder::RangeFinder(const RangeFinderDef& def) : def_(validated(def)), resolution_(deg2rad(def.resolution_deg)) {
  // Robot-frame ray directions, computed once.
  for (int k = 0; k < def_.rays; ++k) {
    cos_.push_back(std::cos(k * resolution_));
    sin_.push_back(std::sin(k * resolution_));
  }
  full_circle_ = std::fabs(def_.rays * resolution_ - 2.0 * M_PI) < 1e-9;
}

void RangeFinder::reset(const Pose2& pose, Scan& out) const {
  const auto n = static_cast<std::size_t>(def_.rays);
  out.pose = pose;
  out.resolution = resolution_;
  out.max_range = def_.max_range;
  out.range.assign(n, static_cast<float>(def_.max_range));
  out.pole.assign(n, -1);
  out.valid.assign(n, 1);
}

void RangeFinder::cast(const World& world, const Pose2& pose, Scan& out) const {
  reset(pose, out);
  const double r = world.def().pole_radius;
  const double max_range = def_.max_range;
  world.poles_near(pose.p, max_range + r, near_, /*sorted=*/false);
  best_.assign(out.range.size(), max_range);
  const int rays = def_.rays;
  const double ch = std::cos(pose.theta), sh = std::sin(pose.theta);
  const double inv_res = 1.0 / resolution_;
  for (const int id : near_) {
    const Vec2 c = world.pole(id);
    const Vec2 d = c - pose.p;
    const double dist2 = d.norm2();
    if (dist2 <= r * r) continue;  // inside a pole: the start-pose and move rules prevent it
    auto test_ray = [&](std::size_t i) {
      const Vec2 dir{ch * cos_[i] - sh * sin_[i], sh * cos_[i] + ch * sin_[i]};
      const double t = ray_circle(pose.p, dir, c, r);
      if (t < 0 || t > max_range) return;
      // Closest hit; of equally close poles the smallest id (visiting order is free).
      if (t < best_[i] || (t == best_[i] && (out.pole[i] < 0 || id < out.pole[i]))) {
        best_[i] = t;
        out.pole[i] = id;
      }
    };
    // The rays that can touch this pole lie within its angular half-width of the bearing
    // (robot frame, in [0, 2pi)); one ray of margin each side, the exact test decides.
    double bearing = std::atan2(d.x * -sh + d.y * ch, d.x * ch + d.y * sh);
    if (bearing < 0) bearing += 2.0 * M_PI;
    const double half = std::asin(std::min(1.0, r / std::sqrt(dist2)));
    const int k0 = static_cast<int>(std::floor((bearing - half) * inv_res));
    const int k1 = static_cast<int>(std::ceil((bearing + half) * inv_res));
    if (full_circle_) {
      for (int k = k0; k <= k1; ++k) test_ray(static_cast<std::size_t>((k % rays + rays) % rays));
    } else {
      // A partial fan: the pole's extent may cross the 0/2pi seam either way.
      for (const double shift : {-2.0 * M_PI, 0.0, 2.0 * M_PI}) {
        const int lo = std::max(0, static_cast<int>(std::floor((bearing - half + shift) * inv_res)));
        const int hi = std::min(rays - 1, static_cast<int>(std::ceil((bearing + half + shift) * inv_res)));
        for (int k = lo; k <= hi; ++k) test_ray(static_cast<std::size_t>(k));
      }
    }
  }
  for (std::size_t k = 0; k < best_.size(); ++k) out.range[k] = static_cast<float>(best_[k]);
}

namespace {
class ClosestPole final : public b2RayCastCallback {
 public:
  float ReportFixture(b2Fixture* fixture, const b2Vec2&, const b2Vec2&, float fraction) override {
    const int id = World::pole_of(fixture);
    if (id < 0) return -1.0f;  // the robot itself: ignore
    pole = id;
    this->fraction = fraction;
    return fraction;  // clip the ray here: later reports are closer
  }
  int pole = -1;
  float fraction = 1.0f;
};
}  // namespace

void RangeFinder::cast_per_ray(const World& world, const Pose2& pose, Scan& out) const {
  reset(pose, out);
  const b2Vec2 p1(static_cast<float>(pose.p.x), static_cast<float>(pose.p.y));
  for (int k = 0; k < def_.rays; ++k) {
    const double a = pose.theta + k * resolution_;
    const b2Vec2 p2(static_cast<float>(pose.p.x + def_.max_range * std::cos(a)),
                    static_cast<float>(pose.p.y + def_.max_range * std::sin(a)));
    ClosestPole cb;
    world.box2d().RayCast(&cb, p1, p2);
    if (cb.pole >= 0) {
      out.pole[static_cast<std::size_t>(k)] = cb.pole;
      out.range[static_cast<std::size_t>(k)] = static_cast<float>(cb.fraction * def_.max_range);
    }
  }
}

void RangeFinder::corrupt(Scan& scan, Rng& rng) const {
  if (def_.range_noise <= 0 && def_.dropout <= 0) return;
  for (std::size_t k = 0; k < scan.range.size(); ++k) {
    if (def_.dropout > 0 && rng.bernoulli(def_.dropout)) {
      scan.valid[k] = 0;
      scan.pole[k] = -1;
      scan.range[k] = static_cast<float>(def_.max_range);
      continue;
    }
    if (def_.range_noise > 0 && scan.pole[k] >= 0) {
      const double v = scan.range[k] + rng.normal(0, def_.range_noise);
      scan.range[k] = static_cast<float>(std::clamp(v, 0.0, def_.max_range));
    }
  }
}

void cast_reference(const PoleMap& map, double pole_radius, const RangeFinderDef& def, const Pose2& pose, Scan& out) {
  const auto n = static_cast<std::size_t>(def.rays);
  out.pose = pose;
  out.resolution = deg2rad(def.resolution_deg);
  out.max_range = def.max_range;
  out.range.assign(n, static_cast<float>(def.max_range));
  out.pole.assign(n, -1);
  out.valid.assign(n, 1);
  for (std::size_t k = 0; k < n; ++k) {
    const double a = pose.theta + static_cast<double>(k) * out.resolution;
    const Vec2 dir{std::cos(a), std::sin(a)};
    double best = def.max_range;
    for (std::size_t i = 0; i < map.size(); ++i) {
      const double t = ray_circle(pose.p, dir, map.poles[i].pos(), pole_radius);
      // Closest hit; of equally close poles the smallest id (poles are visited in id order).
      if (t >= 0 && t <= def.max_range && (out.pole[k] < 0 || t < best)) {
        best = t;
        out.pole[k] = static_cast<std::int32_t>(i);
      }
    }
    out.range[k] = static_cast<float>(best);
  }
}

}  // namespace amm
