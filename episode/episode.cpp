#include "episode/episode.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/def_check.h"
#include "episode/episode_runner.h"
#include "episode/executability.h"
#include "perception/perception.h"
#include "sim/odometry.h"

namespace amm {

Pose2 sample_start_pose(const World& world, const RangeFinder& orf, const EpisodeDef& def, Rng& rng) {
  if (world.pole_count() == 0) throw EpisodeError("the environment has no poles: no start pose can see one");
  const double range = orf.def().max_range;
  Scan scan;
  std::vector<std::int32_t> seen;  // distinct poles of the candidate's scan
  for (int attempt = 0; attempt < def.start_attempts; ++attempt) {
    const Vec2 pole = world.pole(static_cast<int>(rng.below(static_cast<std::uint64_t>(world.pole_count()))));
    const double r = range * std::sqrt(rng.uniform());
    const double a = rng.uniform(-M_PI, M_PI);
    const double heading = rng.uniform(-M_PI, M_PI);
    const Pose2 pose{{pole.x + r * std::cos(a), pole.y + r * std::sin(a)}, heading};
    if (!world.is_free(pose.p)) continue;
    orf.cast(world, pose, scan);
    seen.clear();
    for (int k = 0; k < scan.rays(); ++k) {
      if (!scan.hit(k)) continue;
      const std::int32_t id = scan.pole[static_cast<std::size_t>(k)];
      if (std::find(seen.begin(), seen.end(), id) == seen.end()) seen.push_back(id);
      if (static_cast<int>(seen.size()) >= def.start_min_poles) return pose;
    }
  }
  if (def.start_min_poles == 1)
    throw EpisodeError("no collision-free start pose that sees a pole in " + std::to_string(def.start_attempts) +
                       " attempts (episode.start_attempts)");
  throw EpisodeError("no collision-free start pose that sees " + std::to_string(def.start_min_poles) + " poles in " +
                     std::to_string(def.start_attempts) +
                     " attempts (episode.start_attempts, episode.start_min_poles)");
}

namespace {

// Marks newly detected poles; returns how many were new.
int detect(const Scan& scan, std::vector<std::uint8_t>& detected) {
  int fresh = 0;
  for (const std::int32_t id : scan.pole) {
    if (id >= 0 && !detected[static_cast<std::size_t>(id)]) {
      detected[static_cast<std::size_t>(id)] = 1;
      ++fresh;
    }
  }
  return fresh;
}

}  // namespace

void EpisodeDef::validate() const {
  check_at_least(steps, 0, "episode.steps");
  check_at_least(start_attempts, 1, "episode.start_attempts");
  check_at_least(start_min_poles, 1, "episode.start_min_poles");
}

void EpisodeSetup::validate() const {
  episode.validate();
  if (perception.local_map.pole_radius != pole_radius)
    fail_def("perception.local_map.pole_radius", "must equal the setup's pole_radius (use make_episode_setup)");
  if (perception.ics.range != robot.orf.max_range)
    fail_def("perception.ics.range", "must equal robot.orf.max_range (use make_episode_setup)");
  if (perception.local_map.odometry.translation_noise != robot.odometry.translation_noise ||
      perception.local_map.odometry.rotation_noise_deg != robot.odometry.rotation_noise_deg)
    fail_def("perception.local_map.odometry", "must equal robot.odometry (use make_episode_setup)");
}

EpisodeSetup make_episode_setup(double pole_radius, const RobotDef& robot, const ActionSetDef& actions,
                                const EpisodeDef& episode, const PerceptionDef& perception, IcsMode mode) {
  EpisodeSetup setup;
  setup.pole_radius = pole_radius;
  setup.robot = robot;
  setup.actions = actions;
  setup.episode = episode;
  setup.perception = perception;
  setup.perception.local_map.pole_radius = pole_radius;  // the sensor model knows the poles
  setup.perception.ics.range = robot.orf.max_range;      // landmarks within the ORF range
  setup.perception.local_map.odometry = robot.odometry;  // the registration's prior
  setup.perception.ics.mode = mode;                      // the method's (also its action frame)
  return setup;
}

// The stepping episode (episode/episode_runner.h). run_episode() below is a loop over it.

Episode::Episode(const PoleMap& map, const EpisodeSetup& setup, Rng& rng)
    : setup_(validated(setup)),
      rng_(rng),
      world_(map, setup.world()),
      orf_(setup.robot.orf),
      actions_(setup.actions),
      range_(setup.robot.orf.max_range),
      perception_(setup.perception),
      odometry_(setup.robot.odometry),
      executable_(static_cast<std::size_t>(actions_.size())),
      destinations_(static_cast<std::size_t>(actions_.size())) {}

const EpisodeStep& Episode::reset(Rng& start_rng) {
  trace_ = EpisodeTrace{};
  trace_.pole_count = world_.pole_count();
  trace_.steps.reserve(static_cast<std::size_t>(setup_.episode.steps) + 1);
  perception_.clear();
  ctx_step_ = -1;

  pose_ = sample_start_pose(world_, orf_, setup_.episode, start_rng);
  world_.set_robot(pose_);
  odometry_.reset();
  detected_.assign(world_.map().size(), 0);
  detected_count_ = 0;

  const int first = observe();
  trace_.steps.push_back({pose_, odometry_.estimate(), -1, first, detected_count_, 0, own_pose()});
  return trace_.steps.back();
}

Pose2 Episode::own_pose() const { return setup_.perceive ? perception_.robot() : odometry_.estimate(); }

// Observe at the current pose; returns the newly detected poles.
int Episode::observe() {
  orf_.cast(world_, pose_, scan_);
  orf_.corrupt(scan_, rng_);
  if (setup_.perceive) perception_.update(scan_, odometry_.estimate());
  const int fresh = detect(scan_, detected_);
  detected_count_ += fresh;
  return fresh;
}

// The executable actions from the current pose, in the current action frame.
PlanContext Episode::plan_context(int t) {
  // The action frame: the ICS (or the robot's frame), known to the robot relative to
  // itself, so it is placed in the world through the true pose.
  Pose2 frame = pose_;
  if (setup_.perceive) {
    const Pose2& own = perception_.robot();  // the robot's own pose in its local-map frame
    frame.theta = wrap_angle(pose_.theta + perception_.frame().theta - own.theta);
  }
  const int count =
      mark_executable(world_, actions_, range_, pose_, frame, detected_, executable_, destinations_, scratch_);
  PlanContext ctx;
  ctx.step = t;
  ctx.executable = &executable_;
  ctx.executable_count = count;
  ctx.code = perception_.code();
  ctx.perception = setup_.perceive ? &perception_ : nullptr;
  ctx.actions = &actions_;
  ctx.world = &world_;
  ctx.orf = &orf_;
  ctx.destinations = &destinations_;
  ctx.detected = &detected_;
  ctx.pose = pose_;
  ctx.frame = frame;
  return ctx;
}

const PlanContext& Episode::context() {
  if (!started()) throw EpisodeError("episode: context() before reset()");
  const int next = t() + 1;
  if (ctx_step_ != next) {
    ctx_ = plan_context(next);
    ctx_step_ = next;
  }
  return ctx_;
}

const EpisodeStep& Episode::step(int action) {
  if (!started()) throw EpisodeError("episode: step() before reset()");
  const PlanContext& ctx = context();
  const int t = ctx.step;
  const bool valid = ctx.executable_count > 0
                         ? action >= 0 && action < actions_.size() && executable_[static_cast<std::size_t>(action)]
                         : action == -1;
  if (!valid) {
    throw EpisodeError("action " + std::to_string(action) + " is not executable at step " + std::to_string(t) +
                       (ctx.executable_count > 0 ? "" : " (no action is: the robot can only stay, action -1)"));
  }
  return advance(action, ctx.executable_count);
}

const EpisodeStep& Episode::stay() {
  if (!started()) throw EpisodeError("episode: stay() before reset()");
  return advance(-1, context().executable_count);
}

const EpisodeStep& Episode::advance(int action, int executable_count) {
  if (action >= 0) {
    const Pose2 dest = destinations_[static_cast<std::size_t>(action)];
    odometry_.move(pose_, dest, rng_);
    pose_ = dest;
    world_.set_robot(pose_);
  }
  const int reward = observe();
  trace_.steps.push_back({pose_, odometry_.estimate(), action, reward, detected_count_, executable_count, own_pose()});
  ctx_step_ = -1;
  return trace_.steps.back();
}

EpisodeTrace run_episode(const PoleMap& map, const EpisodeSetup& setup, Planner& planner, Rng& start_rng, Rng& rng,
                         EpisodeObserver* observer, StepReward* reward) {
  Episode episode(map, setup, rng);
  episode.reset(start_rng);
  if (observer) observer->on_step(0, episode.world(), episode.scan(), episode.perception(), episode.last());

  planner.begin_episode();
  for (int t = 1; t <= setup.episode.steps; ++t) {
    const PlanContext& ctx = episode.context();
    int chosen = -1;
    if (ctx.executable_count > 0) {
      chosen = planner.choose(ctx, rng);
      if (chosen < 0 || chosen >= episode.actions().size() || !(*ctx.executable)[static_cast<std::size_t>(chosen)]) {
        throw EpisodeError("planner '" + planner.name() + "' chose action " + std::to_string(chosen) +
                           ", which is not executable at step " + std::to_string(t));
      }
    }
    const EpisodeStep& step = episode.step(chosen);
    if (observer) observer->on_step(t, episode.world(), episode.scan(), episode.perception(), step);
    if (chosen >= 0) planner.observe(chosen, reward ? reward->reward(t, step) : step.reward);
  }
  planner.end_episode();
  return episode.trace();
}

}  // namespace amm
