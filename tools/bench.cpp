#include "tools/bench.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <memory>
#include <vector>

#include "agent/episode.h"
#include "agent/training.h"
#include "core/parallel.h"
#include "eval/runner/experiment.h"
#include "eval/runner/step_localizer.h"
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
  const Scenario defaults;  // the library's defaults for everything not measured here
  const RobotDef& robot = defaults.robot;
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
    World world(env.map, defaults.world_def(nl.def));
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
      EpisodeSetup setup = make_episode_setup(nl.def.pole_radius, robot, {}, {}, {}, IcsDef{}.mode);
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
      const EpisodeSetup setup = make_episode_setup(nl.def.pole_radius, robot, {}, {}, {}, mode);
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

namespace {

// Both step localizers see every step of one episode; each is timed on its own, in
// alternating order (no cache advantage for either).
class TimedPair final : public EpisodeObserver {
 public:
  TimedPair(StepLocalizer& full, StepLocalizer& fast) : full_(full), fast_(fast) {}
  void on_step(int t, const World& world, const Scan& scan, const Perception& perception,
               const EpisodeStep& step) override {
    double us[2];
    for (int pass = 0; pass < 2; ++pass) {
      const bool fast_now = (pass == 0) == (t % 2 == 1);
      const auto t0 = Clock::now();
      (fast_now ? fast_ : full_).on_step(t, world, scan, perception, step);
      us[fast_now] = 1e6 * seconds(t0);
    }
    full_us.push_back(us[0]);
    fast_us.push_back(us[1]);
  }
  std::vector<double> full_us, fast_us;  // per step

 private:
  StepLocalizer& full_;
  StepLocalizer& fast_;
};

struct StepSample {
  int local = 0;
  double full_us = 0, fast_us = 0;  // per step (all candidate maps)
};

struct EpisodeTally {
  std::vector<StepSample> samples;
  long steps = 0, agree = 0, success_differs = 0, map_differs = 0, pose_differs = 0, full_missed = 0;
  long searched = 0, tracked = 0, localized_full = 0, localized_fast = 0;
  long decisions = 0, within_3cm = 0;  // success, map and tie alike; and pose within 3 cm too
  double max_pose_m = 0;               // largest pose difference where the decisions agree
  double build_ms = 0;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

EpisodeTally bench_episode(const Scenario& s, const LayoutDef& layout, const EnvironmentSet& envs,
                           std::uint64_t seed, int k) {
  EpisodeTally out;
  std::vector<std::unique_ptr<RansacLocalizer>> maps;
  for (const int id : candidate_maps(s, envs, seed, k)) {
    const Environment train = envs.train(id);
    const auto t0 = Clock::now();
    maps.push_back(std::make_unique<RansacLocalizer>(train.map, s.localization.ransac));
    out.build_ms += 1e3 * seconds(t0);
  }
  LocalizationDef full_def = s.localization, fast_def = s.localization;
  full_def.tracking = false;
  fast_def.tracking = true;
  std::vector<std::uint8_t> full_ok, fast_ok;
  const Rng stream = Rng::stream(seed, "localize/random", static_cast<std::uint64_t>(k));
  StepLocalizer full(maps, full_def, stream, full_ok, nullptr);
  StepLocalizer fast(maps, fast_def, stream, fast_ok, nullptr);
  TimedPair pair(full, fast);
  RandomPlanner planner;
  Rng start = Rng::stream(seed, "test-start", static_cast<std::uint64_t>(k));
  Rng rng = Rng::stream(seed, "test/random", static_cast<std::uint64_t>(k));
  run_episode(envs.test(k).map, method_setup(s, layout, "random"), planner, start, rng, &pair);
  for (std::size_t t = 0; t < full.outcomes().size(); ++t) {
    const StepOutcome& a = full.outcomes()[t];
    const StepOutcome& b = fast.outcomes()[t];
    ++out.steps;
    out.localized_full += a.localized;
    out.localized_fast += b.localized;
    out.searched += b.searched;
    out.tracked += static_cast<long>(maps.size()) - b.searched;
    out.samples.push_back({a.local, pair.full_us[t], pair.fast_us[t]});
    const bool same_map = a.best_map == b.best_map && a.tied == b.tied;
    const double pose_m = a.best_map < 0 ? 0.0 : (a.estimate.p - b.estimate.p).norm();
    const bool same_pose = pose_m < 0.01;
    if (a.localized == b.localized && same_map) {
      ++out.decisions;
      out.within_3cm += pose_m < 0.03;
      out.max_pose_m = std::max(out.max_pose_m, pose_m);
    }
    if (a.localized == b.localized && same_map && same_pose) {
      ++out.agree;
      continue;
    }
    out.success_differs += a.localized != b.localized;
    out.map_differs += !same_map;
    out.pose_differs += same_map && !same_pose;
    // The full search is RANSAC: where tracking holds a better hypothesis, it missed.
    out.full_missed += b.best_map >= 0 && (a.best_map < 0 || b.best.inliers > a.best.inliers ||
                                           (b.best.inliers == a.best.inliers && b.best.rms < a.best.rms));
  }
  return out;
}

}  // namespace

int run_localization_bench(const BenchOptions& o) {
  LayoutDef road;
  road.type = LayoutType::Road;
  road.name = "road";
  Scenario s;
  s.name = "bench";
  s.layouts = {road};
  s.episode.steps = 100;
  s.domain_shift.test_environments = std::max(o.episodes, o.noisy_episodes);
  s.localization.local_radius = 0;  // the whole local map
  std::printf("# amm bench --localization: road layout (defaults, %d training environments), random policy, %d steps, "
              "whole local map, %d dummy maps, %d thread(s)\n\n",
              s.domain_shift.train_environments, s.episode.steps, s.localization.dummy_maps, o.threads);
  std::printf("| odometry | episodes | step-localizations (maps) | full search (s) | tracking (s) | speed-up | "
              "maps searched by tracking | localized %% full / tracking | agreement (success, map, pose < 1 cm) | "
              "disagreements: success / map / pose, full search missed | success and map alike | "
              "and pose < 3 cm | largest pose difference (cm) |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  std::vector<StepSample> perfect;
  double build_ms = 0;
  long builds = 0;
  for (const bool noisy : {false, true}) {
    if (noisy && o.noisy_episodes <= 0) continue;
    Scenario sn = s;
    if (noisy) {
      sn.robot.odometry.translation_noise = 0.02;
      sn.robot.odometry.rotation_noise_deg = 0.5;
    }
    const int episodes = noisy ? o.noisy_episodes : o.episodes;
    const EnvironmentSet envs = make_environment_set(sn, road);
    const std::uint64_t seed = layout_seed(sn, road);
    std::vector<EpisodeTally> tallies(static_cast<std::size_t>(episodes));
    parallel_for(static_cast<std::size_t>(episodes), o.threads, [&](std::size_t k) {
      tallies[k] = bench_episode(sn, road, envs, seed, static_cast<int>(k));
    });
    EpisodeTally sum;
    double full_s = 0, fast_s = 0;
    for (EpisodeTally& t : tallies) {
      sum.steps += t.steps;
      sum.agree += t.agree;
      sum.success_differs += t.success_differs;
      sum.map_differs += t.map_differs;
      sum.pose_differs += t.pose_differs;
      sum.full_missed += t.full_missed;
      sum.decisions += t.decisions;
      sum.within_3cm += t.within_3cm;
      sum.max_pose_m = std::max(sum.max_pose_m, t.max_pose_m);
      sum.searched += t.searched;
      sum.tracked += t.tracked;
      sum.localized_full += t.localized_full;
      sum.localized_fast += t.localized_fast;
      for (const StepSample& x : t.samples) {
        full_s += 1e-6 * x.full_us;
        fast_s += 1e-6 * x.fast_us;
        if (!noisy) perfect.push_back(x);
      }
      build_ms += t.build_ms;
      builds += 1 + s.localization.dummy_maps;
    }
    const long maps = sum.searched + sum.tracked;
    std::printf("| %s | %d | %ld (%ld) | %.2f | %.2f | %.1fx | %ld / %ld (%.1f%%) | %.1f / %.1f | %ld / %ld (%.2f%%) | "
                "%ld / %ld / %ld, %ld | %.2f%% | %.2f%% | %.1f |\n",
                noisy ? "noisy (2% translation, 0.5 deg a move)" : "perfect", episodes, sum.steps, maps, full_s, fast_s,
                full_s / fast_s, sum.searched, maps, 100.0 * sum.searched / maps,
                100.0 * sum.localized_full / sum.steps, 100.0 * sum.localized_fast / sum.steps, sum.agree, sum.steps,
                100.0 * sum.agree / sum.steps, sum.success_differs, sum.map_differs, sum.pose_differs, sum.full_missed,
                100.0 * sum.decisions / sum.steps, 100.0 * sum.within_3cm / sum.steps, 100 * sum.max_pose_m);
    std::fflush(stdout);
  }
  std::printf("\nPer step-localization (one map: the step's time over its %d candidate maps), perfect odometry, by "
              "local-map size:\n\n",
              1 + s.localization.dummy_maps);
  std::printf("| local landmarks | steps | full search median (ms) | tracking median (ms) | full mean (ms) | "
              "tracking mean (ms) | speed-up (means) |\n|---|---:|---:|---:|---:|---:|---:|\n");
  const int edges[] = {0, 50, 100, 200, 300, 400, 1 << 30};
  const double per_map = 1.0 / (1 + s.localization.dummy_maps);
  for (int b = 0; b + 1 < static_cast<int>(std::size(edges)); ++b) {
    std::vector<double> f, t;
    double fs = 0, ts = 0;
    for (const StepSample& x : perfect) {
      if (x.local < edges[b] || x.local >= edges[b + 1]) continue;
      f.push_back(1e-3 * x.full_us * per_map);
      t.push_back(1e-3 * x.fast_us * per_map);
      fs += f.back();
      ts += t.back();
    }
    if (f.empty()) continue;
    const double n = static_cast<double>(f.size());
    char range[32];
    if (edges[b + 1] == 1 << 30) {
      std::snprintf(range, sizeof range, ">= %d", edges[b]);
    } else {
      std::snprintf(range, sizeof range, "%d-%d", edges[b], edges[b + 1] - 1);
    }
    std::printf("| %s | %zu | %.3f | %.3f | %.3f | %.3f | %.1fx |\n", range, f.size(), median(f), median(t), fs / n,
                ts / n, fs / ts);
  }
  std::printf("\nCandidate localizers (pair tables): %.1f ms per map, %ld maps built (%.2f s in all)\n",
              build_ms / static_cast<double>(builds), builds, 1e-3 * build_ms);
  return 0;
}

}  // namespace amm
