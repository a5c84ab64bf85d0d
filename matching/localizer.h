// Global self-localization of a local landmark map against an a-priori map.
//
// Promise: a Localizer is built once per a-priori map and then answers any number of
// localize() calls; localize() is const and safe to call from several threads at once.
// A hypothesis (x, y, theta) is the pose of the local frame's origin in the map frame:
//   map_point = R(theta) * local_point + (x, y),   i.e. pose.apply(local_point).
// So the robot's pose in the map frame is hypothesis.pose.compose(odometry_pose).
// Results are ranked best first and pairwise distinct; the score is the fraction of
// local landmarks that have a map landmark within the inlier radius. Fewer than two
// local landmarks give an empty result (no rotation can be determined from one point).
// Every random draw comes from the caller's Rng: the same map, input and Rng state give
// the same hypotheses, bit for bit.
#pragma once

#include <vector>

#include "core/error.h"
#include "core/geometry.h"
#include "core/rng.h"

namespace amm {

struct PoseHypothesis {
  Pose2 pose;        // the local frame's origin in the map frame (theta in (-pi, pi])
  double score = 0;  // inliers / local landmarks, in [0, 1]
  int inliers = 0;   // local landmarks with a map landmark within the inlier radius
  double rms = 0;    // RMS distance (m) of those inliers to their nearest map landmark
};

// Bad maps, bad parameters or bad local input (non-finite coordinates, bad CSV
// arguments); messages say what was wrong.
struct LocalizeError : InputError {
  using InputError::InputError;
};

class Localizer {
 public:
  virtual ~Localizer() = default;
  // Ranked hypotheses, best first (higher score; equal scores: lower rms).
  virtual std::vector<PoseHypothesis> localize(const std::vector<Vec2>& local, Rng& rng) const = 0;
};

}  // namespace amm
