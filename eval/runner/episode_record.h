// What one test episode did, step by step, for figures and videos.
//
// Promise: a record holds, for steps 0..T, the true pose, the poles hit, the ray end
// points, the localization hypotheses on the a-priori map (as robot poses in the world
// frame, with scores) and whether the step was localized. It is the same episode
// `amm run` tests (same streams), so a figure shows what the curves measured.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/pole_map.h"

namespace amm {

struct RecordedHypothesis {
  Pose2 pose;  // the robot's pose under the hypothesis, world frame
  double score = 0;
};

struct EpisodeRecord {
  std::string layout, method;
  int test_index = 0;
  PoleMap map;                                            // the test environment
  std::vector<Pose2> poses;                               // true poses, steps 0..T
  std::vector<std::vector<int>> detected;                 // per step: poles hit
  std::vector<std::vector<Vec2>> rays;                    // per step: ray end points
  std::vector<std::vector<RecordedHypothesis>> hypotheses;  // per step, a-priori map
  std::vector<std::uint8_t> localized;                    // per step
};

}  // namespace amm
