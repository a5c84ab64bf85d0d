#include "agent/episode.h"

#include <cmath>
#include <string>

#include "agent/perception.h"
#include "sim/odometry.h"

namespace amm {

Pose2 sample_start_pose(const World& world, const RangeFinder& orf, const EpisodeDef& def, Rng& rng) {
  if (world.pole_count() == 0) throw EpisodeError("the environment has no poles: no start pose can see one");
  const double range = orf.def().max_range;
  Scan scan;
  for (int attempt = 0; attempt < def.start_attempts; ++attempt) {
    const Vec2 pole = world.pole(static_cast<int>(rng.below(static_cast<std::uint64_t>(world.pole_count()))));
    const double r = range * std::sqrt(rng.uniform());
    const double a = rng.uniform(-M_PI, M_PI);
    const double heading = rng.uniform(-M_PI, M_PI);
    const Pose2 pose{{pole.x + r * std::cos(a), pole.y + r * std::sin(a)}, heading};
    if (!world.is_free(pose.p)) continue;
    orf.cast(world, pose, scan);
    for (int k = 0; k < scan.rays(); ++k) {
      if (scan.hit(k)) return pose;
    }
  }
  throw EpisodeError("no collision-free start pose that sees a pole in " + std::to_string(def.start_attempts) +
                     " attempts (episode.start_attempts)");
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

EpisodeTrace run_episode(const PoleMap& map, const EpisodeSetup& setup, Planner& planner, Rng& start_rng,
                         Rng& rng, EpisodeObserver* observer) {
  World world(map, WorldDef{setup.pole_radius, setup.robot.radius});
  const RangeFinder orf(setup.robot.orf);
  const ActionSet actions(setup.actions);
  const double range = setup.robot.orf.max_range;
  Perception perception(setup.perception);

  EpisodeTrace trace;
  trace.pole_count = world.pole_count();
  trace.steps.reserve(static_cast<std::size_t>(setup.episode.steps) + 1);

  Pose2 pose = sample_start_pose(world, orf, setup.episode, start_rng);
  world.set_robot(pose);
  Odometry odometry(setup.robot.odometry);
  std::vector<std::uint8_t> detected(map.size(), 0);
  int detected_count = 0;
  Scan scan;
  std::vector<std::uint8_t> executable(static_cast<std::size_t>(actions.size()));
  std::vector<int> near;
  std::vector<Vec2> near_detected;
  std::vector<Pose2> destinations(static_cast<std::size_t>(actions.size()));

  // Observe at the current pose; returns the newly detected poles.
  auto observe = [&]() {
    orf.cast(world, pose, scan);
    orf.corrupt(scan, rng);
    if (setup.perceive) perception.update(scan, odometry.estimate());
    const int fresh = detect(scan, detected);
    detected_count += fresh;
    return fresh;
  };
  // The executable actions from the current pose, in the current action frame.
  auto plan_context = [&](int t) {
    // The action frame: the ICS (or the robot's frame), known to the robot relative to
    // itself, so it is placed in the world through the true pose.
    Pose2 frame = pose;
    if (setup.perceive) {
      const Pose2& odo = odometry.estimate();
      frame.theta = wrap_angle(pose.theta + perception.frame().theta - odo.theta);
    }
    // Detected poles that could be within range of some destination.
    world.poles_near(pose.p, actions.reach() + range, near, /*sorted=*/false);
    near_detected.clear();
    for (const int id : near) {
      if (detected[static_cast<std::size_t>(id)]) near_detected.push_back(world.pole(id));
    }
    int count = 0;
    for (int a = 0; a < actions.size(); ++a) {
      const Pose2 dest = actions.destination(pose, frame, a);
      destinations[static_cast<std::size_t>(a)] = dest;
      bool sees = false;
      for (const Vec2& q : near_detected) {
        if ((q - dest.p).norm2() <= range * range) {
          sees = true;
          break;
        }
      }
      const bool ok = sees && world.is_free(dest.p);
      executable[static_cast<std::size_t>(a)] = ok;
      count += ok;
    }
    PlanContext ctx;
    ctx.step = t;
    ctx.executable = &executable;
    ctx.executable_count = count;
    ctx.code = perception.code();
    ctx.perception = setup.perceive ? &perception : nullptr;
    ctx.actions = &actions;
    ctx.world = &world;
    ctx.orf = &orf;
    ctx.destinations = &destinations;
    ctx.detected = &detected;
    return ctx;
  };

  const int first = observe();
  trace.steps.push_back({pose, odometry.estimate(), -1, first, detected_count, 0});
  if (observer) observer->on_step(0, world, scan, perception, trace.steps.back());

  planner.begin_episode();
  for (int t = 1; t <= setup.episode.steps; ++t) {
    const PlanContext ctx = plan_context(t);
    int chosen = -1;
    if (ctx.executable_count > 0) {
      chosen = planner.choose(ctx, rng);
      if (chosen < 0 || chosen >= actions.size() || !executable[static_cast<std::size_t>(chosen)]) {
        throw EpisodeError("planner '" + planner.name() + "' chose action " + std::to_string(chosen) +
                           ", which is not executable at step " + std::to_string(t));
      }
      const Pose2 dest = destinations[static_cast<std::size_t>(chosen)];
      odometry.move(pose, dest, rng);
      pose = dest;
      world.set_robot(pose);
    }
    const int reward = observe();
    if (chosen >= 0) planner.observe(chosen, reward);
    trace.steps.push_back({pose, odometry.estimate(), chosen, reward, detected_count, ctx.executable_count});
    if (observer) observer->on_step(t, world, scan, perception, trace.steps.back());
  }
  planner.end_episode();
  return trace;
}

}  // namespace amm
