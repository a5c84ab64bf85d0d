// What one test episode did, step by step, for figures and videos.
//
// Promise: a record holds, for steps 0..T, the true pose, the poles hit, the ray end
// points, the localization hypotheses on the a-priori map (as robot poses in the world
// frame, with scores), whether the step was localized, the local map's landmarks, and
// the episode's own step records (action, reward, detections so far: what the curves
// count). It is the same episode `amm run` tests (same streams), so a figure shows what
// the curves measured.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/episode_history.h"
#include "episode/episode.h"
#include "episode/planner.h"

namespace amm {

struct EpisodeRecord {
  std::string layout, method;
  int test_index = 0;
  EpisodeHistory history;               // poles of the test environment, then per step
  std::vector<std::uint8_t> localized;  // per step
  std::vector<EpisodeStep> steps;       // per step, as the episode ran it
  // Per step, the localizer's answer: the robot pose it reports (world frame) and the
  // candidate map it lies on (0: the a-priori map, k: the k-th dummy map, -1: none).
  std::vector<Pose2> estimates;
  std::vector<int> estimate_maps;
  // Per step, the local map's landmarks after that step's scan (the robot's own map,
  // EpisodeStep::local's frame), placed in the world by the episode's start pose as the
  // trace's frame_x.. columns are: where the robot believes its landmarks are.
  std::vector<std::vector<Vec2>> local_map;
  // Per step, what the planner weighed at the decision that led to it (Planner::explain;
  // empty at step 0, at a step with nothing executable and for a planner with nothing
  // to show), and the size of the action set.
  std::vector<std::vector<ActionScore>> scores;
  int actions = 0;
};

// Wraps a planner and records, at every decision, what it weighed (Planner::explain,
// asked before choose()), by step; otherwise it is the planner (same name, same
// choices: explain() changes nothing choose() returns).
class ExplainingPlanner final : public Planner {
 public:
  explicit ExplainingPlanner(Planner& inner) : inner_(inner) {}
  std::string name() const override { return inner_.name(); }
  void begin_episode() override { inner_.begin_episode(); }
  int choose(const PlanContext& ctx, Rng& rng) override {
    const std::size_t t = static_cast<std::size_t>(ctx.step);
    if (scores.size() <= t) scores.resize(t + 1);
    inner_.explain(ctx, scores[t]);
    return inner_.choose(ctx, rng);
  }
  void observe(int action, double reward) override { inner_.observe(action, reward); }
  void end_episode() override { inner_.end_episode(); }
  bool explain(const PlanContext& ctx, std::vector<ActionScore>& out) override { return inner_.explain(ctx, out); }

  std::vector<std::vector<ActionScore>> scores;  // by step

 private:
  Planner& inner_;
};

// The record as CSV, one row per step 0..T (`amm render --trace`):
// step,x,y,heading_deg,move_x,move_y,new_poles,detected,localized — the true pose (world
// frame; heading in degrees, (-180, 180]), the move that led to it (world frame; 0 at step
// 0), the step's reward (poles hit for the first time), the poles hit so far, and 1/0 for
// a localized step (empty when the record has no localization for the step); then
// est_x,est_y,est_heading_deg,est_map (the localizer's reported pose, world frame, and its
// candidate map: 0 the a-priori map, k the k-th dummy, -1 none: the pose columns empty)
// and frame_x,frame_y,frame_heading_deg (the robot's own pose estimate in its local-map
// frame, EpisodeStep::local, mapped to the world by the episode's start pose, so its drift
// can be read against x,y,heading_deg). From `steps`. Then action (the index of the
// action taken, -1 at step 0 and when the robot stayed) and, for every action a of the
// set, q_a and n_a: what the planner weighed for a at that decision (`scores`: NNQL's
// Q-value and neighbour count; a reference policy's score and count, docs/DESIGN.md
// "Reference policies"), empty when a was not executable or the planner shows nothing.
std::string episode_trace_csv(const EpisodeRecord& record);

}  // namespace amm
