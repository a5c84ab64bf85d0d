// Google Benchmark: the agent's perception per step (local map update, ICS, LMD code),
// replayed over recorded random-policy episodes of each layout.
#include <benchmark/benchmark.h>

#include <map>

#include "agent/episode.h"
#include "agent/perception.h"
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
    Rng start = Rng::stream(5, "start", static_cast<std::uint64_t>(e)), act = Rng::stream(5, "act", static_cast<std::uint64_t>(e));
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

}  // namespace

BENCHMARK(BM_Perception<0>)->Name("PerceptionUpdate")->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Perception<1>)->Name("LocalMapAddScan")->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IcsAndCode)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
