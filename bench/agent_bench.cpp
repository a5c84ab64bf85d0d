// Google Benchmark: the agent's perception per step (local map update, ICS, LMD code),
// replayed over recorded random-policy episodes of each layout.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <ctime>
#include <map>

#include "episode/episode.h"
#include "learning/ground_feature.h"
#include "perception/perception.h"
#include "sim/environment.h"
#include "sim/layout.h"

using namespace amm;

namespace {

struct Recording {
  std::vector<std::vector<std::pair<Scan, Pose2>>> episodes;  // (scan, odometry) per step
};

class Recorder final : public EpisodeObserver {
 public:
  explicit Recorder(std::vector<std::pair<Scan, Pose2>>& out) : out_(out) {}
  void on_step(int, const World&, const Scan& scan, const Perception&, const EpisodeStep& step) override {
    out_.emplace_back(scan, step.odometry);
  }

 private:
  std::vector<std::pair<Scan, Pose2>>& out_;
};

const Recording& recording(LayoutType t) {
  static std::map<LayoutType, Recording> cache;
  auto it = cache.find(t);
  if (it != cache.end()) return it->second;
  LayoutDef d;
  d.type = t;
  Rng rng(5);
  const PoleMap map = make_prototype(d, rng);
  Recording rec;
  EpisodeSetup setup;
  setup.perceive = false;
  RandomPlanner planner;
  for (int e = 0; e < 8; ++e) {
    rec.episodes.emplace_back();
    Recorder recorder(rec.episodes.back());
    Rng start = Rng::stream(5, "start", static_cast<std::uint64_t>(e)),
        act = Rng::stream(5, "act", static_cast<std::uint64_t>(e));
    run_episode(map, setup, planner, start, act, &recorder);
  }
  return cache.emplace(t, std::move(rec)).first->second;
}

// mode 0: the whole update; 1: local map only.
template <int Mode>
void BM_Perception(benchmark::State& state) {
  const auto t = static_cast<LayoutType>(state.range(0));
  const Recording& rec = recording(t);
  Perception perception(PerceptionDef{});
  LocalMap local_map;
  std::size_t e = 0, k = 0;
  for (auto _ : state) {
    const auto& ep = rec.episodes[e];
    if (Mode == 0) {
      perception.update(ep[k].first, ep[k].second);
      benchmark::DoNotOptimize(perception.code());
    } else {
      local_map.add_scan(ep[k].first, ep[k].second);
    }
    if (++k == ep.size()) {
      k = 0;
      e = (e + 1) % rec.episodes.size();
      perception.clear();
      local_map.clear();
    }
  }
  state.SetLabel(layout_type_name(t));
}

// ---- The per-step ICS and code as they were before the speed-ups (docs/PERFORMANCE.md,
// "Perception per step"), kept as the baseline: the same results, the plain loops. ----
namespace baseline {

double max_entropy_axis(const std::vector<Vec2>& points, Vec2 center, const IcsDef& def) {
  const std::size_t n = points.size();
  if (n < 2) return -1;
  const int steps = std::max(1, static_cast<int>(std::lround(180.0 / def.axis_step_deg)));
  const int phases = std::max(1, def.bin_phases);
  thread_local int table_steps = 0;
  thread_local std::vector<double> cos_t, sin_t;
  if (table_steps != steps) {
    cos_t.resize(static_cast<std::size_t>(steps));
    sin_t.resize(static_cast<std::size_t>(steps));
    for (int s = 0; s < steps; ++s) {
      cos_t[static_cast<std::size_t>(s)] = std::cos(deg2rad(s * def.axis_step_deg));
      sin_t[static_cast<std::size_t>(s)] = std::sin(deg2rad(s * def.axis_step_deg));
    }
    table_steps = steps;
  }
  thread_local std::vector<double> xs, ys, proj, clogc;
  thread_local std::vector<int> counts;
  xs.resize(n);
  ys.resize(n);
  proj.resize(n);
  const SecondMoments moments = centered_points(points, center, xs.data(), ys.data());
  clogc.resize(n + 1);
  for (std::size_t c = 0; c <= n; ++c) clogc[c] = c ? static_cast<double>(c) * std::log(static_cast<double>(c)) : 0.0;
  const double scale = phases / def.bin_size;
  const double log_n = std::log(static_cast<double>(n));
  std::vector<double> entropy(static_cast<std::size_t>(steps));
  for (int s = 0; s < steps; ++s) {
    const double c = cos_t[static_cast<std::size_t>(s)], si = sin_t[static_cast<std::size_t>(s)];
    double lo = 1e300, hi = -1e300;
    for (std::size_t i = 0; i < n; ++i) {
      proj[i] = (xs[i] * c + ys[i] * si) * scale;
      lo = std::min(lo, proj[i]);
      hi = std::max(hi, proj[i]);
    }
    const std::size_t P = static_cast<std::size_t>(phases);
    const std::size_t used = static_cast<std::size_t>(hi - lo) + 1 + 2 * P;
    if (counts.size() < used) counts.resize(used);
    std::fill(counts.begin(), counts.begin() + static_cast<std::ptrdiff_t>(used), 0);
    for (std::size_t i = 0; i < n; ++i) ++counts[static_cast<std::size_t>(static_cast<int>(proj[i] - lo)) + P];
    double acc[16] = {};
    int w = 0;
    for (std::size_t q = 0; q < P; ++q) {
      w += counts[q];
      acc[q] += clogc[static_cast<std::size_t>(w)];
    }
    for (std::size_t q = P, phase = 0; q < used; ++q) {
      w += counts[q] - counts[q - P];
      acc[phase] += clogc[static_cast<std::size_t>(w)];
      if (++phase == P) phase = 0;
    }
    double sum = 0;
    for (int p = 0; p < phases; ++p) sum += acc[p];
    entropy[static_cast<std::size_t>(s)] = log_n - sum / (static_cast<double>(n) * phases);
  }
  return axis_from_entropies(entropy, moments, def);
}

std::uint64_t encode(const DescriptorEncoder& enc, const LocalMap& map, const Pose2& ics) {
  const DescriptorDef& def = enc.def();
  const int g = def.grid, n = g * g;
  const double half = 0.5 * g;
  std::vector<std::uint8_t> positive(static_cast<std::size_t>(n), 0), negative(static_cast<std::size_t>(n), 0);
  const double reach2 = 2.0 * (half * def.cell) * (half * def.cell);
  for (const Landmark& l : map.landmarks()) {
    if ((l.pos - ics.p).norm2() > reach2) continue;
    const Vec2 q = ics.inverse_apply(l.pos);
    const double col = std::floor(q.x / def.cell + half), row = std::floor(q.y / def.cell + half);
    if (col < 0 || row < 0 || col >= g || row >= g) continue;
    positive[static_cast<std::size_t>(row * g + col)] = 1;
  }
  for (int row = 0; row < g; ++row) {
    for (int col = 0; col < g; ++col) {
      const std::size_t i = static_cast<std::size_t>(row) * static_cast<std::size_t>(g) + static_cast<std::size_t>(col);
      if (positive[i]) continue;
      bool free = false;
      for (int a = 0; a < 3 && !free; ++a) {
        for (int b = 0; b < 3 && !free; ++b) {
          const Vec2 q{(col - half + (1 + 2 * a) / 6.0) * def.cell, (row - half + (1 + 2 * b) / 6.0) * def.cell};
          free = map.free_space().is_free(ics.apply(q));
        }
      }
      negative[i] = free;
    }
  }
  return static_cast<std::uint64_t>(enc.hash(positive)) | (static_cast<std::uint64_t>(enc.hash(negative)) << 32);
}

}  // namespace baseline

struct StepMaps {
  std::vector<LocalMap> maps;
  std::vector<Pose2> poses;
};

// The local maps of every step of the recorded episodes of a layout.
const StepMaps& step_maps(LayoutType t) {
  static std::map<LayoutType, StepMaps> cache;
  auto it = cache.find(t);
  if (it != cache.end()) return it->second;
  StepMaps sm;
  for (const auto& ep : recording(t).episodes) {
    LocalMap lm;
    for (const auto& [scan, odo] : ep) {
      lm.add_scan(scan, odo);
      sm.maps.push_back(lm);
      sm.poses.push_back(odo);
    }
  }
  return cache.emplace(t, std::move(sm)).first->second;
}

double thread_cpu_us() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) * 1e-3;
}

// Production against baseline on the same local maps in the same run (alternating
// passes, thread CPU time): mean us per step of each, the ratio, and a check that every
// frame and code is identical.
void BM_IcsAndCodeVsBaseline(benchmark::State& state) {
  const auto t = static_cast<LayoutType>(state.range(0));
  const StepMaps& sm = step_maps(t);
  const IcsDef ics;
  const DescriptorEncoder enc(DescriptorDef{});
  double t_new = 0, t_old = 0;
  std::size_t steps = 0;
  std::uint64_t h_new = 0, h_old = 0;
  for (auto _ : state) {
    double t0 = thread_cpu_us();
    for (std::size_t i = 0; i < sm.maps.size(); ++i) {
      const Pose2 f = amm::compute_ics(sm.maps[i], sm.poses[i], ics, baseline::max_entropy_axis);
      h_old = h_old * 31 + baseline::encode(enc, sm.maps[i], f) + std::bit_cast<std::uint64_t>(f.theta);
    }
    t_old += thread_cpu_us() - t0;
    t0 = thread_cpu_us();
    for (std::size_t i = 0; i < sm.maps.size(); ++i) {
      const Pose2 f = amm::compute_ics(sm.maps[i], sm.poses[i], ics);
      h_new = h_new * 31 + enc.encode(sm.maps[i], f) + std::bit_cast<std::uint64_t>(f.theta);
    }
    t_new += thread_cpu_us() - t0;
    steps += sm.maps.size();
  }
  if (h_new != h_old) state.SkipWithError("production and baseline differ");
  state.counters["baseline_us"] = t_old / static_cast<double>(steps);
  state.counters["production_us"] = t_new / static_cast<double>(steps);
  state.counters["speedup"] = t_old / t_new;
  state.SetLabel(layout_type_name(t));
}

// ICS and code on the local maps an episode builds (the per-step descriptor cost).
void BM_IcsAndCode(benchmark::State& state) {
  const auto t = static_cast<LayoutType>(state.range(0));
  const Recording& rec = recording(t);
  std::vector<LocalMap> maps;
  std::vector<Pose2> poses;
  LocalMap lm;
  for (const auto& [scan, odo] : rec.episodes[0]) {
    lm.add_scan(scan, odo);
    maps.push_back(lm);
    poses.push_back(odo);
  }
  const IcsDef ics;
  const DescriptorEncoder enc(DescriptorDef{});
  std::size_t i = 0;
  for (auto _ : state) {
    const Pose2 f = compute_ics(maps[i], poses[i], ics);
    benchmark::DoNotOptimize(enc.encode(maps[i], f));
    i = (i + 1) % maps.size();
  }
  state.SetLabel(layout_type_name(t));
}

// NNQL's new-ground feature (nnql.ground: ahead, ahead_behind, axis) on the local maps of
// the recorded episodes: the per-decision cost a ground-feature method adds (its
// KnownGround lattice is built afresh at every decision) against the per-step cost of
// the perception update on the same episodes, in alternating passes in the same run
// (thread CPU time), so the ratio holds on a loaded machine.
void BM_GroundFeatureVsPerception(benchmark::State& state) {
  const auto t = static_cast<LayoutType>(state.range(0));
  const Recording& rec = recording(t);
  const StepMaps& sm = step_maps(t);
  NnqlDef def;
  def.ground = static_cast<NnqlGround>(state.range(1));
  const IcsDef ics;
  std::vector<Pose2> frames;
  for (std::size_t i = 0; i < sm.maps.size(); ++i) frames.push_back(compute_ics(sm.maps[i], sm.poses[i], ics));
  Perception perception(PerceptionDef{});
  double t_feature = 0, t_perception = 0;
  std::size_t steps = 0;
  int sum = 0;
  for (auto _ : state) {
    double t0 = thread_cpu_us();
    for (const auto& ep : rec.episodes) {
      perception.clear();
      for (const auto& [scan, odo] : ep) perception.update(scan, odo);
      benchmark::DoNotOptimize(perception.code());
    }
    t_perception += thread_cpu_us() - t0;
    t0 = thread_cpu_us();
    for (std::size_t i = 0; i < sm.maps.size(); ++i) sum += ground_feature(def, sm.maps[i], sm.poses[i], frames[i]);
    t_feature += thread_cpu_us() - t0;
    steps += sm.maps.size();
  }
  benchmark::DoNotOptimize(sum);
  state.counters["perception_us"] = t_perception / static_cast<double>(steps);
  state.counters["feature_us"] = t_feature / static_cast<double>(steps);
  state.counters["feature_per_perception"] = t_feature / t_perception;
  state.SetLabel(std::string(layout_type_name(t)) + " " + nnql_ground_name(def.ground));
}

}  // namespace

BENCHMARK(BM_Perception<0>)->Name("PerceptionUpdate")->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Perception<1>)->Name("LocalMapAddScan")->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IcsAndCode)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IcsAndCodeVsBaseline)
    ->Name("IcsAndCodeVsBaseline")
    ->DenseRange(0, 2)
    ->Iterations(20)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GroundFeatureVsPerception)
    ->Name("GroundFeatureVsPerception")
    ->ArgsProduct({{0, 1, 2}, {1, 2, 3}})
    ->Iterations(10)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
