// Localization for a drifting robot: a global search until a hypothesis is confirmed,
// then a track of the robot's pose per candidate map, carried through each motion
// increment and corrected against that map near the prediction, with evidence
// accumulated over steps (docs/LOCALIZATION.md, "Drift localizer").
//
// Promise: a PoseTracker is built once per episode over the candidate maps (index 0: the
// a-priori map) and fed, at every step, a TrackerInput: the local landmarks the latest
// scans supported (the window, local-map frame), the latest scan's own pole estimates
// (robot frame), the robot's pose in the local-map frame and the odometry noise model
// that bounds the motion since the previous step (position std translation_noise x the
// distance moved, heading std rotation_noise_deg). A map is either searching or tracking:
//   - searching: the window is matched against the whole map (the 2-point RANSAC of
//     matching/ransac_localizer.h); a best hypothesis with at least min_inliers inliers
//     and score min_score (of the window) confirms it, and the map starts tracking the
//     robot pose that hypothesis implies;
//   - tracking: the robot pose in the map is carried through the motion increment (the
//     prediction) and the scan's estimates are registered against the map near it
//     (matching/scan_registration.h: gated association, consensus, least squares with the
//     prediction as a prior; the estimates' sigma is the map's inlier radius / 3; when
//     that is not confirmed, once more with kRetryScale times the motion's sigmas). A
//     registration with min_inliers inliers and score min_score (of the scan) is
//     confirmed and replaces the pose; otherwise the prediction is kept and the step is a
//     miss, unless the scan had fewer than min_inliers estimates (no evidence either
//     way). lost_after consecutive misses drop the track (a loss): the map searches again
//     in the same step.
// A map's evidence is, over the last evidence_steps steps, its confirmed inliers minus its
// contradictions: map landmarks the scan's free space says are not there (within the
// range, every one of the three rays nearest its bearing valid and reaching kClearance
// beyond it), at the tracked pose (0 for a step without a confirmed match). The step's answer is the tracking map of
// most evidence, then most inliers now, then lower RMS; an exact tie between maps is ambiguous (no answer). Every
// random draw comes from the caller's Rng, so a step is a pure function of (maps, input
// history, Rng state). The prediction's sigmas are at least kTrackSigmaFloor and
// kTrackAngleFloorDeg, so with an exact motion too the map keeps correcting a track.
#pragma once

#include <deque>
#include <memory>
#include <vector>

#include "core/def_check.h"
#include "core/rng.h"
#include "matching/ransac_localizer.h"
#include "sim/odometry.h"
#include "sim/range_finder.h"

namespace amm {

// A ray counts as passing a map landmark when it reaches this far (m) beyond it.
inline constexpr double kClearance = 0.5;
// A track whose registration within the motion's gate is not confirmed tries once more
// with the motion's sigmas this many times larger.
inline constexpr double kRetryScale = 3.0;
// The least uncertainty a track's prediction has (m, degrees), whatever the motion's: a
// confirmed pose is itself only as good as its match, so an exact motion still lets the
// map correct the track.
inline constexpr double kTrackSigmaFloor = 0.1;
inline constexpr double kTrackAngleFloorDeg = 0.5;

// Map landmarks that the scan taken at `pose` (map frame) sees through: see PoseTracker.
int contradictions(const std::vector<Vec2>& map, const Pose2& pose, const Scan& scan);

struct TrackerDef {
  int window_scans = 5;      // local landmarks supported by one of the last this many scans are searched
  int min_inliers = 3;       // a confirmed hypothesis has at least this many inliers
  double min_score = 0.5;    // and at least this fraction of the landmarks it matched
  int evidence_steps = 100;  // steps of confirmed inliers a map's evidence sums
  int lost_after = 3;        // consecutive misses that drop a track
  // Throws InputError unless window_scans >= 1, min_inliers >= 2, min_score in [0, 1],
  // evidence_steps >= 1 and lost_after >= 1.
  void validate() const;
};

struct TrackerInput {
  const std::vector<Vec2>* window = nullptr;  // local-map frame
  const std::vector<Vec2>* scan = nullptr;    // robot frame
  const Scan* rays = nullptr;                 // the scan itself (its free space), or null
  Pose2 robot;                                // the robot's pose in the local-map frame
  OdometryDef noise;                          // the motion's noise model (default: exact)
};

class PoseTracker {
 public:
  struct MapState {
    bool tracking = false;
    Pose2 pose;                 // the robot's pose in the map
    PoseHypothesis hypothesis;  // the latest confirmed match (pose: the local-map frame in the map)
    int misses = 0;             // consecutive misses
    std::deque<int> recent;     // confirmed inliers of the last evidence_steps steps
    int evidence = 0;           // their sum
  };
  struct Step {
    int best_map = -1;          // the answer's map; -1: none (no map tracking, or a tie)
    bool tied = false;          // the best two maps tie exactly
    Pose2 pose;                 // the answer: the robot's pose in that map
    PoseHypothesis best;        // its latest confirmed match
    int searched = 0;           // maps searched globally this step
    int losses = 0;             // tracks dropped this step
    std::uint64_t lookups = 0;  // landmark lookups of this step's searches
  };

  // `maps` must outlive the tracker.
  PoseTracker(const std::vector<std::unique_ptr<RansacLocalizer>>& maps, const TrackerDef& def);
  void reset();
  Step step(const TrackerInput& in, Rng& rng);
  const std::vector<MapState>& states() const { return states_; }

 private:
  bool confirmed(const PoseHypothesis& h) const;
  void record(MapState& s, int inliers) const;
  // Carries map m's track through the motion to `in.robot`; false when it was lost.
  bool follow(std::size_t m, const TrackerInput& in);

  const std::vector<std::unique_ptr<RansacLocalizer>>& maps_;
  TrackerDef def_;
  std::vector<MapState> states_;
  Pose2 last_robot_;
  bool started_ = false;
};

}  // namespace amm
