// The drift localizer on crafted episodes: it confirms the true pose, follows a drifting
// local frame, loses a kidnapped robot and re-localizes it, and prefers the map whose
// evidence is larger over a dummy map.
#include "matching/pose_tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "core/error.h"
#include "core/rng.h"
#include "matching/ransac_localizer.h"

using namespace amm;

namespace {

// An irregular field of poles, 60 x 60 m.
std::vector<Vec2> field(std::uint64_t seed, int n = 150) {
  Rng rng(seed);
  std::vector<Vec2> out;
  while (static_cast<int>(out.size()) < n) {
    const Vec2 p{rng.uniform(0, 60), rng.uniform(0, 60)};
    bool far = true;
    for (const Vec2& q : out) far = far && (q - p).norm() > 1.5;
    if (far) out.push_back(p);
  }
  return out;
}

// What the robot at `pose` (map frame) sees within 10 m, in its own frame.
std::vector<Vec2> seen(const std::vector<Vec2>& map, const Pose2& pose) {
  std::vector<Vec2> out;
  for (const Vec2& q : map) {
    if ((q - pose.p).norm() < 10) out.push_back(pose.inverse_apply(q));
  }
  return out;
}

struct Rig {
  std::vector<std::unique_ptr<RansacLocalizer>> maps;
  std::unique_ptr<PoseTracker> tracker;
  Rng rng{5};
  // The local frame: the map frame displaced by `frame` (what odometry drift does).
  PoseTracker::Step step(const std::vector<Vec2>& world, const Pose2& truth, const Pose2& frame,
                         double translation_noise) {
    // The robot's pose in the local frame, and its scan.
    const Pose2 local{frame.inverse_apply(truth.p), wrap_angle(truth.theta - frame.theta)};
    scan = seen(world, truth);
    window.clear();
    for (const Vec2& e : scan) window.push_back(local.apply(e));
    TrackerInput in;
    in.window = &window;
    in.scan = &scan;
    in.robot = local;
    in.noise.translation_noise = translation_noise;
    in.noise.rotation_noise_deg = 1;
    return tracker->step(in, rng);
  }
  std::vector<Vec2> scan, window;
};

}  // namespace

TEST(PoseTracker, FollowsADriftingFrameAndRelocalizesAfterAKidnap) {
  const std::vector<Vec2> world = field(1);
  Rig run;
  run.maps.push_back(std::make_unique<RansacLocalizer>(world));
  run.tracker = std::make_unique<PoseTracker>(run.maps, TrackerDef{});
  // 20 steps of 2 m along a line; the local frame drifts 3 cm and 0.1 degrees a step.
  Pose2 truth{{5, 30}, 0};
  Pose2 frame;
  for (int t = 0; t < 20; ++t) {
    const PoseTracker::Step s = run.step(world, truth, frame, 0.025);
    ASSERT_EQ(s.best_map, 0) << t;
    EXPECT_LT((s.pose.p - truth.p).norm(), 0.05) << t;
    EXPECT_EQ(s.losses, 0) << t;
    if (t > 0) {
      EXPECT_EQ(s.searched, 0) << t;  // tracked, not searched
    }
    truth = truth.compose({{2, 0}, 0});
    frame = frame.compose({{0.03, 0.01}, deg2rad(0.1)});
  }
  // Kidnapped: the robot is elsewhere but its local pose moves on as if it were not.
  const Pose2 kidnapped{{20, 10}, 1.0};
  Pose2 local_truth = truth;  // where the local pose says it is
  int lost_at = -1, found_at = -1;
  for (int t = 0; t < 12; ++t) {
    // The local frame that keeps the local pose continuous: frame o local = the true pose.
    const Pose2 here = kidnapped.compose({{2.0 * t, 0}, 0});
    const Pose2 local_pose = local_truth.compose({{2.0 * t, 0}, 0});
    const Pose2 local{frame.inverse_apply(local_pose.p), wrap_angle(local_pose.theta - frame.theta)};
    const Pose2 jump = here.compose(local.inverse());
    const PoseTracker::Step s = run.step(world, here, jump, 0.025);
    if (s.losses > 0 && lost_at < 0) lost_at = t;
    if (lost_at >= 0 && found_at < 0 && s.best_map == 0 && (s.pose.p - here.p).norm() < 0.1) found_at = t;
  }
  // Lost after lost_after misses, re-localized when the map is searched again.
  EXPECT_EQ(lost_at, TrackerDef{}.lost_after - 1);
  EXPECT_EQ(found_at, lost_at);
}

TEST(PoseTracker, PrefersTheMapWithMoreEvidence) {
  const std::vector<Vec2> world = field(2);
  // A dummy map that lacks a fifth of the poles the robot sees, and the true map.
  std::vector<Vec2> dummy;
  for (std::size_t i = 0; i < world.size(); ++i) {
    if (i % 5 != 0) dummy.push_back(world[i]);
  }
  Rig run;
  run.maps.push_back(std::make_unique<RansacLocalizer>(dummy));
  run.maps.push_back(std::make_unique<RansacLocalizer>(world));
  run.tracker = std::make_unique<PoseTracker>(run.maps, TrackerDef{});
  Pose2 truth{{15, 20}, 0.3};
  int right = 0;
  for (int t = 0; t < 20; ++t) {
    const PoseTracker::Step s = run.step(world, truth, Pose2{}, 0.025);
    right += s.best_map == 1;
    truth = truth.compose({{1.5, 0}, 0.02});
  }
  EXPECT_GE(right, 19);
}

TEST(PoseTracker, ScanThroughAMapPoleIsAContradiction) {
  Scan scan;
  scan.resolution = deg2rad(1);
  scan.max_range = 10;
  scan.range.assign(360, 10.0f);
  scan.pole.assign(360, -1);
  scan.valid.assign(360, 1);
  // A pole 5 m ahead that the rays pass through, and one 5 m to the left that a ray hits.
  scan.range[90] = 4.9f;
  scan.pole[90] = 0;
  const std::vector<Vec2> map{{5, 0}, {0, 5}};
  EXPECT_EQ(contradictions(map, Pose2{}, scan), 1);
  // Dropped rays say nothing.
  scan.valid[0] = 0;
  EXPECT_EQ(contradictions(map, Pose2{}, scan), 0);
}

TEST(PoseTracker, TheDefRefusesBadValues) {
  for (auto edit : {+[](TrackerDef& d) { d.window_scans = 0; }, +[](TrackerDef& d) { d.min_inliers = 1; },
                    +[](TrackerDef& d) { d.min_score = 1.5; }, +[](TrackerDef& d) { d.evidence_steps = 0; },
                    +[](TrackerDef& d) { d.lost_after = 0; }}) {
    TrackerDef d;
    edit(d);
    EXPECT_THROW(d.validate(), InputError);
  }
}
