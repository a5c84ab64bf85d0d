#include "sim/range_finder.h"

#include <box2d/box2d.h>
#include <gtest/gtest.h>

#include <cmath>
#include <type_traits>

#include "sim/environment.h"
#include "sim/layout.h"
#include "sim/odometry.h"
#include "sim/world.h"
#include "tests/support/scenes.h"

using namespace amm;
using namespace amm::test;

namespace {

// A ray whose perpendicular distance to a pole's centre is within eps of the radius: a
// float (Box2D) and a double (ours) computation may disagree on it.
bool grazing(const Scan& s, int k, const PoleMap& map, double r, double eps) {
  const double a = s.pose.theta + s.angle(k);
  const Vec2 dir{std::cos(a), std::sin(a)};
  for (const Pole& p : map.poles) {
    const Vec2 d = p.pos() - s.pose.p;
    const double along = d.dot(dir);
    if (along < 0 || along > s.max_range + r) continue;
    const double perp = std::fabs(d.x * dir.y - d.y * dir.x);
    if (std::fabs(perp - r) < eps) return true;
    // Two poles at (almost) the same range along the ray.
  }
  return false;
}

PoleMap random_scene(Rng& rng, int n, double half) {
  PoleMap m;
  for (int i = 0; i < n; ++i) {
    m.poles.push_back({static_cast<float>(rng.uniform(-half, half)), static_cast<float>(rng.uniform(-half, half))});
  }
  return m;
}

}  // namespace

TEST(RayCircle, HandCases) {
  EXPECT_NEAR(ray_circle({0, 0}, {1, 0}, {5, 0}, 1), 4.0, 1e-12);
  EXPECT_LT(ray_circle({0, 0}, {-1, 0}, {5, 0}, 1), 0);           // behind
  EXPECT_LT(ray_circle({0, 0}, {0, 1}, {5, 0}, 1), 0);            // beside
  EXPECT_NEAR(ray_circle({0, 0}, {1, 0}, {5, 1}, 1), 5.0, 1e-9);  // tangent
}

// A World refers to its map, so it cannot be built from a temporary one.
static_assert(std::is_constructible_v<World, const PoleMap&, const WorldDef&>);
static_assert(!std::is_constructible_v<World, PoleMap&&, const WorldDef&>);
static_assert(!std::is_constructible_v<World, PoleMap, WorldDef>);

TEST(RangeFinder, SinglePoleKnownRangesAndRays) {
  PoleMap m;
  m.poles.push_back({5, 0});
  World world(m, WorldDef{});
  RangeFinder orf(RangeFinderDef{});
  Scan s;
  orf.cast(world, Pose2{{0, 0}, 0}, s);
  ASSERT_EQ(s.rays(), 360);
  EXPECT_EQ(s.pole[0], 0);
  EXPECT_NEAR(s.range[0], 4.9f, 1e-5);
  // Half-width asin(0.1/5) = 1.146 deg: rays 0 and +-1 hit, +-2 miss.
  EXPECT_EQ(s.pole[1], 0);
  EXPECT_EQ(s.pole[359], 0);
  EXPECT_EQ(s.pole[2], -1);
  EXPECT_EQ(s.pole[358], -1);
  EXPECT_FLOAT_EQ(s.range[180], 10.0f);
  const Vec2 end = s.end_point(0);
  EXPECT_NEAR(end.x, 4.9, 1e-5);
  EXPECT_NEAR(end.y, 0.0, 1e-6);
  // Heading 90 deg: the pole is at robot-frame angle -90 deg = ray 270.
  orf.cast(world, Pose2{{0, 0}, M_PI / 2}, s);
  EXPECT_EQ(s.pole[270], 0);
  EXPECT_EQ(s.pole[0], -1);
}

TEST(RangeFinder, OcclusionClosestPoleWins) {
  PoleMap m;
  m.poles.push_back({8, 0});
  m.poles.push_back({4, 0});
  World world(m, WorldDef{});
  RangeFinder orf(RangeFinderDef{});
  Scan s;
  orf.cast(world, Pose2{{0, 0}, 0}, s);
  EXPECT_EQ(s.pole[0], 1);
  EXPECT_NEAR(s.range[0], 3.9f, 1e-5);
}

TEST(RangeFinder, OutOfRangeIsAMiss) {
  PoleMap m;
  m.poles.push_back({10.05f, 0});  // surface at 9.95: hit
  m.poles.push_back({0, 10.2f});   // surface at 10.1: miss
  World world(m, WorldDef{});
  RangeFinder orf(RangeFinderDef{});
  Scan s;
  orf.cast(world, Pose2{{0, 0}, 0}, s);
  EXPECT_EQ(s.pole[0], 0);
  EXPECT_EQ(s.pole[90], -1);
  EXPECT_FLOAT_EQ(s.range[90], 10.0f);
}

// The production cast equals the analytic reference ray by ray on random scenes, and
// the per-ray Box2D cast agrees too (grazing rays aside).
TEST(RangeFinder, MultiRayEqualsReferenceOnRandomScenes) {
  Rng rng(2024);
  const RangeFinderDef def;
  const RangeFinder orf(def);
  long rays = 0, grazing_skipped = 0, box2d_differs = 0;
  for (int scene = 0; scene < 60; ++scene) {
    const PoleMap m = random_scene(rng, 5 + static_cast<int>(rng.below(200)), 15);
    World world(m, WorldDef{});
    for (int q = 0; q < 10; ++q) {
      Pose2 pose{{rng.uniform(-12, 12), rng.uniform(-12, 12)}, rng.uniform(-M_PI, M_PI)};
      if (!world.is_free(pose.p)) continue;
      Scan fast, ref, per_ray;
      orf.cast(world, pose, fast);
      cast_reference(m, 0.1, def, pose, ref);
      orf.cast_per_ray(world, pose, per_ray);
      for (int k = 0; k < fast.rays(); ++k) {
        ++rays;
        if (grazing(fast, k, m, 0.1, 1e-6)) {
          ++grazing_skipped;
          continue;
        }
        ASSERT_EQ(fast.pole[k], ref.pole[k]) << "scene " << scene << " ray " << k;
        ASSERT_NEAR(fast.range[k], ref.range[k], 1e-5) << "scene " << scene << " ray " << k;
        // Box2D works in float: near-grazing rays can differ in pole or by ~1 mm in range.
        if (per_ray.pole[k] != fast.pole[k] || std::fabs(per_ray.range[k] - fast.range[k]) > 1e-3)
          ++box2d_differs;
        else
          ASSERT_NEAR(per_ray.range[k], fast.range[k], 1e-3);
      }
    }
  }
  EXPECT_GT(rays, 100000);
  EXPECT_LT(grazing_skipped, rays / 1000);
  // Box2D computes in float: it may disagree on near-grazing rays only.
  EXPECT_LE(box2d_differs, rays / 10000 + 1) << box2d_differs << " of " << rays;
}

TEST(RangeFinder, LimitedFieldOfViewAndOtherResolutions) {
  Rng rng(5);
  for (const auto& [rays, res] : std::vector<std::pair<int, double>>{{180, 1.0}, {720, 0.5}, {100, 0.7}, {7, 50.0}}) {
    RangeFinderDef def;
    def.rays = rays;
    def.resolution_deg = res;
    const RangeFinder orf(def);
    const PoleMap m = random_scene(rng, 300, 12);
    World world(m, WorldDef{});
    for (int q = 0; q < 20; ++q) {
      Pose2 pose{{rng.uniform(-10, 10), rng.uniform(-10, 10)}, rng.uniform(-M_PI, M_PI)};
      if (!world.is_free(pose.p)) continue;
      Scan fast, ref;
      orf.cast(world, pose, fast);
      cast_reference(m, 0.1, def, pose, ref);
      ASSERT_EQ(fast.rays(), rays);
      for (int k = 0; k < rays; ++k) {
        if (grazing(fast, k, m, 0.1, 1e-6)) continue;
        ASSERT_EQ(fast.pole[k], ref.pole[k]) << rays << "x" << res << " ray " << k;
      }
    }
  }
}

TEST(RangeFinder, RealLayoutsMatchReference) {
  for (LayoutType t : kGeneratedLayouts) {
    LayoutDef d;
    d.type = t;
    Rng rng(8);
    const PoleMap m = make_prototype(d, rng);
    World world(m, WorldDef{});
    const RangeFinder orf(RangeFinderDef{});
    for (int q = 0; q < 30; ++q) {
      const Vec2 near = m.poles[rng.below(m.size())].pos();
      Pose2 pose{{near.x + rng.uniform(-5, 5), near.y + rng.uniform(-5, 5)}, rng.uniform(-M_PI, M_PI)};
      if (!world.is_free(pose.p)) continue;
      Scan fast, ref;
      orf.cast(world, pose, fast);
      cast_reference(m, 0.1, RangeFinderDef{}, pose, ref);
      for (int k = 0; k < fast.rays(); ++k) {
        if (grazing(fast, k, m, 0.1, 1e-6)) continue;
        ASSERT_EQ(fast.pole[k], ref.pole[k]) << layout_type_name(t) << " ray " << k;
      }
    }
  }
}

TEST(RangeFinder, NoiseAndDropout) {
  PoleMap m;
  for (int i = 0; i < 36; ++i) {
    const double a = i * 10 * M_PI / 180;
    m.poles.push_back({static_cast<float>(5 * std::cos(a)), static_cast<float>(5 * std::sin(a))});
  }
  World world(m, WorldDef{});
  RangeFinderDef def;
  def.range_noise = 0.05;
  def.dropout = 0.2;
  const RangeFinder orf(def);
  Scan clean, noisy;
  orf.cast(world, Pose2{}, clean);
  noisy = clean;
  Rng rng(3);
  orf.corrupt(noisy, rng);
  int dropped = 0, hits = 0;
  double err2 = 0;
  for (int k = 0; k < clean.rays(); ++k) {
    if (!noisy.valid[k]) {
      ++dropped;
      EXPECT_EQ(noisy.pole[k], -1);
      continue;
    }
    EXPECT_EQ(noisy.pole[k], clean.pole[k]);
    if (clean.hit(k)) {
      ++hits;
      err2 += std::pow(noisy.range[k] - clean.range[k], 2);
    } else {
      EXPECT_EQ(noisy.range[k], clean.range[k]);
    }
  }
  EXPECT_NEAR(dropped, 72, 25);
  ASSERT_GT(hits, 20);
  EXPECT_NEAR(std::sqrt(err2 / hits), 0.05, 0.02);
  Scan again = clean;
  Rng rng2(3);
  orf.corrupt(again, rng2);
  EXPECT_EQ(again.range, noisy.range);
}

TEST(World, PolesNearAndCollisions) {
  PoleMap m;
  m.poles.push_back({0, 0});
  m.poles.push_back({3, 0});
  m.poles.push_back({0, 7});
  World world(m, WorldDef{});
  std::vector<int> near;
  world.poles_near({0, 0}, 3.5, near);
  EXPECT_EQ(near, (std::vector<int>{0, 1}));
  world.poles_near({0, 0}, 10, near);
  EXPECT_EQ(near, (std::vector<int>{0, 1, 2}));
  EXPECT_FALSE(world.is_free({0.35, 0}));  // robot 0.3 + pole 0.1
  EXPECT_TRUE(world.is_free({0.45, 0}));
  world.set_robot({{1, 1}, 0.5});
  EXPECT_EQ(world.robot().p, (Vec2{1, 1}));
}

TEST(World, DeterministicStateHash) {
  // Same map, same queries, same answers: Box2D's broad phase is deterministic.
  Rng rng(1);
  LayoutDef d;
  d.type = LayoutType::Road;
  const PoleMap m = make_prototype(d, rng);
  auto run = [&] {
    World world(m, WorldDef{});
    const RangeFinder orf(RangeFinderDef{});
    Scan s;
    std::uint64_t h = 1469598103934665603ULL;
    Rng q(77);
    for (int i = 0; i < 200; ++i) {
      const Pose2 pose{{q.uniform(0, 1000), 500 + q.uniform(-5, 5)}, q.uniform(-M_PI, M_PI)};
      if (!world.is_free(pose.p)) continue;
      orf.cast_per_ray(world, pose, s);
      for (int k = 0; k < s.rays(); ++k) h = (h ^ static_cast<std::uint64_t>(s.pole[k] + 1)) * 1099511628211ULL;
    }
    return h;
  };
  EXPECT_EQ(run(), run());
}

TEST(Odometry, ExactWithoutNoiseDriftsWithNoise) {
  Odometry odo(OdometryDef{});
  const Pose2 start{{10, 20}, 0.3};
  Pose2 pose = start;
  Rng rng(1);
  for (int i = 0; i < 10; ++i) {
    const Pose2 next{pose.p + rotate({10, 0}, pose.theta + 0.5), pose.theta + 0.5};
    odo.move(pose, next, rng);
    pose = next;
  }
  const Vec2 expect = start.inverse_apply(pose.p);
  EXPECT_NEAR(odo.estimate().p.x, expect.x, 1e-9);
  EXPECT_NEAR(odo.estimate().p.y, expect.y, 1e-9);
  EXPECT_NEAR(wrap_angle(odo.estimate().theta - (pose.theta - start.theta)), 0, 1e-9);

  Odometry noisy(OdometryDef{0.05, 1.0});
  noisy.move(start, pose, rng);
  EXPECT_GT((noisy.estimate().p - expect).norm(), 1e-6);
}
