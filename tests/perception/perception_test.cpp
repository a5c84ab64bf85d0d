#include "perception/perception.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>

#include "core/rng.h"
#include "perception/descriptor.h"
#include "perception/ics.h"
#include "perception/local_map.h"
#include "sim/environment.h"
#include "sim/layout.h"
#include "sim/range_finder.h"
#include "sim/world.h"
#include "tests/support/scenes.h"

using namespace amm;
using namespace amm::test;

namespace {

// Local map of one scan taken at `pose`, with odometry equal to the true pose (so the
// local map is in the world frame).
LocalMap local_map_at(const PoleMap& map, const Pose2& pose) {
  LocalMap lm;
  lm.add_scan(scan_at(map, pose), pose);
  return lm;
}

double axis_deg(double theta) {
  double d = std::fmod(rad2deg(theta), 180.0);
  return d < 0 ? d + 180.0 : d;
}

double axis_diff_deg(double a, double b) {
  const double d = std::fabs(a - b);
  return std::min(d, 180.0 - d);
}

}  // namespace

TEST(FreeGrid, MarksAndQueriesAcrossTiles) {
  FreeGrid g(0.25);
  EXPECT_FALSE(g.is_free({0.1, 0.1}));
  for (Vec2 p : {Vec2{0.1, 0.1}, Vec2{-0.1, -0.1}, Vec2{-100.3, 55.2}, Vec2{16.1, -0.01}}) {
    g.mark(p);
    EXPECT_TRUE(g.is_free(p));
    EXPECT_TRUE(g.is_free(p + Vec2{0.0, 0.0}));
  }
  EXPECT_FALSE(g.is_free({0.3, 0.1}));
  EXPECT_FALSE(g.is_free({-0.3, -0.1}));
  EXPECT_EQ(g.count(), 4u);
  g.clear();
  EXPECT_EQ(g.count(), 0u);
}

// The batched marking of a scan's rays is the one-ray path, cell for cell, on its AVX2
// path and on the portable one: random origins (either side of zero and of tile edges,
// on cell edges, far from zero), random directions (and the axes), and lengths that are
// zero, negative, NaN, whole cells, sensor-sized, and long enough to take the one-ray
// fallback.
TEST(FreeGrid, MultiRayEqualsSingleRay) {
  for (const bool simd : {true, false}) {
    const bool was = FreeGrid::set_simd(simd);
    Rng rng(7);
    for (int trial = 0; trial < 60; ++trial) {
      const double far = trial % 6 == 5 ? 1e5 : 0.0;
      Vec2 origin{far + rng.uniform(-40, 40), -far + rng.uniform(-40, 40)};
      if (trial % 6 == 4) origin = {std::round(origin.x * 4) / 4, std::round(origin.y) + 16.0};  // cell and tile edges
      const int n = 1 + static_cast<int>(rng.below(360));
      const double longest = trial % 10 == 9 ? 60.0 : 10.0;
      std::vector<Vec2> dirs;
      std::vector<double> lengths;
      for (int k = 0; k < n; ++k) {
        const double a = k % 17 == 0 ? (k / 17 % 4) * M_PI / 2 : rng.uniform(0, 2 * M_PI);
        dirs.push_back({std::cos(a), std::sin(a)});
        const std::uint64_t kind = rng.below(11);
        lengths.push_back(kind == 0   ? 0.0
                          : kind == 1 ? -0.2
                          : kind == 2 ? std::nan("")
                          : kind == 3 ? 0.25 * static_cast<double>(rng.below(41))
                                      : rng.uniform(0, longest));
      }
      FreeGrid batched(0.25), single(0.25);
      batched.mark_rays(origin, dirs.data(), lengths.data(), n);
      for (int k = 0; k < n; ++k)
        single.mark_ray(origin, dirs[static_cast<std::size_t>(k)], lengths[static_cast<std::size_t>(k)]);
      ASSERT_EQ(batched.count(), single.count()) << "trial " << trial << " simd " << simd;
      for (double y = origin.y - longest - 1; y <= origin.y + longest + 1; y += 0.25) {
        for (double x = origin.x - longest - 1; x <= origin.x + longest + 1; x += 0.25) {
          ASSERT_EQ(batched.is_free({x, y}), single.is_free({x, y}))
              << "trial " << trial << " simd " << simd << " at " << x << "," << y;
        }
      }
    }
    FreeGrid::set_simd(was);
  }
}

TEST(LocalMap, LandmarksEstimatePoleCentresWithoutIds) {
  PoleMap m;
  m.poles = {{3, 0}, {0, 4}, {-5, -5}, {6, 6}};
  const Pose2 first{{0, 0}, 0.3};
  LocalMap lm = local_map_at(m, first);
  ASSERT_EQ(lm.landmarks().size(), 4u);
  // One ray's end point says little about where across the pole it hit: a centre
  // estimate is good to a fraction of the pole radius.
  for (const Pole& p : m.poles) {
    const int n = lm.nearest(p.pos());
    ASSERT_GE(n, 0);
    EXPECT_LT((lm.landmarks()[n].pos - p.pos()).norm(), 0.05);
  }
  // A second scan from elsewhere merges into the same landmarks.
  const Pose2 second{{1, 1}, -1.0};
  lm.add_scan(scan_at(m, second), second);
  EXPECT_EQ(lm.landmarks().size(), 4u);
  for (const Pole& p : m.poles) {
    EXPECT_LT((lm.landmarks()[lm.nearest(p.pos())].pos - p.pos()).norm(), 0.05);
  }
}

TEST(LocalMap, FreeSpaceStopsAtTheHit) {
  PoleMap m;
  m.poles = {{5, -0.2f}, {5, 0}, {5, 0.2f}};  // a wall 0.6 m wide casts a shadow
  const LocalMap lm = local_map_at(m, Pose2{});
  EXPECT_TRUE(lm.free_space().is_free({2.0, 0.02}));
  EXPECT_TRUE(lm.free_space().is_free({4.4, 0.02}));
  EXPECT_FALSE(lm.free_space().is_free({6.1, 0.02}));  // in the shadow
  EXPECT_TRUE(lm.free_space().is_free({0.0, 9.5}));    // a miss sweeps its whole ray
  EXPECT_FALSE(lm.free_space().is_free({0.0, 10.6}));
}

TEST(LocalMap, DroppedRaysSweepNothing) {
  PoleMap m;
  m.poles = {{5, 0}};
  Scan s = scan_at(m, Pose2{});
  for (auto& v : s.valid) v = 0;
  for (auto& p : s.pole) p = -1;
  LocalMap lm;
  lm.add_scan(s, Pose2{});
  EXPECT_EQ(lm.free_space().count(), 0u);
  EXPECT_TRUE(lm.landmarks().empty());
}

TEST(Ics, LineOfPolesGivesItsAngle) {
  Rng rng(5);
  IcsDef def;
  def.mode = IcsMode::Axis;
  for (int trial = 0; trial < 40; ++trial) {
    const double phi = rng.uniform(0, M_PI);
    PoleMap m;
    const Vec2 base{rng.uniform(-50, 50), rng.uniform(-50, 50)};
    for (int i = -12; i <= 12; ++i) {
      const double s = i * 0.8 + rng.uniform(-0.2, 0.2);
      m.poles.push_back(
          {static_cast<float>(base.x + s * std::cos(phi)), static_cast<float>(base.y + s * std::sin(phi))});
    }
    // A robot 2 m beside the line, any heading; odometry frame = world frame.
    const Pose2 robot{base + rotate({0.5, 2.0}, phi), rng.uniform(-M_PI, M_PI)};
    LocalMap lm;
    lm.add_scan(scan_at(m, robot), robot);
    const Pose2 f = compute_ics(lm, robot, def);
    EXPECT_LE(axis_diff_deg(axis_deg(f.theta), axis_deg(phi)), 1.0) << "phi " << rad2deg(phi);
    // +x is the one of the two directions closer to the heading.
    EXPECT_LE(std::fabs(wrap_angle(f.theta - robot.theta)), M_PI / 2 + 1e-9);
    EXPECT_EQ(f.p, robot.p);
  }
}

TEST(Ics, OriginSnapsWithinTd) {
  PoleMap m;
  m.poles = {{0, 0}, {4, 0}, {8, 0}, {0, 4}};
  IcsDef def;
  def.mode = IcsMode::AxisOrigin;
  {
    const Pose2 robot{{0.6, 0.5}, 0};  // 0.78 m from pole 0
    LocalMap lm;
    lm.add_scan(scan_at(m, robot), robot);
    const Pose2 f = compute_ics(lm, robot, def);
    EXPECT_LT((f.p - Vec2{0, 0}).norm(), 0.02);
  }
  {
    const Pose2 robot{{1.5, 1.5}, 0};  // 2.1 m from the nearest pole
    LocalMap lm;
    lm.add_scan(scan_at(m, robot), robot);
    EXPECT_EQ(compute_ics(lm, robot, def).p, robot.p);
  }
  LocalMap empty;
  const Pose2 robot{{3, 3}, 0.7};
  EXPECT_EQ(compute_ics(empty, robot, def), robot);  // no landmarks: the robot's frame
  def.mode = IcsMode::None;
  LocalMap lm;
  lm.add_scan(scan_at(m, {{0.6, 0.5}, 0.2}), {{0.6, 0.5}, 0.2});
  EXPECT_EQ(compute_ics(lm, {{0.6, 0.5}, 0.2}, def), (Pose2{{0.6, 0.5}, 0.2}));
}

// ics.sign: with `heading` +x is the axis direction nearer the heading; with
// `sparse_side` it points where fewer landmarks of the whole local map lie, whatever the
// heading, and falls back to the heading rule when both sides hold as many.
TEST(Ics, SignFollowsTheHeadingOrTheSparseSide) {
  PoleMap m;  // a road: poles at x = -29.5, ..., 29.5 on y = 0
  for (int i = -30; i < 30; ++i) m.poles.push_back({static_cast<float>(i + 0.5), 0.0f});
  const auto map_after = [&](std::initializer_list<double> xs) {
    LocalMap lm;
    for (double x : xs) lm.add_scan(scan_at(m, {{x, 2}, 0}), {{x, 2}, 0});
    return lm;
  };
  const LocalMap behind = map_after({-20, -10, 0});  // landmarks from -29.5 to about 9.5
  const LocalMap even = map_after({-5, 5});          // the same number on both sides of x = 0
  IcsDef def;
  def.mode = IcsMode::Axis;
  const auto theta_deg = [&](const LocalMap& lm, double heading) {
    return rad2deg(compute_ics(lm, {{0, 2}, heading}, def).theta);
  };
  for (double heading : {0.0, 0.3, M_PI, -2.0}) {
    const double toward_heading = std::cos(heading) > 0 ? 0.0 : 180.0;
    def.sign = IcsSign::Heading;
    EXPECT_NEAR(std::fabs(theta_deg(behind, heading)), toward_heading, 0.1) << heading;
    EXPECT_NEAR(std::fabs(theta_deg(even, heading)), toward_heading, 0.1) << heading;
    def.sign = IcsSign::SparseSide;
    EXPECT_NEAR(theta_deg(behind, heading), 0.0, 0.1) << heading;                      // toward the unseen +x
    EXPECT_NEAR(std::fabs(theta_deg(even, heading)), toward_heading, 0.1) << heading;  // a tie
  }
  def.sign = IcsSign::SparseSide;  // mirrored: the seen side is +x, so +x turns round
  const LocalMap ahead = map_after({20, 10, 0});
  EXPECT_NEAR(std::fabs(theta_deg(ahead, 0.0)), 180.0, 0.1);
  EXPECT_STREQ(ics_sign_name(IcsSign::Heading), "heading");
  EXPECT_STREQ(ics_sign_name(IcsSign::SparseSide), "sparse_side");
}

TEST(Ics, PlateauTieBreakIsTheMiddleOfTheLongestRun) {
  // Two points 3 m apart along x: every angle whose projection separates them into
  // different bins is maximal; the run is centred on the x-axis direction (0 deg) by
  // symmetry, so the middle of the longest circular run is 0.
  IcsDef def;
  const double a = max_entropy_axis({{-1.5, 0.01}, {1.5, 0.01}}, {0, 0}, def);
  EXPECT_NEAR(rad2deg(a), 0.0, 1.0 + 1e-9);
  EXPECT_LT(max_entropy_axis({{1, 1}}, {0, 0}, def), 0);
}

TEST(Descriptor, FoldEqualsTheDirectDoubleLoop) {
  const DescriptorEncoder enc(DescriptorDef{});
  Rng rng(3);
  for (int t = 0; t < 500; ++t) {
    std::vector<std::uint8_t> x(64);
    const double density = rng.uniform();
    for (auto& b : x) b = rng.bernoulli(density);
    ASSERT_EQ(enc.hash(x), enc.hash_direct(x));
  }
  DescriptorDef small;
  small.grid = 6;
  small.fold = 16;
  small.projection_rows = 40;
  const DescriptorEncoder e2(small);
  for (int t = 0; t < 100; ++t) {
    std::vector<std::uint8_t> x(36);
    for (auto& b : x) b = rng.bernoulli(0.3);
    ASSERT_EQ(e2.hash(x), e2.hash_direct(x));
    ASSERT_LT(e2.hash(x), 1u << 16);
  }
}

TEST(Descriptor, ProjectionIsRegeneratedFromTheSeed) {
  const DescriptorEncoder a(DescriptorDef{}), b(DescriptorDef{});
  EXPECT_EQ(a.projection(), b.projection());
  ASSERT_EQ(a.projection().size(), 64u * 64u);
  DescriptorDef other;
  other.seed = 7;
  EXPECT_NE(a.projection(), DescriptorEncoder(other).projection());
  // Gaussian entries: mean ~0, variance ~1.
  double s = 0, s2 = 0;
  for (double v : a.projection()) {
    s += v;
    s2 += v * v;
  }
  EXPECT_NEAR(s / 4096, 0, 0.05);
  EXPECT_NEAR(s2 / 4096, 1, 0.08);
}

TEST(Descriptor, EmptyMapGivesCodeZeroAndGridsMatchTheMap) {
  const DescriptorEncoder enc(DescriptorDef{});
  EXPECT_EQ(enc.encode(LocalMap{}, Pose2{}), 0u);
  PoleMap m;
  m.poles = {{2.5, 0.5}, {-3.5, -3.5}, {9, 9}};
  const LocalMap lm = local_map_at(m, Pose2{});
  const DescriptorGrids g = enc.grids(lm, Pose2{});
  // (2.5, 0.5): col floor(2.5 + 4) = 6, row floor(0.5 + 4) = 4; (-3.5,-3.5): row 0, col 0.
  int pos = 0;
  for (auto v : g.positive) pos += v;
  EXPECT_EQ(pos, 2);
  EXPECT_EQ(g.positive[4 * 8 + 6], 1);
  EXPECT_EQ(g.positive[0], 1);
  EXPECT_EQ(g.negative[4 * 8 + 6], 0);
  EXPECT_EQ(g.negative[4 * 8 + 4], 1);  // beside the robot: swept
  const std::uint64_t code = enc.encode(lm, Pose2{});
  EXPECT_EQ(code & 0xffffffffu, enc.hash(g.positive));
  EXPECT_EQ(code >> 32, enc.hash(g.negative));
}

// The same place from poses that differ by a rotation (and a shift below Td) gives the
// same code with axis+origin far more often than without adjustment. The ICS's +x is
// the axis direction nearer the heading, so a pair whose headings fall on opposite
// sides of the axis is expected to differ by the 180-degree turn: those pairs are not
// counted (the rule is what makes "forward" mean the same thing everywhere).
TEST(Descriptor, InvarianceRates) {
  Rng rng(11);
  int same_adjusted = 0, same_none = 0, same_positive_adjusted = 0, same_positive_none = 0, trials = 0;
  for (LayoutType t : kGeneratedLayouts) {
    const PoleMap map = prototype_map(t, 1);
    World world(map, WorldDef{});
    const RangeFinder orf(RangeFinderDef{});
    for (int i = 0; i < 80; ++i) {
      const Vec2 pole = map.poles[rng.below(map.size())].pos();
      const Pose2 a{pole + rotate({0.5, 0}, rng.uniform(-M_PI, M_PI)), rng.uniform(-M_PI, M_PI)};
      // The second view: rotated by up to +-60 degrees and shifted by up to 0.2 m.
      const double shift = rng.uniform(0, 0.2);
      const Pose2 b{a.p + rotate({shift, 0}, rng.uniform(-M_PI, M_PI)), a.theta + rng.uniform(-M_PI / 3, M_PI / 3)};
      if (!world.is_free(a.p) || !world.is_free(b.p)) continue;
      Scan sa, sb;
      orf.cast(world, a, sa);
      orf.cast(world, b, sb);
      PerceptionDef adjusted, none;
      none.ics.mode = IcsMode::None;
      Perception pa(adjusted), pb(adjusted), na(none), nb(none);
      pa.update(sa, Pose2{});
      pb.update(sb, Pose2{});
      na.update(sa, Pose2{});
      nb.update(sb, Pose2{});
      const double axis_world = a.theta + pa.frame().theta;
      if ((std::fabs(wrap_angle(axis_world - a.theta)) <= M_PI / 2) !=
          (std::fabs(wrap_angle(axis_world - b.theta)) <= M_PI / 2)) {
        continue;  // the heading rule turns b's frame by 180 degrees
      }
      ++trials;
      same_adjusted += pa.code() == pb.code();
      same_none += na.code() == nb.code();
      auto positive = [](const Perception& p) { return p.code() & 0xffffffffu; };
      same_positive_adjusted += positive(pa) == positive(pb);
      same_positive_none += positive(na) == positive(nb);
    }
  }
  ASSERT_GT(trials, 100);
  const double rate_adjusted = static_cast<double>(same_adjusted) / trials;
  const double rate_none = static_cast<double>(same_none) / trials;
  const double pos_adjusted = static_cast<double>(same_positive_adjusted) / trials;
  const double pos_none = static_cast<double>(same_positive_none) / trials;
  std::printf("same code: axis+origin %.3f, none %.3f; same positive half: axis+origin %.3f, none %.3f (%d pairs)\n",
              rate_adjusted, rate_none, pos_adjusted, pos_none, trials);
  // The negative half (free space) changes with the viewpoint by nature: shadows behind
  // poles move. The landmark half is what the ICS makes invariant.
  EXPECT_LT(rate_none, 0.05);
  EXPECT_GT(rate_adjusted, 0.12);
  EXPECT_GT(rate_adjusted, 4 * rate_none + 0.05);
  EXPECT_LT(pos_none, 0.15);
  EXPECT_GT(pos_adjusted, 0.45);  // measured 0.568 with seed 11
}

// ---- Exactness of the fast perception paths (docs/PERFORMANCE.md, "Perception per step") ----

namespace {

// The axis search written as the obvious loop (docs/DESIGN.md, "ICS axis"): every angle,
// every phase, every bin, a histogram and its entropy; no tables, no windows, no
// pruning. The production max_entropy_axis() must return exactly this (bit for bit).
double reference_entropy_axis(const std::vector<Vec2>& points, Vec2 center, const IcsDef& def) {
  const std::size_t n = points.size();
  if (n < 2) return -1;
  const int steps = std::max(1, static_cast<int>(std::lround(180.0 / def.axis_step_deg)));
  const int phases = std::max(1, def.bin_phases);
  std::vector<double> xs(n), ys(n);
  const SecondMoments moments = centered_points(points, center, xs.data(), ys.data());
  auto clogc = [](int c) { return c ? static_cast<double>(c) * std::log(static_cast<double>(c)) : 0.0; };
  const double scale = phases / def.bin_size;
  std::vector<double> entropy(static_cast<std::size_t>(steps));
  for (int s = 0; s < steps; ++s) {
    const double c = std::cos(deg2rad(s * def.axis_step_deg)), si = std::sin(deg2rad(s * def.axis_step_deg));
    std::vector<double> proj(n);
    double lo = 1e300, hi = -1e300;
    for (std::size_t i = 0; i < n; ++i) {
      proj[i] = (xs[i] * c + ys[i] * si) * scale;  // in sub-bins (1/phases of a bin)
      lo = std::min(lo, proj[i]);
      hi = std::max(hi, proj[i]);
    }
    // Sub-bin j = floor(proj - lo); bin k of phase p holds sub-bins p + (k-1)P + 1 .. p + kP.
    const int top = static_cast<int>(hi - lo);
    double acc[16] = {};
    for (int p = 0; p < phases; ++p) {
      for (int k = 0; k * phases + p <= top + phases; ++k) {
        int count = 0;
        for (std::size_t i = 0; i < n; ++i) {
          const int j = static_cast<int>(proj[i] - lo);
          if (j >= p + (k - 1) * phases + 1 && j <= p + k * phases) ++count;
        }
        acc[p] += clogc(count);
      }
    }
    double sum = 0;
    for (int p = 0; p < phases; ++p) sum += acc[p];
    entropy[static_cast<std::size_t>(s)] = std::log(static_cast<double>(n)) - sum / (static_cast<double>(n) * phases);
  }
  return axis_from_entropies(entropy, moments, def);
}

std::uint64_t mix(std::uint64_t h, std::uint64_t v) {
  for (int b = 0; b < 8; ++b) h = (h ^ ((v >> (8 * b)) & 0xff)) * 0x100000001b3ULL;
  return h;
}
std::uint64_t mix(std::uint64_t h, double v) { return mix(h, std::bit_cast<std::uint64_t>(v)); }

// Random walks through a layout: teleports of up to 3 m, odometry = truth, range noise.
struct Walk {
  std::vector<Scan> scans;
  std::vector<Pose2> poses;
};
std::vector<Walk> random_walks(LayoutType t, int walks, int steps, std::uint64_t seed) {
  const PoleMap map = prototype_map(t, 1);
  World world(map, WorldDef{});
  const RangeFinder orf(RangeFinderDef{});
  Rng rng(seed);
  std::vector<Walk> out;
  for (int w = 0; w < walks; ++w) {
    Walk walk;
    Pose2 pose{map.poles[rng.below(map.size())].pos() + Vec2{0.5, 0.3}, rng.uniform(-M_PI, M_PI)};
    for (int s = 0; s < steps; ++s) {
      if (world.is_free(pose.p)) {
        Scan scan;
        orf.cast(world, pose, scan);
        orf.corrupt(scan, rng);
        walk.scans.push_back(scan);
        walk.poses.push_back(pose);
      }
      pose = {pose.p + rotate({rng.uniform(0, 3), 0}, rng.uniform(-M_PI, M_PI)), rng.uniform(-M_PI, M_PI)};
    }
    out.push_back(std::move(walk));
  }
  return out;
}

}  // namespace

// The production axis search equals the obvious loop on the landmark sets of random
// walks (every step of every walk, several settings) and on synthetic point sets with
// exact ties (points on a lattice, duplicates, collinear points).
TEST(Ics, FastAxisSearchEqualsTheReferenceLoop) {
  std::vector<IcsDef> defs(5);
  defs[1].bin_phases = 1;
  defs[2].bin_phases = 3;
  defs[2].axis_step_deg = 2.5;
  defs[3].bin_size = 0.5;
  defs[3].entropy_tolerance = 0.0;
  defs[4].refine_axis = false;
  defs[4].entropy_tolerance = 0.3;
  defs[4].bin_phases = 16;
  long compared = 0;
  for (LayoutType t : kGeneratedLayouts) {
    for (const Walk& walk : random_walks(t, 3, 25, 17)) {
      LocalMap lm;
      for (std::size_t k = 0; k < walk.scans.size(); ++k) {
        lm.add_scan(walk.scans[k], walk.poses[k]);
        std::vector<Vec2> pts;
        for (const Landmark& l : lm.landmarks()) {
          if ((l.pos - walk.poses[k].p).norm2() <= 100.0) pts.push_back(l.pos);
        }
        for (const IcsDef& def : defs) {
          const Vec2 c = walk.poses[k].p;
          ASSERT_EQ(std::bit_cast<std::uint64_t>(max_entropy_axis(pts, c, def)),
                    std::bit_cast<std::uint64_t>(reference_entropy_axis(pts, c, def)))
              << layout_type_name(t) << " step " << k << " points " << pts.size();
          ++compared;
        }
      }
    }
  }
  Rng rng(23);
  for (int trial = 0; trial < 400; ++trial) {
    std::vector<Vec2> pts;
    const int n = 2 + static_cast<int>(rng.below(50));
    const int kind = trial % 4;
    for (int i = 0; i < n; ++i) {
      if (kind == 0) pts.push_back({rng.uniform(-10, 10), rng.uniform(-10, 10)});
      if (kind == 1) pts.push_back({std::floor(rng.uniform(-6, 6)), std::floor(rng.uniform(-6, 6))});   // lattice
      if (kind == 2) pts.push_back({rng.uniform(-10, 10), 0.5});                                        // a line
      if (kind == 3) pts.push_back(i % 3 ? Vec2{1, 2} : Vec2{rng.uniform(-3, 3), rng.uniform(-3, 3)});  // duplicates
    }
    for (const IcsDef& def : defs) {
      const Vec2 c{rng.uniform(-1, 1), rng.uniform(-1, 1)};
      ASSERT_EQ(std::bit_cast<std::uint64_t>(max_entropy_axis(pts, c, def)),
                std::bit_cast<std::uint64_t>(reference_entropy_axis(pts, c, def)))
          << "trial " << trial << " kind " << kind;
      ++compared;
    }
  }
  EXPECT_GT(compared, 3000);
}

// The whole pipeline (local map, ICS frame, LMD code; all three ICS modes) on random
// walks of every layout, hashed bit for bit. The pinned value was measured with the
// straightforward implementation before the per-step speed-ups: any change of a frame
// or a code changes it.
TEST(Perception, PipelineOutputsArePinned) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  long steps = 0;
  for (LayoutType t : kGeneratedLayouts) {
    const auto walks = random_walks(t, 4, 40, 29);
    for (IcsMode mode : {IcsMode::None, IcsMode::Axis, IcsMode::AxisOrigin}) {
      PerceptionDef def;
      def.ics.mode = mode;
      Perception p(def);
      for (const Walk& walk : walks) {
        p.clear();
        for (std::size_t k = 0; k < walk.scans.size(); ++k) {
          p.update(walk.scans[k], walk.poses[k]);
          h = mix(h, p.frame().p.x);
          h = mix(h, p.frame().p.y);
          h = mix(h, p.frame().theta);
          h = mix(h, p.code());
          ++steps;
        }
      }
    }
  }
  std::printf("perception pipeline hash %016llx over %ld steps\n", static_cast<unsigned long long>(h), steps);
  EXPECT_GT(steps, 1000);
  EXPECT_EQ(h, 0x9aa43b6430d03fc2ULL);
}
