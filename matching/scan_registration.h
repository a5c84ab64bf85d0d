// Scan-to-map registration: the pose of a scan in a map frame from its pole estimates,
// the map's landmarks and a predicted pose with its uncertainty (docs/LOCALIZATION.md,
// "Registered local map"). The local map registers each new scan with it, and the drift
// localizer (matching/pose_tracker.h) carries a track through it.
//
// Promise: register_scan_to_map() is a pure, deterministic function of its inputs (no
// Rng). The prediction is a prior with independent errors: position std sigma_t per axis,
// heading std sigma_r (the odometry noise model of one move). A parameter whose std is 0
// is exact and never changes; with both 0 the result is the prediction itself, bit for
// bit. Otherwise:
//   1. association: estimate i (robot frame p_i) may match landmark j when L_j lies within
//      kGateSigmas standard deviations of the predicted image of p_i (the prediction's
//      position and heading errors propagated to p_i, plus the estimate's own sigma_m);
//   2. consensus: hypotheses are the prediction, each single correspondence (the
//      translation, or the heading for a pure turn, that makes it exact) and, unless one
//      of those already explains kEnoughFraction of the estimates, each pair of
//      correspondences whose lengths agree within kGateSigmas * sigma_m (the rigid motion
//      that maps the pair; at most kMaxPairHypotheses, in the order of the estimates); a hypothesis outside kGateSigmas
//      of the prior (Mahalanobis) is dropped; each is scored by the estimates with a landmark within kInlierSigmas *
//      sigma_m of their image; the best has the most inliers, then the smallest
//      Mahalanobis distance from the prediction, then the order tried;
//   3. refinement: Gauss-Newton on the best hypothesis's inliers (nearest landmark within
//      the inlier radius), with the prior as a quadratic term, kRefineIterations passes.
// With no inlier the prediction is returned.
#pragma once

#include <vector>

#include "core/geometry.h"

namespace amm {

inline constexpr double kGateSigmas = 4.0;
inline constexpr double kInlierSigmas = 3.0;
inline constexpr int kRefineIterations = 3;
inline constexpr int kMaxPairHypotheses = 512;  // pairs of correspondences tried at most
inline constexpr double kEnoughFraction = 0.8;  // pairs are skipped when a single already explains this

struct ScanRegistration {
  Pose2 pose;       // the scan's pose in the map frame
  int inliers = 0;  // estimates matched to a landmark at `pose`
  int tried = 0;    // hypotheses scored
};

// `estimates`: the scan's pole estimates in the robot frame; `landmarks`: the map's
// landmarks (map frame) that can matter (callers pass those near the prediction; more is
// only slower). sigma_m > 0; sigma_t, sigma_r >= 0.
ScanRegistration register_scan_to_map(const std::vector<Vec2>& estimates, const std::vector<Vec2>& landmarks,
                                      const Pose2& predicted, double sigma_t, double sigma_r, double sigma_m);

}  // namespace amm
