// matching/map_matcher.h: the pair table and the RANSAC bound.
#include "matching/map_matcher.h"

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
#include "matching/ransac_localizer.h"
#include "sim/layout.h"
#include "tests/support/matching_cases.h"

using namespace amm;
using namespace amm::test;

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
