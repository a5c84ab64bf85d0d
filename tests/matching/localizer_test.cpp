// matching/ransac_localizer.h and exhaustive_localizer.h: known-pose recovery with
// outliers and noise, RANSAC against the exhaustive reference, aliasing, refinement, the
// real NCLT map and determinism.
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
#include "matching/exhaustive_localizer.h"
#include "matching/map_matcher.h"
#include "matching/ransac_localizer.h"
#include "sim/layout.h"
#include "tests/support/matching_cases.h"

using namespace amm;
using namespace amm::test;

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
    const int floor =
        std::min(static_cast<int>(std::ceil(def.relative_score * h[0].inliers - 1e-9)), h[0].inliers - def.score_slack);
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
    const Pose2 truth = robot.compose(odo.inverse());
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
  for (const Localizer* loc :
       std::initializer_list<const Localizer*>{new RansacLocalizer(grid, def), new ExhaustiveLocalizer(grid, def)}) {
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
        const bool apart =
            (h[a].pose.apply(cen) - h[b].pose.apply(cen)).norm() > 0.5 || ang_error_deg(h[a].pose, h[b].pose) > 5.0;
        EXPECT_TRUE(apart) << a << " and " << b << " are the same hypothesis";
      }
      if (a) {
        EXPECT_LE(h[a].inliers, h[a - 1].inliers);  // ranked
      }
    }
    bool has_truth = false;
    for (const auto& x : h)
      has_truth = has_truth || (pos_error(x.pose, truth) < 0.01 && ang_error_deg(x.pose, truth) < 0.01);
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
  const std::string path = std::string(AMM_POLE_MAPS_DIR) + "/nclt.csv";  // shipped (data/README.md)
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

// The floor of a search (the step localizer's rival bound, docs/LOCALIZATION.md): what
// reaches it is found as without it; what cannot is not, with less work.
TEST(Localizer, AFloorKeepsWhatReachesItAndDropsTheRest) {
  Rng rng(31);
  const RansacDef def;
  int cases = 0;
  for (int t = 0; t < 12; ++t) {
    const std::vector<Vec2> map = random_points(rng, 120, {{0, 0}, {60, 60}});
    const MapMatcher m(map, def);
    const LocalCase c = make_local(map, random_pose(rng, {{12, 12}, {48, 48}}), 10.0, 0.3, 0.03, rng);
    if (c.true_count < 4) continue;
    ++cases;
    auto search = [&](int floor) {
      HypothesisSearch s(m, c.local, floor);
      for (const auto& [i, j] : s.local_pairs()) s.try_pair(i, j);
      return s;
    };
    const HypothesisSearch plain = search(0);
    const std::vector<PoseHypothesis> ref = plain.finish();
    ASSERT_FALSE(ref.empty());
    // A floor at the contender floor of the best: the same best hypothesis, bit for bit.
    const int reach = contender_floor(def, ref[0].inliers, c.local.size());
    const std::vector<PoseHypothesis> kept = search(reach).finish();
    ASSERT_FALSE(kept.empty());
    EXPECT_EQ(kept[0].pose, ref[0].pose);
    EXPECT_EQ(kept[0].inliers, ref[0].inliers);
    EXPECT_EQ(kept[0].rms, ref[0].rms);
    for (const PoseHypothesis& h : kept) EXPECT_GE(h.inliers, reach);
    // A floor above every raw hypothesis: nothing, for fewer lookups.
    const HypothesisSearch above = search(plain.best_inliers() + 1);
    EXPECT_TRUE(above.finish().empty());
    EXPECT_GE(above.threshold(), plain.best_inliers() + 1);
    EXPECT_LT(above.tests(), plain.tests());
  }
  EXPECT_GE(cases, 8);
}

TEST(Localizer, RansacWithAFloorStopsOnceAHypothesisOfThatSizeWouldHaveShown) {
  Rng rng(8);
  const std::vector<Vec2> map = random_points(rng, 300, {{0, 0}, {100, 100}});
  const RansacLocalizer loc(map);
  int cases = 0;
  for (int t = 0; t < 20; ++t) {
    const Pose2 truth = random_pose(rng, {{15, 15}, {85, 85}});
    const LocalCase c = make_local(map, truth, 10.0, 0.2, 0.03, rng);
    if (c.true_count < 8) continue;
    ++cases;
    const int n = static_cast<int>(c.local.size());
    RansacStats plain, low, high;
    Rng r0(t), r1(t), r2(t);
    const auto h0 = loc.localize(c.local, r0, plain);
    // Below the truth's inliers: the truth is still found.
    const auto h1 = loc.localize(c.local, r1, low, c.true_count / 2);
    EXPECT_TRUE(recovered(h1, truth)) << "case " << t;
    // Above anything there is: nothing, after exactly the iterations the bound asks for
    // a hypothesis of that size (or every local pair), with less work than the plain search.
    const int floor = c.true_count + 1;  // outliers lie >= 1 m from every pole
    const auto h2 = loc.localize(c.local, r2, high, floor);
    if (!h0.empty() && h0[0].inliers >= floor) continue;  // an outlier did land on a pole
    EXPECT_TRUE(h2.empty());
    const RansacDef& d = loc.matcher().def();
    const int bound = ransac_iterations(static_cast<double>(floor) / n, d.confidence);
    EXPECT_EQ(high.iterations, std::min({high.local_pairs, d.max_iterations, bound}));
    EXPECT_LT(high.tests, plain.tests);
    EXPECT_EQ(r0.next_u64(), r2.next_u64());  // one draw either way
  }
  EXPECT_GE(cases, 10);
  // A floor below the stop score (a drifting local map's best may explain less than half
  // of it): still a bounded search, not max_iterations. 32 points that are no place of
  // the map; a chance alignment reaches 8 inliers with negligible probability.
  Rng g(100);
  const std::vector<Vec2> nowhere = random_points(g, 32, {{0, 0}, {25, 25}});
  RansacStats low;
  Rng r(5);
  const int weak = 8;
  EXPECT_TRUE(loc.localize(nowhere, r, low, weak).empty());
  const RansacDef& d = loc.matcher().def();
  const int bound = ransac_iterations(weak / 32.0, d.confidence);
  ASSERT_LT(weak / 32.0, d.stop_score);
  ASSERT_LT(bound, std::min(low.local_pairs, d.max_iterations));
  EXPECT_EQ(low.iterations, bound);
}
