// ics.axis_rule robust against the paper's entropy rule (perception/ics.h; the harness:
// tests/perception/ics_shift.h).
#include "tests/perception/ics_shift.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/error.h"
#include "perception/ics.h"

using namespace amm;
using namespace amm::test;

namespace {

IcsDef rule(IcsAxisRule r) {
  IcsDef d;
  d.mode = IcsMode::Axis;
  d.axis_rule = r;
  return d;
}

double gap_deg(double a, double b, double period) {
  const double d = std::fmod(std::fabs(rad2deg(a) - rad2deg(b)), period);
  return std::min(d, period - d);
}

}  // namespace

TEST(IcsRobust, Names) {
  EXPECT_STREQ(ics_axis_rule_name(IcsAxisRule::Entropy), "entropy");
  EXPECT_STREQ(ics_axis_rule_name(IcsAxisRule::Robust), "robust");
  IcsDef d;
  EXPECT_EQ(d.axis_rule, IcsAxisRule::Entropy);  // the paper's rule by default
  d.axis_rule = static_cast<IcsAxisRule>(7);
  EXPECT_THROW(d.validate(), InputError);
}

// The dominant line: the pair line with the most points within 0.3 m, its points in
// index order; none when fewer than 5 points lie on it.
TEST(IcsRobust, DominantLineIsTheEdge) {
  std::vector<Vec2> pts;
  for (int i = 0; i < 12; ++i) pts.push_back({i * 0.9, 0.05 * (i % 2)});
  pts.insert(pts.begin() + 3, Vec2{2, 4});
  pts.push_back({5, -3});
  pts.push_back({6, 0.29});  // within the inlier distance: on the line
  const std::vector<std::size_t> on = dominant_line(pts);
  std::vector<std::size_t> want;
  for (std::size_t k = 0; k < pts.size(); ++k) {
    if (k != 3 && k != 13) want.push_back(k);
  }
  EXPECT_EQ(on, want);
  EXPECT_TRUE(dominant_line({{0, 0}, {3, 0}, {6, 0}, {9, 0}, {5, 5}}).empty());        // 4 on the line
  EXPECT_TRUE(dominant_line({{0, 0}, {0.5, 0}, {1, 0}, {1.5, 0}, {1.9, 0}}).empty());  // no pair 2 m apart
}

// Clean straight edges (no shift): the robust axis is the entropy rule's within one axis
// step. (Not on a clean corner: there the entropy rule takes neither side, measured a
// median 29 degrees off both, docs/EXPERIMENTS.md; the robust rule takes one side.)
TEST(IcsRobust, CleanEdgesGiveTheEntropyAxis) {
  const IcsDef e = rule(IcsAxisRule::Entropy), r = rule(IcsAxisRule::Robust);
  for (std::uint64_t i = 0; i < 300; ++i) {
    const ShiftedScene s = shifted_scene(EdgeScene::Edge, 0.0, 10.0, 3, i);
    const double a = compute_ics(s.map, s.pose, e).theta, b = compute_ics(s.map, s.pose, r).theta;
    EXPECT_LE(gap_deg(a, b, 180), e.axis_step_deg) << "map " << i;
  }
  const AxisErrorStats corner = shifted_axis_errors(EdgeScene::Corner, 0.0, r, 3, 300);
  EXPECT_LE(corner.p95, 1.0);
}

// A straight edge with two poles off it (the case: appearance poles on the
// inner side of a rectangle's edge): the entropy rule's axis tilts, the robust one stays
// on the edge.
TEST(IcsRobust, OffEdgePolesDoNotTiltTheAxis) {
  std::vector<Vec2> pts;
  for (int i = -9; i <= 9; ++i) pts.push_back({i * 0.5 + 0.05 * ((i * 7) % 3), 0});
  pts.push_back({3.5, 6.0});
  pts.push_back({4.5, 7.5});
  const Vec2 robot{0, 2};
  const double e = max_entropy_axis(pts, robot, rule(IcsAxisRule::Entropy));
  const double r = robust_entropy_axis(pts, robot, rule(IcsAxisRule::Robust));
  EXPECT_GT(gap_deg(e, 0, 180), 2.0);
  EXPECT_LE(gap_deg(r, 0, 180), 0.1);
}

// Over many shifted local maps (30 % shift): the robust rule's 95th percentile stays
// within 1 degree of the edge; the entropy rule's does not.
TEST(IcsRobust, ShiftedEdgesStayOnTheEdge) {
  const AxisErrorStats e = shifted_axis_errors(EdgeScene::Edge, 0.3, rule(IcsAxisRule::Entropy), 1, 300);
  const AxisErrorStats r = shifted_axis_errors(EdgeScene::Edge, 0.3, rule(IcsAxisRule::Robust), 1, 300);
  EXPECT_LE(r.p95, 1.0);
  EXPECT_GT(e.p95, 1.0);
}

// Deterministic: the same points give the same bits, however often; no state carries
// over between calls (the entropy fallback's thread-local tables included).
TEST(IcsRobust, Deterministic) {
  const IcsDef r = rule(IcsAxisRule::Robust);
  std::vector<std::uint64_t> first;
  for (int pass = 0; pass < 2; ++pass) {
    for (std::uint64_t i = 0; i < 40; ++i) {
      const ShiftedScene s = shifted_scene(i % 2 ? EdgeScene::Corner : EdgeScene::Edge, 0.5, 10.0, 9, i);
      const auto bits = std::bit_cast<std::uint64_t>(compute_ics(s.map, s.pose, r).theta);
      if (pass == 0)
        first.push_back(bits);
      else
        EXPECT_EQ(bits, first[i]) << "map " << i;
    }
  }
  // Too few points: -1 (the robot's heading), as the entropy rule.
  EXPECT_EQ(robust_entropy_axis({{1, 1}}, {0, 0}, r), -1);
  // No edge (scattered points): the entropy rule on all of them.
  const std::vector<Vec2> blob = {{0, 0}, {3, 1}, {-2, 4}, {5, -3}, {1, 6}, {-4, -2}};
  EXPECT_EQ(std::bit_cast<std::uint64_t>(robust_entropy_axis(blob, {0, 0}, r)),
            std::bit_cast<std::uint64_t>(max_entropy_axis(blob, {0, 0}, r)));
}
