#include "tests/perception/ics_shift.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/rng.h"
#include "perception/local_map.h"
#include "tests/support/scenes.h"

namespace amm::test {

const char* edge_scene_name(EdgeScene s) { return s == EdgeScene::Corner ? "corner" : "edge"; }

namespace {

// Poles by the layouts' rule from `from` towards `to` (each r * spacing after the last).
void side(std::vector<Vec2>& out, Vec2 from, Vec2 to, Rng& rng) {
  const Vec2 d = to - from;
  const double len = d.norm();
  const Vec2 u = d * (1.0 / len);
  for (double s = 0; s <= len; s += rng.uniform() * 1.0) out.push_back(from + u * s);
}

double axis_gap_deg(double a, double b, double period) {
  const double d = std::fmod(std::fabs(rad2deg(a) - rad2deg(b)), period);
  return std::min(d, period - d);
}

}  // namespace

ShiftedScene shifted_scene(EdgeScene scene, double fraction, double range, std::uint64_t seed, std::uint64_t index) {
  const std::string stage = std::string("ics-shift/") + edge_scene_name(scene);
  Rng rng = Rng::stream(seed, stage, index);
  std::vector<Vec2> poles;
  Vec2 robot;
  if (scene == EdgeScene::Edge) {
    side(poles, {-15, 0}, {15, 0}, rng);
    const double off = rng.uniform(0.5, 8.0);
    robot = {rng.uniform(-3, 3), rng.uniform() < 0.5 ? off : -off};
  } else {
    side(poles, {15, 0}, {0, 0}, rng);
    side(poles, {0, 0}, {0, 15}, rng);
    do {
      robot = {rng.uniform(-2, 8), rng.uniform(-2, 8)};
    } while (std::fabs(robot.x) < 0.5 || std::fabs(robot.y) < 0.5);
  }
  const double phi = rng.uniform(0, M_PI);
  const double heading = rng.uniform(-M_PI, M_PI);
  // The shift, on the poles within the range, from its own stream (so every fraction
  // shifts the same scene, seen from the same pose).
  Rng shift = Rng::stream(seed, stage + "/shift", index);
  std::vector<Vec2> near;
  for (Vec2 p : poles) {
    if ((p - robot).norm2() <= range * range) near.push_back(p);
  }
  const long ops = std::lround(fraction * static_cast<double>(near.size()));
  for (long k = 0; k < ops; ++k) {
    if (shift.uniform() < 0.5 || near.empty()) {
      Vec2 p;
      do {
        const double r = range * std::sqrt(shift.uniform()), a = shift.uniform(0, 2 * M_PI);
        p = robot + Vec2{r * std::cos(a), r * std::sin(a)};
      } while ((p - robot).norm() < 0.6);
      near.push_back(p);
    } else {
      near.erase(near.begin() + static_cast<long>(shift.below(near.size())));
    }
  }
  // Rotate the scene about the robot, scan, build the local map.
  PoleMap map;
  for (Vec2 p : near) {
    const Vec2 q = robot + rotate(p - robot, phi);
    map.poles.push_back({static_cast<float>(q.x), static_cast<float>(q.y)});
  }
  ShiftedScene out;
  out.pose = {robot, heading};
  out.map.add_scan(scan_at(map, out.pose), out.pose);
  out.phi = phi;
  out.period = scene == EdgeScene::Corner ? 90.0 : 180.0;
  return out;
}

double axis_error_deg(const ShiftedScene& s, const IcsDef& def) {
  IcsDef d = def;
  d.mode = IcsMode::Axis;
  return axis_gap_deg(compute_ics(s.map, s.pose, d).theta, s.phi, s.period);
}

double ics_axis(const ShiftedScene& s, const IcsDef& def) {
  IcsDef d = def;
  d.mode = IcsMode::Axis;
  return compute_ics(s.map, s.pose, d).theta;
}

double shifted_axis_error_deg(EdgeScene scene, double fraction, const IcsDef& def, std::uint64_t seed,
                              std::uint64_t index) {
  return axis_error_deg(shifted_scene(scene, fraction, def.range, seed, index), def);
}

double shift_axis_change_deg(EdgeScene scene, double fraction, const IcsDef& def, std::uint64_t seed,
                             std::uint64_t index) {
  const ShiftedScene a = shifted_scene(scene, 0.0, def.range, seed, index);
  const ShiftedScene b = shifted_scene(scene, fraction, def.range, seed, index);
  return axis_gap_deg(ics_axis(a, def), ics_axis(b, def), 180.0);
}

AxisErrorStats shifted_axis_errors(EdgeScene scene, double fraction, const IcsDef& def, std::uint64_t seed, int maps,
                                   bool change) {
  std::vector<double> e;
  for (int i = 0; i < maps; ++i) {
    const auto k = static_cast<std::uint64_t>(i);
    e.push_back(change ? shift_axis_change_deg(scene, fraction, def, seed, k)
                       : shifted_axis_error_deg(scene, fraction, def, seed, k));
  }
  std::sort(e.begin(), e.end());
  auto quantile = [&](double q) {
    const double at = q * static_cast<double>(e.size() - 1);
    const auto lo = static_cast<std::size_t>(at);
    const std::size_t hi = std::min(lo + 1, e.size() - 1);
    return e[lo] + (at - static_cast<double>(lo)) * (e[hi] - e[lo]);
  };
  AxisErrorStats s;
  s.maps = maps;
  if (e.empty()) return s;
  s.median = quantile(0.5);
  s.p95 = quantile(0.95);
  s.max = e.back();
  s.within_1deg = static_cast<double>(std::count_if(e.begin(), e.end(), [](double v) { return v <= 1.0; })) /
                  static_cast<double>(e.size());
  s.above_45deg = static_cast<double>(std::count_if(e.begin(), e.end(), [](double v) { return v > 45.0; })) /
                  static_cast<double>(e.size());
  return s;
}

}  // namespace amm::test
