#include "tools/bench.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "agent/episode.h"
#include "agent/training.h"
#include "sim/environment.h"
#include "sim/layout.h"
#include "sim/range_finder.h"
#include "sim/world.h"

namespace amm {

namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

struct NamedLayout {
  std::string name;
  LayoutDef def;
};

std::vector<NamedLayout> bench_layouts(const BenchOptions& o) {
  std::vector<NamedLayout> out;
  for (LayoutType t : {LayoutType::Circular, LayoutType::Road, LayoutType::Rectangular}) {
    LayoutDef d;
    d.type = t;
    d.name = layout_type_name(t);
    out.push_back({d.name, d});
  }
  if (!o.pole_csv.empty()) {
    LayoutDef d;
    d.type = LayoutType::File;
    d.name = "file:" + std::filesystem::path(o.pole_csv).filename().string();
    d.file = o.pole_csv;
    out.push_back({d.name, d});
  }
  return out;
}

// A volatile sink so the compiler keeps the measured work.
volatile float g_sink = 0;

}  // namespace

int run_bench(const BenchOptions& o) {
  const RobotDef robot;
  const DomainShiftDef shift;
  const RangeFinder orf(robot.orf);
  std::printf("# amm bench: ORF %d rays x %.1f deg, %.1f m; %d scans per layout; one thread\n\n", robot.orf.rays,
              robot.orf.resolution_deg, robot.orf.max_range, o.scans);
  std::printf("| layout | poles | per-ray b2World::RayCast (us/scan) | production cast (us/scan) | speed-up | rays differing |\n");
  std::printf("|---|---:|---:|---:|---:|---:|\n");
  for (const NamedLayout& nl : bench_layouts(o)) {
    Rng rng(7);
    const EnvironmentSet envs(make_prototype(nl.def, rng), shift, 7, robot.orf.max_range);
    const Environment env = envs.train(0);
    World world(env.map, WorldDef{nl.def.pole_radius, robot.radius});
    std::vector<Pose2> poses;
    EpisodeDef ed;
    for (int i = 0; i < o.scans; ++i) poses.push_back(sample_start_pose(world, orf, ed, rng));
    // Timed as an episode uses it: one Scan reused (no allocation in the loop).
    Scan scan;
    auto t0 = Clock::now();
    for (const Pose2& p : poses) {
      orf.cast_per_ray(world, p, scan);
      g_sink = g_sink + scan.range[0];
    }
    const double t_slow = seconds(t0);
    t0 = Clock::now();
    for (const Pose2& p : poses) {
      orf.cast(world, p, scan);
      g_sink = g_sink + scan.range[0];
    }
    const double t_fast = seconds(t0);

    long differ = 0, total = 0;
    Scan fast, slow;
    for (const Pose2& p : poses) {
      orf.cast(world, p, fast);
      orf.cast_per_ray(world, p, slow);
      for (int k = 0; k < fast.rays(); ++k) {
        ++total;
        differ += fast.pole[static_cast<std::size_t>(k)] != slow.pole[static_cast<std::size_t>(k)];
      }
    }
    const double us_slow = 1e6 * t_slow / o.scans, us_fast = 1e6 * t_fast / o.scans;
    std::printf("| %s | %zu | %.2f | %.2f | %.1fx | %ld / %ld |\n", nl.name.c_str(), env.map.size(), us_slow,
                us_fast, us_slow / us_fast, differ, total);
  }

  std::printf("\n| layout | random-policy episodes | steps/s, simulator only | steps/s, with perception (local map, ICS, LMD) | ms per world build |\n");
  std::printf("|---|---:|---:|---:|---:|\n");
  for (const NamedLayout& nl : bench_layouts(o)) {
    Rng rng(11);
    const EnvironmentSet envs(make_prototype(nl.def, rng), shift, 11, robot.orf.max_range);
    std::vector<Environment> train;
    for (int k = 0; k < 16; ++k) train.push_back(envs.train(k));
    auto steps_per_second = [&](bool perceive) {
      EpisodeSetup setup;
      setup.pole_radius = nl.def.pole_radius;
      setup.perception.local_map.pole_radius = nl.def.pole_radius;
      setup.perceive = perceive;
      RandomPlanner planner;
      const auto t0 = Clock::now();
      long steps = 0;
      for (int e = 0; e < o.episodes; ++e) {
        Rng start = Rng::stream(11, "bench-start", static_cast<std::uint64_t>(e));
        Rng act = Rng::stream(11, "bench-episode", static_cast<std::uint64_t>(e));
        const EpisodeTrace tr = run_episode(train[static_cast<std::size_t>(e) % train.size()].map, setup, planner,
                                            start, act);
        steps += static_cast<long>(tr.steps.size()) - 1;
      }
      return static_cast<double>(steps) / seconds(t0);
    };
    const double sim_only = steps_per_second(false);
    const double with_perception = steps_per_second(true);
    auto t0 = Clock::now();
    for (int e = 0; e < 20; ++e) {
      World w(train[static_cast<std::size_t>(e) % train.size()].map, WorldDef{});
      g_sink = g_sink + static_cast<float>(w.pole_count());
    }
    const double t_build = seconds(t0) / 20;
    std::printf("| %s | %d | %.0f | %.0f | %.3f |\n", nl.name.c_str(), o.episodes, sim_only, with_perception,
                1e3 * t_build);
  }

  std::printf("\n| layout | training environments | poles (mean) | memory (MB) | generation (s) |\n");
  std::printf("|---|---:|---:|---:|---:|\n");
  for (const NamedLayout& nl : bench_layouts(o)) {
    Rng rng(13);
    const EnvironmentSet envs(make_prototype(nl.def, rng), shift, 13, robot.orf.max_range);
    auto t0 = Clock::now();
    std::vector<Environment> train;
    train.reserve(static_cast<std::size_t>(shift.train_environments));
    std::size_t bytes = 0, poles = 0;
    for (int k = 0; k < shift.train_environments; ++k) {
      train.push_back(envs.train(k));
      bytes += train.back().map.bytes();
      poles += train.back().map.size();
    }
    const double t_gen = seconds(t0);
    std::printf("| %s | %d | %.0f | %.1f | %.2f |\n", nl.name.c_str(), shift.train_environments,
                static_cast<double>(poles) / shift.train_environments, bytes / 1e6, t_gen);
  }
  std::printf("\n| layout | ICS mode | descriptors (one random episode per environment, every step) | distinct codes | distinct / descriptors |\n");
  std::printf("|---|---|---:|---:|---:|\n");
  for (const NamedLayout& nl : bench_layouts(o)) {
    Rng rng(17);
    DomainShiftDef few = shift;
    few.train_environments = std::max(1, std::min(o.episodes, shift.train_environments));
    const EnvironmentSet envs(make_prototype(nl.def, rng), few, 17, robot.orf.max_range);
    for (IcsMode mode : {IcsMode::None, IcsMode::Axis, IcsMode::AxisOrigin}) {
      EpisodeSetup setup;
      setup.pole_radius = nl.def.pole_radius;
      setup.perception.local_map.pole_radius = nl.def.pole_radius;
      setup.perception.ics.mode = mode;
      std::vector<std::uint64_t> codes = collect_descriptors(envs, setup, 17, 0);
      const std::size_t total = codes.size();
      std::sort(codes.begin(), codes.end());
      const std::size_t distinct = static_cast<std::size_t>(std::unique(codes.begin(), codes.end()) - codes.begin());
      std::printf("| %s | %s | %zu | %zu | %.3f |\n", nl.name.c_str(), ics_mode_name(mode), total, distinct,
                  static_cast<double>(distinct) / static_cast<double>(total));
    }
  }
  return 0;
}

}  // namespace amm
