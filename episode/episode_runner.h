// One episode driven step by step (docs/DESIGN.md, "Episodes"; docs/PYTHON.md).
//
// Promise: Episode is run_episode() taken apart. reset(start_rng) draws the start pose
// and observes step 0; context() marks the actions executable from the current pose
// (and their destinations) for the next step; step(action) moves (or stays, action -1,
// allowed only when nothing is executable) and observes. Driving it as
//
//   Episode e(map, setup, rng);  e.reset(start_rng);  planner.begin_episode();
//   for t in 1..T: ctx = e.context(); a = ctx.executable_count ? planner.choose(ctx, rng) : -1;
//                  e.step(a); if (a >= 0) planner.observe(a, reward);
//   planner.end_episode();
//
// draws the same numbers in the same order as run_episode(), which is exactly that
// loop, so both give the same trace bit for bit (tested). The Episode builds its Box2D
// world from `map` and keeps references to `map` and `rng`: both must outlive it.
#pragma once

#include <cstdint>
#include <vector>

#include "core/rng.h"
#include "episode/action_set.h"
#include "episode/episode.h"
#include "episode/executability.h"
#include "episode/planner.h"
#include "perception/perception.h"
#include "sim/odometry.h"
#include "sim/pole_map.h"
#include "sim/range_finder.h"
#include "sim/world.h"

namespace amm {

class Episode {
 public:
  // Noise (sensor, odometry) draws from `rng`; planners should draw from it too.
  Episode(const PoleMap& map, const EpisodeSetup& setup, Rng& rng);
  Episode(const Episode&) = delete;
  Episode& operator=(const Episode&) = delete;

  // Draws the start pose from `start_rng` alone and observes step 0. Starts over when
  // called again. Throws EpisodeError when no start pose is found.
  const EpisodeStep& reset(Rng& start_rng);
  // The decision of step t() + 1: executable flags and destinations from the current
  // pose (computed once per step; no randomness). Valid until the next step().
  const PlanContext& context();
  // Step t() + 1: `action` must be executable, or -1 when no action is (the robot
  // stays). Throws EpisodeError otherwise, or when called before reset().
  const EpisodeStep& step(int action);
  // Step t() + 1 without moving, whatever is executable: the robot stays and observes
  // again (the Python environment's no-op step for a non-executable action,
  // docs/PYTHON.md). The trace records action -1.
  const EpisodeStep& stay();

  int t() const { return static_cast<int>(trace_.steps.size()) - 1; }  // steps taken (-1 before reset)
  bool started() const { return !trace_.steps.empty(); }
  const EpisodeTrace& trace() const { return trace_; }
  const EpisodeStep& last() const { return trace_.steps.back(); }

  const World& world() const { return world_; }
  const ActionSet& actions() const { return actions_; }
  const RangeFinder& range_finder() const { return orf_; }
  const Scan& scan() const { return scan_; }  // the latest (corrupted) scan
  const Perception& perception() const { return perception_; }
  const EpisodeSetup& setup() const { return setup_; }
  const Pose2& pose() const { return pose_; }  // true pose
  const Pose2& odometry() const { return odometry_.estimate(); }
  const std::vector<std::uint8_t>& detected() const { return detected_; }  // per pole, 0/1
  int detected_count() const { return detected_count_; }
  // Destination of each action (world frame), as of the latest context().
  const std::vector<Pose2>& destinations() const { return destinations_; }

 private:
  int observe();
  PlanContext plan_context(int t);
  Pose2 own_pose() const;  // EpisodeStep::local
  const EpisodeStep& advance(int action, int executable_count);

  EpisodeSetup setup_;
  Rng& rng_;
  World world_;
  RangeFinder orf_;
  ActionSet actions_;
  double range_;
  Perception perception_;
  Odometry odometry_;

  EpisodeTrace trace_;
  Pose2 pose_;
  std::vector<std::uint8_t> detected_;
  int detected_count_ = 0;
  Scan scan_;
  std::vector<std::uint8_t> executable_;
  ExecutabilityScratch scratch_;
  std::vector<Pose2> destinations_;
  PlanContext ctx_;
  int ctx_step_ = -1;  // the step ctx_ was computed for
};

}  // namespace amm
