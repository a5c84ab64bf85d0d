// One episode: start pose, then T steps of observe, plan, act.
//
// Promise: run_episode() is a pure function of (map, setup, planner state, rngs): the
// Box2D world is built at its start and freed at its end. Step 0 is the observation at
// the start pose; steps 1..T each plan, act (or stay, when no action is executable)
// and observe. The reward of a step is the number of poles detected for the first time.
// Executable: the destination is collision-free and an already detected pole lies
// within the ORF's range of it (ground truth; this is the simulator's rule).
#pragma once

#include <cstdint>
#include <vector>

#include "core/error.h"
#include "core/rng.h"
#include "episode/action_set.h"
#include "episode/planner.h"
#include "perception/perception.h"
#include "sim/pole_map.h"
#include "sim/range_finder.h"
#include "sim/robot.h"
#include "sim/world.h"

namespace amm {

struct EpisodeDef {
  int steps = 100;  // T
  // Tries to find a start pose that sees a pole before giving up with an error.
  int start_attempts = 10000;
  // Distinct poles the start scan must hit (the paper: 1, "at least one landmark in the
  // field of view"); more keeps episodes from starting beside an isolated pole
  // (docs/DESIGN.md, "Episodes").
  int start_min_poles = 1;
  void validate() const;  // steps at least 0, start_attempts and start_min_poles at least 1
};

// Everything an episode needs besides the map, the planner and the Rng. Three of its
// values are derived from others and filled in by make_episode_setup() alone: the
// sensor model's pole radius (perception.local_map.pole_radius = pole_radius), the
// ICS range (perception.ics.range = robot.orf.max_range) and the ICS mode (the
// method's); and the registration's odometry model (perception.local_map.odometry =
// robot.odometry). The defaults agree with each other.
struct EpisodeSetup {
  double pole_radius = 0.1;  // the layout's, every pole
  RobotDef robot;
  ActionSetDef actions;
  EpisodeDef episode;
  PerceptionDef perception;  // the agent's local map, ICS and descriptor
  // Run the perception pipeline every step (the ICS mode also sets the action frame:
  // mode none = the robot's frame). Off only for pure simulator measurements.
  bool perceive = true;

  WorldDef world() const { return {pole_radius, robot.radius}; }
  // Throws InputError when a derived value disagrees with its source (a setup edited
  // by hand) or the episode's own Def is bad; the other parts are checked by the
  // objects that consume them (World, RangeFinder, Odometry, ActionSet, Perception).
  void validate() const;
};

// The one place the derived values are filled in (see EpisodeSetup).
EpisodeSetup make_episode_setup(double pole_radius, const RobotDef& robot, const ActionSetDef& actions,
                                const EpisodeDef& episode, const PerceptionDef& perception, IcsMode mode);

struct EpisodeStep {
  Pose2 pose;          // true pose after the step
  Pose2 odometry;      // the robot's estimate, odometry frame
  int action = -1;     // -1 at step 0 and when the robot stayed
  int reward = 0;      // poles detected for the first time at this step (step 0: at the start)
  int detected = 0;    // poles detected so far
  int executable = 0;  // executable actions at this step's decision (0 at step 0)
  // The robot's own pose estimate in its local-map frame (the odometry pose, or the
  // registered one under local_map.registration = scan_to_map; the odometry pose when
  // the setup does not perceive).
  Pose2 local;
};

struct EpisodeTrace {
  int pole_count = 0;
  std::vector<EpisodeStep> steps;  // size T + 1
  double detected_pct(int t) const {
    return pole_count ? 100.0 * steps[static_cast<std::size_t>(t)].detected / pole_count : 0.0;
  }
};

// Sees every step as it happens (figures and videos hook in here).
class EpisodeObserver {
 public:
  virtual ~EpisodeObserver() = default;
  virtual void on_step(int t, const World& world, const Scan& scan, const Perception& perception,
                       const EpisodeStep& step) = 0;
};

// The reward the planner observes for a step, asked after the observer has seen the step
// (training with nnql.reward other than `detected`: experiment/training_reward.h). Without
// one, a step's reward is EpisodeStep::reward, the poles detected for the first time.
class StepReward {
 public:
  virtual ~StepReward() = default;
  virtual double reward(int t, const EpisodeStep& step) = 0;
};

struct EpisodeError : InputError {
  using InputError::InputError;
};

// A uniformly drawn start pose near a random pole (within the ORF range, random
// heading) that is collision-free and from which a scan hits at least one pole.
Pose2 sample_start_pose(const World& world, const RangeFinder& orf, const EpisodeDef& def, Rng& rng);

// The start pose is drawn from `start_rng` alone, so methods compared on the same
// environment and start stream start from the same pose; everything else (planner,
// noise) draws from `rng`.
// Each step goes to `observer` (when given) before the planner observes its reward.
EpisodeTrace run_episode(const PoleMap& map, const EpisodeSetup& setup, Planner& planner, Rng& start_rng, Rng& rng,
                         EpisodeObserver* observer = nullptr, StepReward* reward = nullptr);

}  // namespace amm
