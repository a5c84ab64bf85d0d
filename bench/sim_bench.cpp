// Google Benchmark: the production ORF cast against Box2D's per-ray cast, per layout,
// in the same run; random-policy episodes. `amm bench` prints the same comparisons as a
// table with ratios (docs/PERFORMANCE.md).
#include <benchmark/benchmark.h>

#include "episode/episode.h"
#include "sim/environment.h"
#include "sim/layout.h"
#include "sim/range_finder.h"
#include "sim/world.h"

using namespace amm;

namespace {

struct Scene {
  PoleMap map;
  std::unique_ptr<World> world;
  std::vector<Pose2> poses;
};

Scene make_scene(LayoutType t) {
  LayoutDef d;
  d.type = t;
  Rng rng(7);
  Scene s;
  const EnvironmentSet envs(make_prototype(d, rng), DomainShiftDef{}, 7, 10.0);
  s.map = envs.train(0).map;
  s.world = std::make_unique<World>(s.map, WorldDef{});
  const RangeFinder orf(RangeFinderDef{});
  for (int i = 0; i < 512; ++i) s.poses.push_back(sample_start_pose(*s.world, orf, EpisodeDef{}, rng));
  return s;
}

template <bool PerRay>
void BM_Scan(benchmark::State& state) {
  const Scene scene = make_scene(static_cast<LayoutType>(state.range(0)));
  const RangeFinder orf(RangeFinderDef{});
  Scan scan;
  std::size_t i = 0;
  for (auto _ : state) {
    const Pose2& p = scene.poses[i++ % scene.poses.size()];
    if constexpr (PerRay) {
      orf.cast_per_ray(*scene.world, p, scan);
    } else {
      orf.cast(*scene.world, p, scan);
    }
    benchmark::DoNotOptimize(scan.range.data());
  }
  state.SetLabel(layout_type_name(static_cast<LayoutType>(state.range(0))));
}

void BM_RandomEpisodeSteps(benchmark::State& state) {
  LayoutDef d;
  d.type = static_cast<LayoutType>(state.range(0));
  Rng rng(3);
  const PoleMap map = make_prototype(d, rng);
  EpisodeSetup setup;
  RandomPlanner planner;
  std::uint64_t e = 0;
  for (auto _ : state) {
    Rng start = Rng::stream(3, "start", e), act = Rng::stream(3, "act", e);
    ++e;
    const EpisodeTrace tr = run_episode(map, setup, planner, start, act);
    benchmark::DoNotOptimize(tr.steps.back().detected);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * setup.episode.steps);
  state.SetLabel(layout_type_name(d.type));
}

}  // namespace

BENCHMARK(BM_Scan<true>)->Name("ScanPerRayBox2D")->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Scan<false>)->Name("ScanProduction")->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RandomEpisodeSteps)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
