// register_scan_to_map against plain expectations: an exact prior is returned bit for bit,
// a known rigid error is recovered, a parameter with a zero sigma never moves, and a
// correspondence outside the gate is not taken.
#include "matching/scan_registration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/rng.h"

using namespace amm;

namespace {

// Landmarks of a small scene and the estimates a robot at `truth` sees of them (robot frame).
struct Scene {
  std::vector<Vec2> landmarks{{3, 1}, {-2, 4}, {5, -3}, {-4, -4}, {1, 7}, {8, 2}};
  std::vector<Vec2> estimates(const Pose2& truth) const {
    std::vector<Vec2> out;
    for (const Vec2& l : landmarks) out.push_back(truth.inverse_apply(l));
    return out;
  }
};

}  // namespace

TEST(ScanRegistration, AnExactPriorIsReturnedBitForBit) {
  const Scene s;
  const Pose2 truth{{0.5, -0.2}, 0.3};
  const Pose2 predicted{{0.9, 0.1}, 0.33};
  const ScanRegistration r = register_scan_to_map(s.estimates(truth), s.landmarks, predicted, 0, 0, 0.1);
  EXPECT_EQ(r.pose, predicted);
  EXPECT_EQ(r.inliers, 0);
}

TEST(ScanRegistration, AKnownRigidErrorIsRecovered) {
  const Scene s;
  Rng rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Pose2 truth{{rng.uniform(-1, 1), rng.uniform(-1, 1)}, rng.uniform(-M_PI, M_PI)};
    const Pose2 predicted{{truth.p.x + rng.uniform(-0.6, 0.6), truth.p.y + rng.uniform(-0.6, 0.6)},
                          truth.theta + deg2rad(rng.uniform(-3, 3))};
    const ScanRegistration r = register_scan_to_map(s.estimates(truth), s.landmarks, predicted, 0.3, deg2rad(2), 0.05);
    EXPECT_EQ(r.inliers, 6) << trial;
    // The prior pulls the fit a little toward the prediction: by under 1 % of the error
    // here (six points of sigma 0.05 m against a prior of 0.3 m and 2 degrees).
    EXPECT_LT((r.pose.p - truth.p).norm(), 0.01) << trial;
    EXPECT_LT(std::fabs(wrap_angle(r.pose.theta - truth.theta)), deg2rad(0.05)) << trial;
  }
}

TEST(ScanRegistration, AZeroSigmaFixesItsParameter) {
  const Scene s;
  const Pose2 truth{{0, 0}, 0.2};
  // A pure turn: the position is exact, the heading is off by 2 degrees.
  const Pose2 predicted{{0, 0}, 0.2 + deg2rad(2)};
  const ScanRegistration turn = register_scan_to_map(s.estimates(truth), s.landmarks, predicted, 0, deg2rad(1), 0.05);
  EXPECT_EQ(turn.pose.p, predicted.p);
  EXPECT_LT(std::fabs(wrap_angle(turn.pose.theta - truth.theta)), deg2rad(0.1));
  // No heading noise: the heading stays, the position is fitted.
  const Pose2 shifted{{0.3, -0.2}, 0.2};
  const ScanRegistration move = register_scan_to_map(s.estimates(truth), s.landmarks, shifted, 0.2, 0, 0.05);
  EXPECT_EQ(move.pose.theta, shifted.theta);
  EXPECT_LT(move.pose.p.norm(), 0.01);
}

TEST(ScanRegistration, NothingWithinTheGateKeepsThePrediction) {
  const Scene s;
  const Pose2 truth{{0, 0}, 0};
  // 3 m off with a 0.1 m sigma: no landmark is within the gate of any estimate.
  const Pose2 predicted{{3, 0}, 0};
  const ScanRegistration r = register_scan_to_map(s.estimates(truth), s.landmarks, predicted, 0.1, deg2rad(0.5), 0.05);
  EXPECT_EQ(r.pose, predicted);
  EXPECT_EQ(r.inliers, 0);
}

TEST(ScanRegistration, OneCorrespondenceFixesTheTranslation) {
  const std::vector<Vec2> landmarks{{4, 0}};
  const std::vector<Vec2> estimates{{4, 0}};
  const Pose2 predicted{{0.3, 0.2}, 0};
  const ScanRegistration r = register_scan_to_map(estimates, landmarks, predicted, 0.2, deg2rad(1), 0.05);
  EXPECT_EQ(r.inliers, 1);
  // The fit balances the prior and the one point: it lands within the point's sigma.
  EXPECT_LT((r.pose.apply(estimates[0]) - landmarks[0]).norm(), 0.05);
}
