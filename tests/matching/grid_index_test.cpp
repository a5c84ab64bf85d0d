// matching/grid_index.h: nearest and radius queries against brute force.
#include "matching/grid_index.h"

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
#include "sim/layout.h"
#include "tests/support/matching_cases.h"

using namespace amm;
using namespace amm::test;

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
  for (int i = 0; i < 300; ++i)
    pts.push_back(pts[static_cast<std::size_t>(i)] + Vec2{rng.uniform(-1, 1), rng.uniform(-1, 1)});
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
