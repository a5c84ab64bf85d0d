// What one test episode did, step by step, for figures and videos.
//
// Promise: a record holds, for steps 0..T, the true pose, the poles hit, the ray end
// points, the localization hypotheses on the a-priori map (as robot poses in the world
// frame, with scores), whether the step was localized, and the episode's own step
// records (action, reward, detections so far: what the curves count). It is the same episode
// `amm run` tests (same streams), so a figure shows what the curves measured.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "episode/episode.h"
#include "core/episode_history.h"

namespace amm {

struct EpisodeRecord {
  std::string layout, method;
  int test_index = 0;
  EpisodeHistory history;               // poles of the test environment, then per step
  std::vector<std::uint8_t> localized;  // per step
  std::vector<EpisodeStep> steps;       // per step, as the episode ran it
};

// The record as CSV, one row per step 0..T (`amm render --trace`):
// step,x,y,heading_deg,move_x,move_y,new_poles,detected,localized — the true pose (world
// frame; heading in degrees, (-180, 180]), the move that led to it (world frame; 0 at step
// 0), the step's reward (poles hit for the first time), the poles hit so far, and 1/0 for
// a localized step (empty when the record has no localization for the step). From `steps`.
std::string episode_trace_csv(const EpisodeRecord& record);

}  // namespace amm
