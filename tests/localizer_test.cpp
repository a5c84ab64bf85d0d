// The localizer: grid index and Procrustes fit against brute force, known-pose
// recovery with outliers and noise, RANSAC against the exhaustive reference, aliasing,
// refinement, the real NCLT map, the `amm localize` CSV and determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>

#include "core/atomic_file.h"
#include "core/rng.h"
#include "core/text.h"
#include "eval/matching/exhaustive_localizer.h"
#include "eval/matching/grid_index.h"
#include "eval/matching/localizer_cli.h"
#include "eval/matching/map_matcher.h"
#include "eval/matching/ransac_localizer.h"
#include "eval/matching/rigid_fit.h"
#include "sim/layout.h"

using namespace amm;

namespace {

std::vector<Vec2> random_points(Rng& rng, int n, Box box) {
  std::vector<Vec2> out;
  for (int i = 0; i < n; ++i) out.push_back({rng.uniform(box.lo.x, box.hi.x), rng.uniform(box.lo.y, box.hi.y)});
  return out;
}

Pose2 random_pose(Rng& rng, Box box) {
  return {{rng.uniform(box.lo.x, box.hi.x), rng.uniform(box.lo.y, box.hi.y)}, rng.uniform(-M_PI, M_PI)};
}

struct LocalCase {
  Pose2 truth;  // local frame origin in the map frame
  std::vector<Vec2> local;
  int true_count = 0;
};

// The map poles within `radius` of truth.p, seen in the frame `truth` with Gaussian
// noise, plus outliers (a fraction `outlier_frac` of the result) at least 1 m from any
// map pole, then shuffled.
LocalCase make_local(const std::vector<Vec2>& map, const Pose2& truth, double radius, double outlier_frac,
                     double noise, Rng& rng) {
  LocalCase c;
  c.truth = truth;
  for (const Vec2& m : map) {
    if ((m - truth.p).norm() <= radius) {
      const Vec2 l = truth.inverse_apply(m);
      c.local.push_back({l.x + rng.normal(0, noise), l.y + rng.normal(0, noise)});
    }
  }
  c.true_count = static_cast<int>(c.local.size());
  const int outliers = static_cast<int>(std::lround(outlier_frac / (1.0 - outlier_frac) * c.true_count));
  while (static_cast<int>(c.local.size()) < c.true_count + outliers) {
    const double a = rng.uniform(0, 2 * M_PI), r = radius * std::sqrt(rng.uniform());
    const Vec2 w = truth.p + Vec2{r * std::cos(a), r * std::sin(a)};
    bool near = false;
    for (const Vec2& m : map) near = near || (m - w).norm() < 1.0;
    if (!near) c.local.push_back(truth.inverse_apply(w));
  }
  for (std::size_t i = c.local.size(); i > 1; --i) std::swap(c.local[i - 1], c.local[rng.below(i)]);
  return c;
}

double pos_error(const Pose2& a, const Pose2& b) { return (a.p - b.p).norm(); }
double ang_error_deg(const Pose2& a, const Pose2& b) { return std::fabs(rad2deg(wrap_angle(a.theta - b.theta))); }

bool recovered(const std::vector<PoseHypothesis>& h, const Pose2& truth, double max_m = 0.1, double max_deg = 1.0) {
  return !h.empty() && pos_error(h[0].pose, truth) < max_m && ang_error_deg(h[0].pose, truth) < max_deg;
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::filesystem::path p = std::filesystem::path(::testing::TempDir()) / name;
  std::ofstream(p) << text;
  return p.string();
}

}  // namespace

// ---------------------------------------------------------------------------------
// Building blocks

TEST(GridIndex, NearestAndRadiusQueriesMatchBruteForce) {
  Rng rng(11);
  const std::vector<Vec2> pts = random_points(rng, 400, {{-30, -20}, {30, 25}});
  const GridIndex g(pts, 0.8, 0.4), g0(pts, 3.0);
  for (int q = 0; q < 2000; ++q) {
    const Vec2 p{rng.uniform(-32, 32), rng.uniform(-22, 27)};
    int best = -1;
    double bd = 0.4 * 0.4;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const double d = (pts[i] - p).norm2();
      if (d <= bd && (best < 0 || d < bd)) {
        bd = d;
        best = static_cast<int>(i);
      }
    }
    ASSERT_EQ(g.nearest(p, 0.4), best);
    ASSERT_EQ(g.any_within(p, 0.4), best >= 0);
    const double r = rng.uniform(0, 6);
    std::set<int> want, got;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if ((pts[i] - p).norm2() <= r * r) want.insert(static_cast<int>(i));
    }
    int calls = 0;
    g0.for_each_within(p, r, [&](int id, Vec2) {
      got.insert(id);
      ++calls;
    });
    ASSERT_EQ(got, want);
    ASSERT_EQ(calls, static_cast<int>(want.size()));  // each point once
  }
}

TEST(GridIndex, HashedCellsForWideSparseMapsAreExactToo) {
  Rng rng(12);
  // 300 points over 2,000 km: far too many cells to store densely.
  std::vector<Vec2> pts = random_points(rng, 300, {{-1e6, -1e6}, {1e6, 1e6}});
  for (int i = 0; i < 300; ++i) pts.push_back(pts[static_cast<std::size_t>(i)] + Vec2{rng.uniform(-1, 1), rng.uniform(-1, 1)});
  const GridIndex g(pts, 0.8, 0.4), g0(pts, 3.0);
  EXPECT_FALSE(g.dense());
  EXPECT_FALSE(g0.dense());
  EXPECT_TRUE(GridIndex(random_points(rng, 100, {{0, 0}, {50, 50}}), 0.8, 0.4).dense());
  for (int q = 0; q < 3000; ++q) {
    const Vec2 p = pts[rng.below(pts.size())] + Vec2{rng.uniform(-2, 2), rng.uniform(-2, 2)};
    int best = -1;
    double bd = 0.16;
    std::set<int> want, got;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const double d = (pts[i] - p).norm2();
      if (d <= bd && (best < 0 || d < bd)) {
        bd = d;
        best = static_cast<int>(i);
      }
      if (d <= 2.5 * 2.5) want.insert(static_cast<int>(i));
    }
    ASSERT_EQ(g.nearest(p, 0.4), best);
    ASSERT_EQ(g.any_within(p, 0.4), best >= 0);
    g0.for_each_within(p, 2.5, [&](int id, Vec2) { EXPECT_TRUE(got.insert(id).second); });
    ASSERT_EQ(got, want);
  }
}

TEST(RigidFit, RecoversExactTransformAndIsLeastSquares) {
  Rng rng(5);
  for (int trial = 0; trial < 50; ++trial) {
    const Pose2 t = random_pose(rng, {{-1000, -1000}, {1000, 1000}});
    std::vector<Vec2> from = random_points(rng, 2 + static_cast<int>(rng.below(20)), {{-20, -20}, {20, 20}});
    std::vector<Vec2> to;
    for (const Vec2& f : from) to.push_back(t.apply(f));
    const auto fit = fit_rigid_2d(from, to);
    ASSERT_TRUE(fit);
    EXPECT_LT(pos_error(*fit, t), 1e-8);
    EXPECT_LT(ang_error_deg(*fit, t), 1e-8);
    // With noise: no small perturbation of the fit has a lower squared error.
    for (Vec2& p : to) p = p + Vec2{rng.normal(0, 0.2), rng.normal(0, 0.2)};
    const Pose2 f = *fit_rigid_2d(from, to);
    auto sse = [&](const Pose2& q) {
      double s = 0;
      for (std::size_t i = 0; i < from.size(); ++i) s += (q.apply(from[i]) - to[i]).norm2();
      return s;
    };
    const double best = sse(f);
    for (int k = 0; k < 20; ++k) {
      const Pose2 g{f.p + Vec2{rng.normal(0, 1e-3), rng.normal(0, 1e-3)}, f.theta + rng.normal(0, 1e-4)};
      EXPECT_GE(sse(g), best - 1e-9);
    }
  }
  EXPECT_FALSE(fit_rigid_2d({{1, 1}}, {{2, 2}}));
  EXPECT_FALSE(fit_rigid_2d({{1, 1}, {1, 1}}, {{2, 2}, {3, 3}}));  // coincident: rotation undetermined
}

TEST(MapMatcher, PairTableHoldsExactlyTheMatchingPairs) {
  Rng rng(8);
  const std::vector<Vec2> map = random_points(rng, 250, {{0, 0}, {80, 60}});
  RansacDef def;
  const MapMatcher m(map, def);
  for (double len : {1.0, 3.7, 10.0, 19.95, 20.0}) {  // local pairs are in [min, max] length
    std::set<std::pair<int, int>> want, got;
    for (std::size_t i = 0; i < map.size(); ++i) {
      for (std::size_t j = i + 1; j < map.size(); ++j) {
        const double d = (map[j] - map[i]).norm();
        // Float lengths in the table: stay clear of the boundary by 1e-4 m.
        if (std::fabs(d - len) < def.pair_tolerance - 1e-4) want.insert({static_cast<int>(i), static_cast<int>(j)});
        if (std::fabs(std::fabs(d - len) - def.pair_tolerance) < 1e-4) {
          want.insert({static_cast<int>(i), static_cast<int>(j)});  // boundary: accept either
          got.insert({static_cast<int>(i), static_cast<int>(j)});
        }
      }
    }
    for (const MapPair& p : m.pairs_near(len)) got.insert({static_cast<int>(p.a), static_cast<int>(p.b)});
    EXPECT_EQ(got, want) << "length " << len;
  }
  for (std::size_t k = 1; k < m.pairs().size(); ++k) ASSERT_LE(m.pairs()[k - 1].length, m.pairs()[k].length);
}

TEST(MapMatcher, PairTableIsCompleteOnARoad) {
  // A road layout plus 10% random poles (the benchmark's map): every pair of usable
  // length is tabled, none twice. (A point once fell out of its own grid cell by
  // rounding, and 23 of 90,785 pairs went missing.)
  LayoutDef d;
  d.type = LayoutType::Road;
  Rng rng(7);
  std::vector<Vec2> map = pole_positions(make_prototype(d, rng));
  for (int i = 0; i < 216; ++i) map.push_back({rng.uniform(-10, 1010), rng.uniform(490, 510)});
  const RansacDef def;
  const MapMatcher m(map, def);
  const double lo = def.min_pair_length - def.pair_tolerance, hi = def.max_pair_length + def.pair_tolerance;
  std::size_t want = 0;
  for (std::size_t i = 0; i < map.size(); ++i) {
    for (std::size_t j = i + 1; j < map.size(); ++j) {
      const double l = (map[j] - map[i]).norm();
      want += l >= lo && l <= hi;
    }
  }
  std::set<std::pair<std::uint32_t, std::uint32_t>> seen;
  for (const MapPair& p : m.pairs()) EXPECT_TRUE(seen.insert({p.a, p.b}).second);
  EXPECT_EQ(m.pairs().size(), want);
}

TEST(RansacIterations, StandardBound) {
  EXPECT_EQ(ransac_iterations(1.0, 0.99), 1);
  EXPECT_EQ(ransac_iterations(0.5, 0.99), 17);  // log(0.01) / log(0.75) = 16.0
  EXPECT_EQ(ransac_iterations(0.7, 0.99), 7);   // log(0.01) / log(0.51) = 6.8
  EXPECT_EQ(ransac_iterations(0.0, 0.99), INT_MAX);
}

// ---------------------------------------------------------------------------------
// Localization

TEST(Localizer, RecoversKnownPoseWithOutliersAndNoise) {
  Rng rng(2024);
  const std::vector<Vec2> map = random_points(rng, 300, {{0, 0}, {100, 100}});
  const RansacLocalizer loc(map);
  int ok = 0, trials = 0;
  for (int t = 0; t < 25; ++t) {
    const Pose2 truth = random_pose(rng, {{15, 15}, {85, 85}});
    const LocalCase c = make_local(map, truth, 10.0, 0.3, 0.05, rng);
    if (c.true_count < 5) continue;
    ++trials;
    const auto h = loc.localize(c.local, rng);
    if (recovered(h, truth)) ++ok;
  }
  ASSERT_GE(trials, 20);
  EXPECT_GE(ok, trials - 1) << ok << " of " << trials << " recovered";
}

TEST(Localizer, RansacAgreesWithExhaustiveReference) {
  Rng rng(77);
  int agree = 0, cases = 0;
  for (int t = 0; t < 30; ++t) {
    const std::vector<Vec2> map = random_points(rng, 60, {{0, 0}, {50, 50}});
    const RansacLocalizer ransac(map);
    const ExhaustiveLocalizer exhaustive(map);
    const LocalCase c = make_local(map, random_pose(rng, {{10, 10}, {40, 40}}), 10.0, 0.2, 0.02, rng);
    if (c.true_count < 3) continue;
    ++cases;
    const auto r = ransac.localize(c.local, rng);
    const auto e = exhaustive.localize(c.local, rng);
    ASSERT_FALSE(e.empty());
    ASSERT_FALSE(r.empty());
    // The exhaustive search sees every hypothesis RANSAC can draw: never worse.
    EXPECT_GE(e[0].inliers, r[0].inliers);
    if (r[0].inliers == e[0].inliers && pos_error(r[0].pose, e[0].pose) < 1e-6 &&
        ang_error_deg(r[0].pose, e[0].pose) < 1e-6) {
      ++agree;
    }
  }
  ASSERT_GE(cases, 20);
  EXPECT_GE(agree, cases - 1) << agree << " of " << cases << " agree";
}

TEST(Localizer, ExhaustiveFindsTheBestRawHypothesisAndKeepsOnlyContenders) {
  // Brute force in the test: every local pair of usable length against every map pair
  // within the tolerance, both orientations, each scored in full.
  Rng rng(21);
  for (int t = 0; t < 8; ++t) {
    const std::vector<Vec2> map = random_points(rng, 40, {{0, 0}, {40, 40}});
    const LocalCase c = make_local(map, random_pose(rng, {{10, 10}, {30, 30}}), 9.0, 0.3, 0.03, rng);
    if (c.true_count < 3) continue;
    const RansacDef def;
    const ExhaustiveLocalizer ex(map, def);
    const MapMatcher& m = ex.matcher();
    int best_raw = 0;
    for (std::size_t i = 0; i < c.local.size(); ++i) {
      for (std::size_t j = i + 1; j < c.local.size(); ++j) {
        const Vec2 d = c.local[j] - c.local[i];
        if (d.norm() < def.min_pair_length || d.norm() > def.max_pair_length) continue;
        for (std::size_t a = 0; a < map.size(); ++a) {
          for (std::size_t b = 0; b < map.size(); ++b) {
            const Vec2 e = map[b] - map[a];
            if (a == b || std::fabs(e.norm() - d.norm()) > def.pair_tolerance - 1e-4) continue;
            const double th = std::atan2(e.y, e.x) - std::atan2(d.y, d.x);
            const Vec2 mid = (c.local[i] + c.local[j]) * 0.5, mmid = (map[a] + map[b]) * 0.5;
            const Pose2 raw{mmid - rotate(mid, th), th};
            best_raw = std::max(best_raw, m.evaluate(raw, c.local).inliers);
          }
        }
      }
    }
    Rng unused(0);
    const auto h = ex.localize(c.local, unused);
    ASSERT_FALSE(h.empty());
    EXPECT_GE(h[0].inliers, best_raw);  // refinement never loses inliers
    const int floor = std::min(static_cast<int>(std::ceil(def.relative_score * h[0].inliers - 1e-9)),
                               h[0].inliers - def.score_slack);
    for (const auto& x : h) {
      EXPECT_GE(x.inliers, floor);
      EXPECT_DOUBLE_EQ(x.score, static_cast<double>(x.inliers) / c.local.size());
    }
  }
}

TEST(Localizer, LocalFrameFarFromItsLandmarks) {
  // After a long episode the odometry origin may lie a kilometre from the landmarks
  // seen now; hypotheses are still exact, and merging compares them at the landmarks.
  Rng rng(6);
  const std::vector<Vec2> map = random_points(rng, 300, {{0, 0}, {100, 100}});
  const RansacLocalizer loc(map);
  int ok = 0;
  for (int t = 0; t < 10; ++t) {
    const Pose2 robot = random_pose(rng, {{15, 15}, {85, 85}});
    LocalCase c = make_local(map, robot, 10.0, 0.2, 0.03, rng);
    // The local frame: the robot's frame moved 1.2 km back along a random direction.
    const Pose2 odo{{1200.0 * std::cos(t * 0.7), 1200.0 * std::sin(t * 0.7)}, rng.uniform(-M_PI, M_PI)};
    for (Vec2& p : c.local) p = odo.apply(p);
    const Pose2 truth = robot.compose(Pose2{odo.inverse_apply({0, 0}), -odo.theta});
    const auto h = loc.localize(c.local, rng);
    // The origin itself is only as good as the heading times 1.2 km; the robot (at the
    // odometry pose `odo`) lands where it really is.
    if (!h.empty() && ang_error_deg(h[0].pose, truth) < 0.5 && (h[0].pose.compose(odo).p - robot.p).norm() < 0.1) {
      ++ok;
    }
  }
  EXPECT_GE(ok, 9);
}

TEST(Localizer, AliasedGridGivesSeveralDistinctHypotheses) {
  std::vector<Vec2> grid;
  for (int i = 0; i < 12; ++i) {
    for (int j = 0; j < 12; ++j) grid.push_back({4.0 * i, 4.0 * j});
  }
  const Pose2 truth{{22.3, 21.1}, deg2rad(30)};
  Rng rng(3);
  const LocalCase c = make_local(grid, truth, 6.0, 0.0, 0.0, rng);
  ASSERT_GE(c.local.size(), 5u);
  RansacDef def;
  def.max_hypotheses = 400;  // every placement of the patch inside the grid, 4 turns each
  for (const Localizer* loc : std::initializer_list<const Localizer*>{
           new RansacLocalizer(grid, def), new ExhaustiveLocalizer(grid, def)}) {
    const std::unique_ptr<const Localizer> owned(loc);
    const auto h = loc->localize(c.local, rng);
    ASSERT_GE(h.size(), 16u);
    // Shifts by grid steps and quarter turns explain the local map as well.
    for (int k = 0; k < 16; ++k) EXPECT_DOUBLE_EQ(h[static_cast<std::size_t>(k)].score, h[0].score);
    EXPECT_DOUBLE_EQ(h[0].score, 1.0);
    Vec2 cen;
    for (const Vec2& p : c.local) cen = cen + p * (1.0 / c.local.size());
    for (std::size_t a = 0; a < h.size(); ++a) {
      for (std::size_t b = a + 1; b < h.size(); ++b) {
        const bool apart = (h[a].pose.apply(cen) - h[b].pose.apply(cen)).norm() > 0.5 ||
                           ang_error_deg(h[a].pose, h[b].pose) > 5.0;
        EXPECT_TRUE(apart) << a << " and " << b << " are the same hypothesis";
      }
      if (a) {
        EXPECT_LE(h[a].inliers, h[a - 1].inliers);  // ranked
      }
    }
    bool has_truth = false;
    for (const auto& x : h) has_truth = has_truth || (pos_error(x.pose, truth) < 0.01 && ang_error_deg(x.pose, truth) < 0.01);
    EXPECT_TRUE(has_truth);
  }
}

TEST(Localizer, RefinementReducesError) {
  Rng rng(99);
  const std::vector<Vec2> map = random_points(rng, 300, {{0, 0}, {100, 100}});
  RansacDef raw_def;
  raw_def.refine_iterations = 0;
  const RansacLocalizer refined(map), raw(map, raw_def);
  double err_raw = 0, err_ref = 0;
  int n = 0;
  for (int t = 0; t < 20; ++t) {
    const Pose2 truth = random_pose(rng, {{15, 15}, {85, 85}});
    const LocalCase c = make_local(map, truth, 10.0, 0.0, 0.08, rng);
    if (c.true_count < 6) continue;
    Rng a(t), b(t);  // same sampling: refinement does not change the search
    const auto hr = raw.localize(c.local, a);
    const auto hf = refined.localize(c.local, b);
    ASSERT_FALSE(hr.empty());
    ASSERT_FALSE(hf.empty());
    if (!recovered(hr, truth, 1.0, 10.0)) continue;  // a different place: not comparable
    err_raw += pos_error(hr[0].pose, truth);
    err_ref += pos_error(hf[0].pose, truth);
    EXPECT_GE(hf[0].inliers, hr[0].inliers);
    ++n;
  }
  ASSERT_GE(n, 12);
  EXPECT_LT(err_ref, 0.7 * err_raw) << "mean error refined " << err_ref / n << " m, raw " << err_raw / n << " m";
}

TEST(Localizer, RealNcltMap) {
  const std::string path = std::string(AMM_SHARED_DATA_DIR) + "/nclt_poles.csv";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "real map not found at " << path << " (shared data absent)";
  const PoleMap pm = read_pole_csv(path);
  const std::vector<Vec2> map = pole_positions(pm);
  const RansacLocalizer loc(pm);
  Rng rng(12);
  int ok = 0, trials = 0;
  while (trials < 20) {
    const Vec2 at = map[rng.below(map.size())] + Vec2{rng.uniform(-3, 3), rng.uniform(-3, 3)};
    // A rotated and translated local frame (far from the map's own origin).
    const Pose2 truth{at, rng.uniform(-M_PI, M_PI)};
    const LocalCase c = make_local(map, truth, 10.0, 0.0, 0.02, rng);
    if (c.true_count < 5) continue;
    ++trials;
    const auto h = loc.localize(c.local, rng);
    if (recovered(h, truth)) ++ok;
  }
  EXPECT_GE(ok, 19) << ok << " of " << trials << " local maps localized on the NCLT map";
}

TEST(Localizer, EdgeCases) {
  EXPECT_THROW(RansacLocalizer(std::vector<Vec2>{}), LocalizeError);
  EXPECT_THROW(ExhaustiveLocalizer(PoleMap{}), LocalizeError);
  EXPECT_THROW(RansacLocalizer(std::vector<Vec2>{{0, NAN}}), LocalizeError);
  RansacDef bad;
  bad.pair_tolerance = 0.5;  // > inlier_radius
  try {
    RansacLocalizer l(std::vector<Vec2>{{0, 0}}, bad);
    FAIL() << "no error";
  } catch (const LocalizeError& e) {
    EXPECT_NE(std::string(e.what()).find("pair_tolerance"), std::string::npos) << e.what();
  }
  RansacDef tiny;
  tiny.max_pairs = 3;
  EXPECT_THROW(RansacLocalizer(std::vector<Vec2>{{0, 0}, {2, 0}, {4, 0}, {6, 0}}, tiny), LocalizeError);

  const RansacLocalizer loc(std::vector<Vec2>{{0, 0}, {3, 0}, {0, 4}});
  Rng rng(1);
  EXPECT_TRUE(loc.localize({}, rng).empty());
  EXPECT_TRUE(loc.localize({{1, 1}}, rng).empty());
  EXPECT_THROW(loc.localize({{1, 1}, {INFINITY, 0}}, rng), LocalizeError);
  // Two landmarks: a pair of matching length gives both orientations, score 1.
  const auto h = loc.localize({{10, 10}, {13, 10}}, rng);
  ASSERT_EQ(h.size(), 2u);
  EXPECT_DOUBLE_EQ(h[0].score, 1.0);
  EXPECT_DOUBLE_EQ(h[1].score, 1.0);
}

TEST(Localizer, DeterministicForASeedAndDrawsOnce) {
  Rng g(4);
  const std::vector<Vec2> map = random_points(g, 300, {{0, 0}, {100, 100}});
  const RansacLocalizer loc(map);
  const LocalCase c = make_local(map, random_pose(g, {{20, 20}, {80, 80}}), 10.0, 0.3, 0.05, g);
  Rng a(42), b(42);
  const auto ha = loc.localize(c.local, a), hb = loc.localize(c.local, b);
  ASSERT_EQ(ha.size(), hb.size());
  for (std::size_t k = 0; k < ha.size(); ++k) {
    EXPECT_EQ(ha[k].pose, hb[k].pose);
    EXPECT_EQ(ha[k].score, hb[k].score);
    EXPECT_EQ(ha[k].rms, hb[k].rms);
  }
  Rng fresh(42);
  fresh.next_u64();
  EXPECT_EQ(a.next_u64(), fresh.next_u64());  // exactly one draw per call
}

// ---------------------------------------------------------------------------------
// `amm localize`

TEST(LocalizeCli, WritesRankedCsv) {
  Rng rng(31);
  const std::vector<Vec2> map = random_points(rng, 200, {{0, 0}, {80, 80}});
  const Pose2 truth{{40, 41}, deg2rad(-120)};
  const LocalCase c = make_local(map, truth, 10.0, 0.2, 0.01, rng);
  std::string map_csv = "x,y\n", local_csv = "# local landmarks\n";
  for (const Vec2& p : map) map_csv += format_fixed(p.x, 6) + "," + format_fixed(p.y, 6) + "\n";
  for (const Vec2& p : c.local) local_csv += format_fixed(p.x, 6) + "," + format_fixed(p.y, 6) + "\n";
  const std::string mp = write_temp("loc_map.csv", map_csv), lp = write_temp("loc_local.csv", local_csv);
  std::ostringstream out, again;
  EXPECT_EQ(run_localize(mp, lp, 3, out), 0);
  EXPECT_EQ(run_localize(mp, lp, 3, again), 0);
  EXPECT_EQ(out.str(), again.str());  // fixed seed
  std::istringstream in(out.str());
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "rank,x,y,theta_deg,score");
  int rank = 0;
  double prev = 2;
  while (std::getline(in, line)) {
    ++rank;
    const auto f = split(line, ',');
    ASSERT_EQ(f.size(), 5u) << line;
    EXPECT_EQ(*parse_int(f[0]), rank);
    for (std::size_t k = 1; k < 5; ++k) EXPECT_EQ(f[k].size() - f[k].find('.'), 7u) << line;  // 6 decimals
    const double th = *parse_double(f[3]), score = *parse_double(f[4]);
    EXPECT_GT(th, -180.0);
    EXPECT_LE(th, 180.0);
    EXPECT_LE(score, prev);
    prev = score;
    if (rank == 1) {
      EXPECT_NEAR(*parse_double(f[1]), 40, 0.1);
      EXPECT_NEAR(*parse_double(f[2]), 41, 0.1);
      EXPECT_NEAR(th, -120, 1.0);
    }
  }
  EXPECT_GE(rank, 1);
  EXPECT_LE(rank, 3);

  // One local landmark: nothing to localize, the header alone.
  std::ostringstream one;
  EXPECT_EQ(run_localize(mp, write_temp("loc_one.csv", "5,5\n"), 5, one), 0);
  EXPECT_EQ(one.str(), "rank,x,y,theta_deg,score\n");
}

TEST(LocalizeCli, BadInputGivesClearErrors) {
  const std::string good = write_temp("loc_good.csv", "0,0\n3,0\n0,4\n");
  auto message = [](auto&& f) -> std::string {
    try {
      f();
    } catch (const IoError& e) {
      return std::string("IoError: ") + e.what();
    } catch (const LayoutError& e) {
      return std::string("LayoutError: ") + e.what();
    } catch (const LocalizeError& e) {
      return std::string("LocalizeError: ") + e.what();
    }
    return "no error";
  };
  std::ostringstream out;
  const std::string missing = (std::filesystem::path(::testing::TempDir()) / "no_such_map.csv").string();
  std::string m = message([&] { run_localize(missing, good, 5, out); });
  EXPECT_NE(m.find("IoError"), std::string::npos) << m;  // read_file()'s own error, unchanged
  EXPECT_NE(m.find("no_such_map.csv"), std::string::npos) << m;

  const std::string empty = write_temp("loc_empty.csv", "x,y\n");
  m = message([&] { run_localize(good, empty, 5, out); });
  EXPECT_NE(m.find("loc_empty.csv: no poles"), std::string::npos) << m;

  const std::string malformed = write_temp("loc_bad.csv", "x,y\n1,2\n3,abc\n");
  m = message([&] { run_localize(malformed, good, 5, out); });
  EXPECT_NE(m.find("loc_bad.csv:3:"), std::string::npos) << m;

  m = message([&] { run_localize(good, good, 0, out); });
  EXPECT_NE(m.find("LocalizeError: --top"), std::string::npos) << m;
  EXPECT_TRUE(out.str().empty());  // nothing written on error
}

TEST(LocalizeCli, ThetaStaysInHalfOpenRange) {
  PoseHypothesis h;
  h.pose = {{1, 2}, -M_PI + 1e-12};  // rounds to -180.000000: printed as 180
  h.score = 0.5;
  EXPECT_EQ(hypotheses_csv({h}, 1), "rank,x,y,theta_deg,score\n1,1.000000,2.000000,180.000000,0.500000\n");
  h.pose.theta = -1e-12;
  EXPECT_EQ(hypotheses_csv({h, h}, 1), "rank,x,y,theta_deg,score\n1,1.000000,2.000000,0.000000,0.500000\n");
}
