// The registered local map (local_map.registration: scan_to_map): the exact-odometry
// identity and a known odometry error recovered.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "core/rng.h"
#include "perception/local_map.h"
#include "sim/layout.h"
#include "sim/odometry.h"
#include "sim/range_finder.h"
#include "sim/world.h"
#include "tests/support/scenes.h"

using namespace amm;
using amm::test::scan_at;

namespace {

LocalMapDef registered(double translation_noise, double rotation_noise_deg) {
  LocalMapDef d;
  d.registration = Registration::ScanToMap;
  d.odometry.translation_noise = translation_noise;
  d.odometry.rotation_noise_deg = rotation_noise_deg;
  return d;
}

// A walk of 12 moves of about 6 m inside the ring of the circular prototype, 3 m from the
// poles, heading along the ring and turning a little at each pose (world frame).
std::vector<Pose2> walk(const PoleMap& map, std::uint64_t seed) {
  Vec2 c;
  for (const Pole& p : map.poles) c = c + p.pos() * (1.0 / static_cast<double>(map.poles.size()));
  double r = 0;
  for (const Pole& p : map.poles) r += (p.pos() - c).norm() / static_cast<double>(map.poles.size());
  Rng rng(seed);
  std::vector<Pose2> poses;
  const double start = rng.uniform(-M_PI, M_PI);
  for (int k = 0; k < 13; ++k) {
    const double a = start + k * 6.0 / r;
    poses.push_back({{c.x + (r - 3) * std::cos(a), c.y + (r - 3) * std::sin(a)},
                     wrap_angle(a + M_PI / 2 + rng.uniform(-0.3, 0.3))});
  }
  return poses;
}

}  // namespace

TEST(Registration, ExactOdometryGivesTheUnregisteredMapBitForBit) {
  const PoleMap map = test::prototype_map(LayoutType::Circular, 3);
  LocalMap plain, reg(registered(0, 0));
  for (const Pose2& pose : walk(map, 5)) {
    const Scan scan = scan_at(map, pose);
    plain.add_scan(scan, pose);
    reg.add_scan(scan, pose);
    ASSERT_EQ(reg.robot(), plain.robot());
  }
  ASSERT_EQ(reg.landmarks().size(), plain.landmarks().size());
  for (std::size_t i = 0; i < plain.landmarks().size(); ++i) {
    EXPECT_EQ(reg.landmarks()[i].pos, plain.landmarks()[i].pos);
    EXPECT_EQ(reg.landmarks()[i].hits, plain.landmarks()[i].hits);
  }
  EXPECT_EQ(reg.free_space().count(), plain.free_space().count());
  EXPECT_FALSE(reg.last_registration().registered);
}

TEST(Registration, AKnownOdometryErrorIsRecovered) {
  const PoleMap map = test::prototype_map(LayoutType::Circular, 3);
  const std::vector<Pose2> poses = walk(map, 7);
  // Odometry that is exact at the first pose and off by a fixed error at the second.
  const Pose2 error{{0.4, -0.3}, deg2rad(2.0)};
  LocalMap lm(registered(0.05, 1.0));
  lm.add_scan(scan_at(map, poses[0]), poses[0]);
  const Pose2 reported = poses[1].compose(error);
  lm.add_scan(scan_at(map, poses[1]), reported);
  ASSERT_TRUE(lm.last_registration().registered);
  EXPECT_GE(lm.last_registration().inliers, 3);
  EXPECT_LT((lm.robot().p - poses[1].p).norm(), 0.05);
  EXPECT_LT(std::fabs(rad2deg(wrap_angle(lm.robot().theta - poses[1].theta))), 0.3);
  // Without registration the same odometry leaves the error in the map: duplicated poles.
  LocalMap plain;
  plain.add_scan(scan_at(map, poses[0]), poses[0]);
  plain.add_scan(scan_at(map, poses[1]), reported);
  EXPECT_GT(plain.landmarks().size(), lm.landmarks().size());
}

TEST(Registration, AWalkWithNoisyOdometryKeepsTheMapNearTrue) {
  const PoleMap map = test::prototype_map(LayoutType::Circular, 3);
  const std::vector<Pose2> poses = walk(map, 11);
  Rng rng(13);
  const OdometryDef noise{0.02, 1.0};
  Odometry odo(noise);
  LocalMap reg(registered(noise.translation_noise, noise.rotation_noise_deg)), plain;
  // The odometry frame is the first pose: compare in that frame.
  const Pose2 origin = poses[0];
  double worst_reg = 0, worst_plain = 0;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    if (k > 0) odo.move(poses[k - 1], poses[k], rng);
    const Scan scan = scan_at(map, poses[k]);
    reg.add_scan(scan, odo.estimate());
    plain.add_scan(scan, odo.estimate());
    const Pose2 truth{origin.inverse_apply(poses[k].p), wrap_angle(poses[k].theta - origin.theta)};
    worst_reg = std::max(worst_reg, (reg.robot().p - truth.p).norm());
    worst_plain = std::max(worst_plain, (plain.robot().p - truth.p).norm());
  }
  EXPECT_LT(worst_reg, 0.5);
  EXPECT_GT(worst_plain, 2 * worst_reg) << worst_plain << " " << worst_reg;
}

TEST(Registration, TheDefRefusesABadSigmaAndAnUnknownMode) {
  LocalMapDef d;
  d.registration_sigma = 0;
  EXPECT_THROW(d.validate(), InputError);
  d = LocalMapDef{};
  d.registration = static_cast<Registration>(7);
  EXPECT_THROW(d.validate(), InputError);
  EXPECT_STREQ(registration_name(Registration::ScanToMap), "scan_to_map");
  EXPECT_STREQ(registration_name(Registration::None), "none");
}
