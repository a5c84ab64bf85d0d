#include "bench/bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

#include "config/method.h"
#include "core/parallel.h"
#include "episode/episode.h"
#include "experiment/experiment.h"
#include "experiment/step_localizer.h"
#include "learning/training.h"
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

// Counts the decisions (steps 1..T) whose ICS origin is not the robot's position: the
// origin snap moved it to a landmark within Td (perception/ics.h).
class SnapCounter final : public EpisodeObserver {
 public:
  void on_step(int t, const World&, const Scan&, const Perception& perception, const EpisodeStep&) override {
    if (t == 0) return;
    ++steps;
    if ((perception.frame().p - perception.robot().p).norm2() > 0) ++snapped;
  }
  long steps = 0, snapped = 0;
};

}  // namespace

int run_bench(const BenchOptions& o) {
  const Scenario defaults;  // the library's defaults for everything not measured here
  const RobotDef& robot = defaults.robot;
  const DomainShiftDef shift;
  const RangeFinder orf(robot.orf);
  std::printf("# amm bench: ORF %d rays x %.1f deg, %.1f m; %d scans per layout; one thread\n\n", robot.orf.rays,
              robot.orf.resolution_deg, robot.orf.max_range, o.scans);
  std::printf(
      "| layout | poles | per-ray b2World::RayCast (us/scan) | production cast (us/scan) | speed-up | rays differing "
      "|\n");
  std::printf("|---|---:|---:|---:|---:|---:|\n");
  for (const NamedLayout& nl : bench_layouts(o)) {
    Rng rng(7);
    const EnvironmentSet envs(make_prototype(nl.def, rng), shift, 7, robot.orf.max_range);
    const Environment env = envs.train(0);
    World world(env.map, defaults.world_def(nl.def));
    std::vector<Pose2> poses;
    poses.reserve(static_cast<std::size_t>(o.scans));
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
    std::printf("| %s | %zu | %.2f | %.2f | %.1fx | %ld / %ld |\n", nl.name.c_str(), env.map.size(), us_slow, us_fast,
                us_slow / us_fast, differ, total);
  }

  std::printf(
      "\n| layout | random-policy episodes | steps/s, simulator only | steps/s, with perception (local map, ICS, LMD) "
      "| ms per world build |\n");
  std::printf("|---|---:|---:|---:|---:|\n");
  for (const NamedLayout& nl : bench_layouts(o)) {
    Rng rng(11);
    const EnvironmentSet envs(make_prototype(nl.def, rng), shift, 11, robot.orf.max_range);
    std::vector<Environment> train;
    train.reserve(16);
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
        const EpisodeTrace tr =
            run_episode(train[static_cast<std::size_t>(e) % train.size()].map, setup, planner, start, act);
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
  std::printf(
      "\n| layout | ICS mode | descriptors (one random episode per environment, every step) | distinct codes | "
      "distinct / descriptors |\n");
  std::printf("|---|---|---:|---:|---:|\n");
  // The environments of the behaviour tables below: --episodes of them (at most the
  // training set), one episode each.
  const int few = std::max(1, std::min(o.episodes, shift.train_environments));
  const auto few_environments = [&](const NamedLayout& nl) {
    Rng rng(17);
    DomainShiftDef def = shift;
    def.train_environments = few;
    return EnvironmentSet(make_prototype(nl.def, rng), def, 17, robot.orf.max_range);
  };
  for (const NamedLayout& nl : bench_layouts(o)) {
    const EnvironmentSet envs = few_environments(nl);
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
  // How often the origin adjustment acts: one episode per environment (the same
  // environments as above) under random and forward, each at Td = 1 (the paper), 3, 5 m.
  std::printf("\n| layout | policy | Td (m) | decisions | origin snapped (%% of decisions) |\n");
  std::printf("|---|---|---:|---:|---:|\n");
  for (const NamedLayout& nl : bench_layouts(o)) {
    const EnvironmentSet envs = few_environments(nl);
    for (const char* policy : {"random", "forward"}) {
      for (const double td : {1.0, 3.0, 5.0}) {
        PerceptionDef perception;
        perception.ics.origin_snap = td;
        const EpisodeSetup setup =
            make_episode_setup(nl.def.pole_radius, robot, {}, {}, perception, IcsMode::AxisOrigin);
        SnapCounter counter;
        for (int e = 0; e < few; ++e) {
          const std::unique_ptr<Planner> planner = make_unlearned_planner(method_spec(policy));
          Rng start = Rng::stream(19, "bench-snap-start", static_cast<std::uint64_t>(e));
          Rng act = Rng::stream(19, "bench-snap", static_cast<std::uint64_t>(e));
          run_episode(envs.train(e).map, setup, *planner, start, act, &counter);
        }
        std::printf("| %s | %s | %.0f | %ld | %.1f |\n", nl.name.c_str(), policy, td, counter.steps,
                    100.0 * static_cast<double>(counter.snapped) / static_cast<double>(std::max(1L, counter.steps)));
      }
    }
  }
  return 0;
}

namespace {

// The step localizers under comparison see every step of one episode; each is timed on
// its own, in an order that rotates with the step (no cache advantage for any).
class TimedSet final : public EpisodeObserver {
 public:
  explicit TimedSet(std::vector<StepLocalizer*> localizers) : loc_(std::move(localizers)), us(loc_.size()) {}
  void on_step(int t, const World& world, const Scan& scan, const Perception& perception,
               const EpisodeStep& step) override {
    for (std::size_t pass = 0; pass < loc_.size(); ++pass) {
      const std::size_t v = (pass + static_cast<std::size_t>(t)) % loc_.size();
      const auto t0 = Clock::now();
      loc_[v]->on_step(t, world, scan, perception, step);
      us[v].push_back(1e6 * seconds(t0));
    }
  }

 private:
  std::vector<StepLocalizer*> loc_;

 public:
  std::vector<std::vector<double>> us;  // per localizer, per step
};

struct StepSample {
  int local = 0;
  std::vector<double> us;  // per variant, per step (all candidate maps)
};

// One fast variant against the reference.
struct VariantTally {
  long steps = 0, agree = 0, success_differs = 0, map_differs = 0, pose_differs = 0, full_missed = 0;
  long searched = 0, skipped = 0, tracked = 0, localized = 0;
  long decisions = 0, within_3cm = 0;  // success, map and tie alike; and pose within 3 cm too
  double max_pose_m = 0;               // largest pose difference where the decisions agree
  double seconds = 0;
  void add(const VariantTally& o) {
    steps += o.steps, agree += o.agree, success_differs += o.success_differs, map_differs += o.map_differs;
    pose_differs += o.pose_differs, full_missed += o.full_missed, searched += o.searched, skipped += o.skipped;
    tracked += o.tracked, localized += o.localized, decisions += o.decisions, within_3cm += o.within_3cm;
    max_pose_m = std::max(max_pose_m, o.max_pose_m);
    seconds += o.seconds;
  }
};

struct EpisodeTally {
  std::vector<StepSample> samples;
  std::vector<VariantTally> variants;  // [0]: the reference against itself
  double build_ms = 0;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

VariantTally compare_steps(const std::vector<StepOutcome>& ref, const std::vector<StepOutcome>& fast,
                           std::size_t maps) {
  VariantTally out;
  for (std::size_t t = 0; t < ref.size(); ++t) {
    const StepOutcome& a = ref[t];
    const StepOutcome& b = fast[t];
    ++out.steps;
    out.localized += b.localized;
    out.searched += b.searched;
    out.skipped += b.skipped;
    out.tracked += static_cast<long>(maps) - b.searched - b.skipped;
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
    // The full search is RANSAC: where the fast path holds a better hypothesis, it missed.
    out.full_missed += b.best_map >= 0 && (a.best_map < 0 || b.best.inliers > a.best.inliers ||
                                           (b.best.inliers == a.best.inliers && b.best.rms < a.best.rms));
  }
  return out;
}

EpisodeTally bench_episode(const Scenario& s, const LayoutDef& layout, const EnvironmentSet& envs, std::uint64_t seed,
                           int k, const std::vector<LocalizationDef>& variants) {
  EpisodeTally out;
  std::vector<std::unique_ptr<RansacLocalizer>> maps;
  for (const int id : candidate_maps(s, envs, seed, k)) {
    const Environment train = envs.train(id);
    const auto t0 = Clock::now();
    maps.push_back(std::make_unique<RansacLocalizer>(train.map, s.localization.ransac));
    out.build_ms += 1e3 * seconds(t0);
  }
  const Rng stream = Rng::stream(seed, "localize/random", static_cast<std::uint64_t>(k));
  std::vector<std::vector<std::uint8_t>> ok(variants.size());
  std::vector<std::unique_ptr<StepLocalizer>> loc;
  std::vector<StepLocalizer*> ptrs;
  for (std::size_t v = 0; v < variants.size(); ++v) {
    loc.push_back(std::make_unique<StepLocalizer>(maps, variants[v], stream, ok[v], nullptr));
    ptrs.push_back(loc.back().get());
  }
  TimedSet timed(ptrs);
  RandomPlanner planner;
  Rng start = Rng::stream(seed, "test-start", static_cast<std::uint64_t>(k));
  Rng rng = Rng::stream(seed, "test/random", static_cast<std::uint64_t>(k));
  run_episode(envs.test(k).map, method_setup(s, layout, "random"), planner, start, rng, &timed);
  for (std::size_t v = 0; v < variants.size(); ++v) {
    out.variants.push_back(compare_steps(loc[0]->outcomes(), loc[v]->outcomes(), maps.size()));
    for (const double us : timed.us[v]) out.variants.back().seconds += 1e-6 * us;
  }
  for (std::size_t t = 0; t < loc[0]->outcomes().size(); ++t) {
    StepSample x{loc[0]->outcomes()[t].local, {}};
    for (std::size_t v = 0; v < variants.size(); ++v) x.us.push_back(timed.us[v][t]);
    out.samples.push_back(std::move(x));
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
  // The reference (every map searched, no floor), then the fast paths: tracking alone,
  // the rival bound alone, and both (the default).
  struct Variant {
    const char* name;
    bool tracking, rival_bound;
  };
  const Variant variants[] = {{"reference", false, false},
                              {"tracking", true, false},
                              {"rival bound", false, true},
                              {"tracking + rival bound (default)", true, true}};
  std::vector<LocalizationDef> defs;
  for (const Variant& v : variants) {
    LocalizationDef d = s.localization;
    d.tracking = v.tracking;
    d.rival_bound = v.rival_bound;
    defs.push_back(d);
  }
  std::printf(
      "# amm bench --localization: road layout (defaults, %d training environments), random policy, %d steps, "
      "whole local map, %d dummy maps, %d thread(s)\n\n",
      s.domain_shift.train_environments, s.episode.steps, s.localization.dummy_maps, o.threads);
  std::printf(
      "| odometry | fast path | episodes | step-localizations (maps) | reference (s) | fast path (s) | speed-up | "
      "maps searched / skipped | localized %% reference / fast | agreement (success, map, pose < 1 cm) | "
      "disagreements: success / map / pose, reference missed | success and map alike | "
      "and pose < 3 cm | largest pose difference (cm) |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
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
    parallel_for(static_cast<std::size_t>(episodes), o.threads,
                 [&](std::size_t k) { tallies[k] = bench_episode(sn, road, envs, seed, static_cast<int>(k), defs); });
    std::vector<VariantTally> sum(defs.size());
    for (EpisodeTally& t : tallies) {
      for (std::size_t v = 0; v < defs.size(); ++v) sum[v].add(t.variants[v]);
      if (!noisy) perfect.insert(perfect.end(), t.samples.begin(), t.samples.end());
      build_ms += t.build_ms;
      builds += 1 + s.localization.dummy_maps;
    }
    const VariantTally& ref = sum[0];
    for (std::size_t v = 1; v < defs.size(); ++v) {
      const VariantTally& f = sum[v];
      const long maps = f.searched + f.skipped + f.tracked;
      std::printf(
          "| %s | %s | %d | %ld (%ld) | %.2f | %.2f | %.1fx | %ld / %ld of %ld (%.1f%% / %.1f%%) | %.1f / %.1f | "
          "%ld / %ld (%.2f%%) | %ld / %ld / %ld, %ld | %.2f%% | %.2f%% | %.1f |\n",
          noisy ? "noisy (2% translation, 0.5 deg a move)" : "perfect", variants[v].name, episodes, f.steps, maps,
          ref.seconds, f.seconds, ref.seconds / f.seconds, f.searched, f.skipped, maps, 100.0 * f.searched / maps,
          100.0 * f.skipped / maps, 100.0 * ref.localized / ref.steps, 100.0 * f.localized / f.steps, f.agree, f.steps,
          100.0 * f.agree / f.steps, f.success_differs, f.map_differs, f.pose_differs, f.full_missed,
          100.0 * f.decisions / f.steps, 100.0 * f.within_3cm / f.steps, 100 * f.max_pose_m);
    }
    std::fflush(stdout);
  }
  const std::size_t last = defs.size() - 1;
  std::printf(
      "\nPer step-localization (one map: the step's time over its %d candidate maps), perfect odometry, by "
      "local-map size, reference against the default fast path:\n\n",
      1 + s.localization.dummy_maps);
  std::printf(
      "| local landmarks | steps | reference median (ms) | fast median (ms) | reference mean (ms) | "
      "fast mean (ms) | speed-up (means) |\n|---|---:|---:|---:|---:|---:|---:|\n");
  const int edges[] = {0, 50, 100, 200, 300, 400, 1 << 30};
  const double per_map = 1.0 / (1 + s.localization.dummy_maps);
  for (int b = 0; b + 1 < static_cast<int>(std::size(edges)); ++b) {
    std::vector<double> f, t;
    double fs = 0, ts = 0;
    for (const StepSample& x : perfect) {
      if (x.local < edges[b] || x.local >= edges[b + 1]) continue;
      f.push_back(1e-3 * x.us[0] * per_map);
      t.push_back(1e-3 * x.us[last] * per_map);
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
