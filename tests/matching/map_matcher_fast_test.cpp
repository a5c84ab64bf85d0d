// matching/map_matcher.h and matching/grid_index.h: the block scoring of HypothesisSearch
// (four landmarks at a time through GridIndex::any_within_images4, AVX2 or portable)
// against the reference scoring (one landmark at a time), field for field, on road-like
// maps and on the real NCLT map.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "core/rng.h"
#include "matching/grid_index.h"
#include "matching/map_matcher.h"
#include "matching/ransac_localizer.h"
#include "sim/layout.h"
#include "tests/support/matching_cases.h"

using namespace amm;
using namespace amm::test;

namespace {

// Restores the process-wide switches on scope exit.
struct Switches {
  bool simd = GridIndex::simd_enabled();
  bool reference = HypothesisSearch::reference_scoring();
  ~Switches() {
    GridIndex::set_simd(simd);
    HypothesisSearch::set_reference_scoring(reference);
  }
};

// Whether this CPU runs the AVX2 path (set_simd(true) is refused without AVX2).
bool cpu_avx2() {
  const bool prev = GridIndex::set_simd(true);
  const bool got = GridIndex::simd_enabled();
  GridIndex::set_simd(prev);
  return got;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// A road layout (poles along 1 km) plus 10 % random poles over its strip.
std::vector<Vec2> road_map(std::uint64_t seed) {
  LayoutDef d;
  d.type = LayoutType::Road;
  Rng rng(seed);
  std::vector<Vec2> map = pole_positions(make_prototype(d, rng));
  const std::size_t extra = map.size() / 10;
  for (std::size_t i = 0; i < extra; ++i) map.push_back({rng.uniform(-10, 1010), rng.uniform(490, 510)});
  return map;
}

std::vector<Vec2> rectangular_map(std::uint64_t seed) {
  LayoutDef d;
  d.type = LayoutType::Rectangular;
  Rng rng(seed);
  return pole_positions(make_prototype(d, rng));
}

std::vector<Vec2> nclt_map() {
  const std::string path = std::string(AMM_POLE_MAPS_DIR) + "/nclt.csv";  // shipped (data/README.md)
  return pole_positions(read_pole_csv(path));
}

// Cases around random map poles: local maps of the poles within `radius`, 5 cm noise,
// `outliers` of them outliers, in a random frame; a few without noise (landmarks on
// exact map positions: distances at the inlier radius are then common) and a few
// far from every pole (nothing matches).
std::vector<LocalCase> cases_of(const std::vector<Vec2>& map, int count, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<LocalCase> out;
  for (int c = 0; c < count; ++c) {
    const Vec2 at = map[rng.below(map.size())] + Vec2{rng.uniform(-3, 3), rng.uniform(-3, 3)};
    const Pose2 truth{at, rng.uniform(-M_PI, M_PI)};
    const double radius = c % 5 == 4 ? 25.0 : rng.uniform(4.0, 12.0);
    const double noise = c % 7 == 3 ? 0.0 : 0.05;
    const double outliers = c % 3 == 0 ? 0.0 : rng.uniform(0.0, 0.4);
    LocalCase k = make_local(map, truth, radius, outliers, noise, rng);
    if (c % 11 == 5) {
      for (Vec2& p : k.local) p = p + Vec2{1e4, -1e4};  // matches nowhere
    }
    if (k.local.size() >= 2) out.push_back(std::move(k));
  }
  return out;
}

void expect_same(const std::vector<PoseHypothesis>& fast, const std::vector<PoseHypothesis>& ref,
                 const std::string& what) {
  ASSERT_EQ(fast.size(), ref.size()) << what;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    EXPECT_TRUE(same_bits(fast[k].pose.p.x, ref[k].pose.p.x)) << what << " #" << k;
    EXPECT_TRUE(same_bits(fast[k].pose.p.y, ref[k].pose.p.y)) << what << " #" << k;
    EXPECT_TRUE(same_bits(fast[k].pose.theta, ref[k].pose.theta)) << what << " #" << k;
    EXPECT_TRUE(same_bits(fast[k].score, ref[k].score)) << what << " #" << k;
    EXPECT_EQ(fast[k].inliers, ref[k].inliers) << what << " #" << k;
    EXPECT_TRUE(same_bits(fast[k].rms, ref[k].rms)) << what << " #" << k;
  }
}

struct SearchTrace {
  std::vector<int> best, threshold;
  std::vector<std::uint64_t> tried, tests;
  std::vector<PoseHypothesis> result;
};

// Every local pair (up to `limit`) tried in order, the search's counters after each.
SearchTrace trace(const MapMatcher& m, const std::vector<Vec2>& local, int floor, std::size_t limit) {
  HypothesisSearch s(m, local, floor);
  SearchTrace t;
  const auto& pairs = s.local_pairs();
  for (std::size_t k = 0; k < pairs.size() && k < limit; ++k) {
    s.try_pair(pairs[k].first, pairs[k].second);
    t.best.push_back(s.best_inliers());
    t.threshold.push_back(s.threshold());
    t.tried.push_back(s.hypotheses_tried());
    t.tests.push_back(s.tests());
  }
  t.result = s.finish();
  return t;
}

// The fast search (AVX2 when `simd`, else portable) against the reference on `cases`.
// `blocks`: the map's grid has sub-cell masks, so the block scoring runs (with AVX2).
void compare_searches(const std::vector<Vec2>& map, const std::vector<LocalCase>& cases, const std::string& name,
                      bool blocks) {
  const Switches keep;
  const MapMatcher m(map, RansacDef{});
  EXPECT_EQ(m.grid().sub_cell_masks(), blocks) << name;
  std::size_t compared = 0;
  for (std::size_t c = 0; c < cases.size(); ++c) {
    const std::vector<Vec2>& local = cases[c].local;
    const int n = static_cast<int>(local.size());
    // No floor, and a floor near the true count (the step localizer's rival bound).
    for (int floor : {0, std::max(2, n * 3 / 4)}) {
      const std::size_t limit = n > 100 ? 3 : 8;
      HypothesisSearch::set_reference_scoring(true);
      const SearchTrace ref = trace(m, local, floor, limit);
      HypothesisSearch::set_reference_scoring(false);
      for (bool simd : {false, true}) {
        if (simd && !cpu_avx2()) continue;
        GridIndex::set_simd(simd);
        const SearchTrace fast = trace(m, local, floor, limit);
        const std::string what = name + " case " + std::to_string(c) + " (" + std::to_string(n) + " landmarks, floor " +
                                 std::to_string(floor) + (simd ? ", avx2)" : ", portable)");
        EXPECT_EQ(fast.best, ref.best) << what;
        EXPECT_EQ(fast.threshold, ref.threshold) << what;
        EXPECT_EQ(fast.tried, ref.tried) << what;
        EXPECT_EQ(fast.tests, ref.tests) << what;
        expect_same(fast.result, ref.result, what);
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, cases.size());
}

// Whole localize() calls: the same hypotheses and RansacStats with the same Rng.
void compare_localizers(const std::vector<Vec2>& map, const std::vector<LocalCase>& cases, const std::string& name) {
  const Switches keep;
  const RansacLocalizer loc(map);
  for (std::size_t c = 0; c < cases.size(); ++c) {
    for (int floor : {0, static_cast<int>(cases[c].local.size()) / 2}) {
      HypothesisSearch::set_reference_scoring(true);
      Rng r1(100 + c);
      RansacStats s1;
      const auto ref = loc.localize(cases[c].local, r1, s1, floor);
      HypothesisSearch::set_reference_scoring(false);
      Rng r2(100 + c);
      RansacStats s2;
      const auto fast = loc.localize(cases[c].local, r2, s2, floor);
      const std::string what = name + " localize case " + std::to_string(c) + " floor " + std::to_string(floor);
      EXPECT_EQ(s2.iterations, s1.iterations) << what;
      EXPECT_EQ(s2.local_pairs, s1.local_pairs) << what;
      EXPECT_EQ(s2.hypotheses, s1.hypotheses) << what;
      EXPECT_EQ(s2.tests, s1.tests) << what;
      EXPECT_EQ(s2.threshold, s1.threshold) << what;
      EXPECT_EQ(r2.next_u64(), r1.next_u64()) << what;
      expect_same(fast, ref, what);
    }
  }
}

}  // namespace

TEST(GridIndexFast, TestImagesEqualsAnyWithinInOrder) {
  // Dense (road, rectangle, a cluster whose cells hold runs longer than the four slots
  // read at once) and hashed (a wide scatter) grids; images around the points (many at
  // about the radius), across the box and far outside it (clamped cells), rotated and
  // translated as a search does; every early-exit bound, recording on and off.
  const Switches keep;
  Rng rng(31);
  std::vector<std::vector<Vec2>> maps = {road_map(3), rectangular_map(4),
                                         random_points(rng, 3000, {{-5e4, -5e4}, {5e4, 5e4}})};
  std::vector<Vec2> cluster;
  for (int i = 0; i < 400; ++i) cluster.push_back({rng.uniform(0, 3), rng.uniform(0, 3)});
  maps.push_back(cluster);
  const std::vector<bool> paths = cpu_avx2() ? std::vector<bool>{false, true} : std::vector<bool>{false};
  for (std::size_t mi = 0; mi < maps.size(); ++mi) {
    const std::vector<Vec2>& pts = maps[mi];
    ASSERT_EQ(GridIndex(pts, 0.8, 0.2).dense(), mi != 2) << "map " << mi;
    for (double radius : {0.2, 0.05}) {
      const GridIndex g(pts, 4.0 * radius, radius);
      std::size_t hits = 0, total = 0;
      for (int trial = 0; trial < 3000; ++trial) {
        const double a = rng.uniform(-M_PI, M_PI);
        const double c = std::cos(a), s = std::sin(a);
        const Vec2 t = pts[rng.below(pts.size())];
        const std::size_t m = rng.below(40);  // up to ten blocks: every step width
        std::vector<double> qx, qy;
        for (std::size_t k = 0; k < m; ++k) {
          Vec2 target;
          const int kind = static_cast<int>(rng.below(8));
          if (kind < 6) {
            const double ang = rng.uniform(0, 2 * M_PI), r = radius * rng.uniform(0.9, 1.1);
            target = pts[rng.below(pts.size())] + Vec2{r * std::cos(ang), r * std::sin(ang)};
          } else if (kind == 6) {
            target = pts[rng.below(pts.size())] + Vec2{rng.uniform(-30, 30), rng.uniform(-30, 30)};
          } else {
            target = Vec2{rng.uniform(-1e6, 1e6), rng.uniform(-1e6, 1e6)};
          }
          const Vec2 d = target - t;  // q with R(c, s) q + t ~ target
          qx.push_back(c * d.x + s * d.y);
          qy.push_back(-s * d.x + c * d.y);
        }
        while (qx.size() % 4 != 0 || qx.empty()) {
          qx.push_back(rng.uniform(-50, 50));  // padding: any values
          qy.push_back(rng.uniform(-50, 50));
        }
        // The reference: one any_within at a time, in order.
        std::vector<int> want_hit;
        for (std::size_t k = 0; k < m; ++k) {
          want_hit.push_back(g.any_within({c * qx[k] - s * qy[k] + t.x, s * qx[k] + c * qy[k] + t.y}, radius));
          hits += static_cast<std::size_t>(want_hit.back());
          ++total;
        }
        const int max_misses = static_cast<int>(rng.below(m + 1));
        int want_hits = 0, misses = 0;
        std::size_t want_tested = 0;
        while (want_tested < m) {
          want_hits += want_hit[want_tested];
          misses += !want_hit[want_tested];
          ++want_tested;
          if (misses > max_misses) break;
        }
        for (bool simd : paths) {
          GridIndex::set_simd(simd);
          for (bool record : {false, true}) {
            std::vector<std::uint32_t> tests(m + 4, 7), hit(m + 4, 7);
            int got_hits = 5;
            const std::size_t tested = g.test_images(qx.data(), qy.data(), m, c, s, t, radius, max_misses, &got_hits,
                                                     record ? tests.data() : nullptr, record ? hit.data() : nullptr);
            const std::string what = "map " + std::to_string(mi) + " trial " + std::to_string(trial) +
                                     (simd ? " avx2" : " portable") + (record ? " recording" : "");
            ASSERT_EQ(tested, want_tested) << what;
            ASSERT_EQ(got_hits, 5 + want_hits) << what;
            for (std::size_t k = 0; k < m + 4; ++k) {
              const bool in = record && k < want_tested;
              ASSERT_EQ(tests[k], in ? 8u : 7u) << what << " k " << k;
              ASSERT_EQ(hit[k], in ? 7u + static_cast<unsigned>(want_hit[k]) : 7u) << what << " k " << k;
            }
          }
        }
      }
      // Both answers are common (the test is not vacuous).
      EXPECT_GT(hits, total / 5) << "map " << mi;
      EXPECT_LT(hits, total * 4 / 5) << "map " << mi;
    }
  }
}

TEST(HypothesisSearchFast, EqualsReferenceOnRoads) {
  for (std::uint64_t seed : {7, 19}) {
    const std::vector<Vec2> map = road_map(seed);
    compare_searches(map, cases_of(map, 40, seed + 1), "road " + std::to_string(seed), true);
  }
}

TEST(HypothesisSearchFast, EqualsReferenceOnRectangles) {
  const std::vector<Vec2> map = rectangular_map(5);
  compare_searches(map, cases_of(map, 40, 6), "rectangular", true);
}

TEST(HypothesisSearchFast, EqualsReferenceOnNclt) {
  const std::vector<Vec2> map = nclt_map();
  compare_searches(map, cases_of(map, 40, 9), "nclt", false);  // hashed: the reference loop runs
}

TEST(HypothesisSearchFast, LocalizeEqualsReference) {
  const std::vector<Vec2> road = road_map(11);
  compare_localizers(road, cases_of(road, 30, 12), "road");
  const std::vector<Vec2> nclt = nclt_map();
  compare_localizers(nclt, cases_of(nclt, 30, 13), "nclt");
}
