// What one episode looked like, step by step, as plain data: what episode figures and
// videos draw (render/episode_figure.h) and what the runner records of a test episode
// (episode/episode_record.h), one type for both.
//
// Promise: plain values in the world frame, no ids beyond pole indices; every per-step
// vector is indexed by step 0..T (T = poses.size() - 1) and may be shorter than the
// episode (missing steps: nothing).
#pragma once

#include <vector>

#include "core/geometry.h"

namespace amm {

// A robot pose hypothesis in the world frame with its score in [0, 1]. (A localizer's
// PoseHypothesis is the local frame's origin in the map; the robot is
// H.pose.compose(odometry): experiment/step_localizer.cpp converts, in one place.)
struct ScoredPose {
  Pose2 pose;
  double score = 0;
};

struct EpisodeHistory {
  std::vector<Vec2> poles;   // the environment's poles (world frame); a pole's id is its index
  std::vector<Pose2> poses;  // true robot pose at steps 0..T (its size defines the episode)
  // Per step: ids of the poles hit by at least one ray at that step, ascending.
  std::vector<std::vector<int>> detected;
  // Per step: ray end points (world frame) in ray order (increasing angle).
  std::vector<std::vector<Vec2>> rays;
  // Per step: robot pose hypotheses on the a-priori map (any order).
  std::vector<std::vector<ScoredPose>> hypotheses;
  // Per step: the robot's own pose estimate (its local-map frame mapped to the world by
  // the start pose); under odometry drift it departs from `poses`.
  std::vector<Pose2> estimated;
  // The poles of the dummy maps (the candidate maps other than the a-priori one).
  std::vector<Vec2> dummy_poles;
};

}  // namespace amm
