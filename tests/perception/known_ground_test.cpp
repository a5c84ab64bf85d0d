#include "perception/known_ground.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "perception/local_map.h"
#include "sim/layout.h"
#include "tests/support/ground.h"
#include "tests/support/scenes.h"

using namespace amm;
using namespace amm::test;

namespace {

// A local map of scans along a path (odometry = truth).
LocalMap walked_map(const PoleMap& poles, const std::vector<Pose2>& path) {
  LocalMap lm;
  for (const Pose2& pose : path) lm.add_scan(scan_at(poles, pose), pose);
  return lm;
}

}  // namespace

TEST(KnownGround, CellsFrontiersAndRaysEqualBruteForce) {
  for (LayoutType t : kGeneratedLayouts) {
    const PoleMap poles = prototype_map(t, 5);
    const Pose2 a{poles.poles.at(0).pos() + Vec2{1.5, 0.5}, 0.3};
    const Pose2 b{a.p + Vec2{8, 3}, 0.3};
    const LocalMap map = walked_map(poles, {a, b});
    for (double cell : {1.0, 0.7}) {
      KnownGround ground(map, cell);
      const std::int64_t cx = ground.cell_of(a.p.x), cy = ground.cell_of(a.p.y);
      int unknown = 0, free = 0, landmark = 0;
      for (std::int64_t y = cy - 20; y <= cy + 20; ++y) {
        for (std::int64_t x = cx - 20; x <= cx + 20; ++x) {
          const GroundCell s = ground.state(x, y);
          ASSERT_EQ(s, brute_ground_cell(map, cell, x, y)) << layout_type_name(t) << " cell " << x << "," << y;
          unknown += s == GroundCell::Unknown;
          free += s == GroundCell::Free;
          landmark += s == GroundCell::Landmark;
          const bool brute_frontier =
              s == GroundCell::Free && (brute_ground_cell(map, cell, x + 1, y) == GroundCell::Unknown ||
                                        brute_ground_cell(map, cell, x - 1, y) == GroundCell::Unknown ||
                                        brute_ground_cell(map, cell, x, y + 1) == GroundCell::Unknown ||
                                        brute_ground_cell(map, cell, x, y - 1) == GroundCell::Unknown);
          ASSERT_EQ(ground.frontier(x, y), brute_frontier);
        }
      }
      EXPECT_GT(unknown, 0);
      EXPECT_GT(free, 0);
      EXPECT_GT(landmark, 0) << layout_type_name(t);
      for (int k = 0; k < 16; ++k) {
        const double th = k * 0.39269908169872414;
        const Vec2 dir{std::cos(th), std::sin(th)};
        for (const Pose2& from : {a, b}) {
          const double d = ground.unknown_along(from.p, dir, 60);
          EXPECT_EQ(d, brute_unknown_along(map, cell, from.p, dir, 60)) << layout_type_name(t) << " ray " << k;
          EXPECT_GT(d, 0);  // the robot's own cell is swept
        }
      }
    }
  }
}

TEST(KnownGround, AnEmptyMapIsUnknownEverywhereAndBadCellsThrow) {
  const LocalMap empty;
  KnownGround ground(empty, 1.0);
  EXPECT_EQ(ground.state(0, 0), GroundCell::Unknown);
  EXPECT_FALSE(ground.frontier(0, 0));
  EXPECT_EQ(ground.unknown_along({0.5, 0.5}, {1, 0}, 10), 0.0);
  EXPECT_THROW(KnownGround(empty, 0.0), std::invalid_argument);
  EXPECT_THROW(KnownGround(empty, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
}

// A scan swept free space out to the ORF range: along a ray into open ground the first
// unknown cell lies just past it, and not before the swept disc ends.
TEST(KnownGround, OpenGroundEndsAtTheRange) {
  PoleMap poles;  // one pole, far from the ray
  poles.poles.push_back({0.0f, 6.0f});
  const LocalMap map = walked_map(poles, {Pose2{{0, 0}, 0}});
  KnownGround ground(map, 1.0);
  const double d = ground.unknown_along({0, 0}, {1, 0}, 200);
  EXPECT_GE(d, 9.0);
  EXPECT_LE(d, 11.5);
  EXPECT_EQ(ground.unknown_along({0, 0}, {1, 0}, 5), std::numeric_limits<double>::infinity());
}
