// Google Benchmark: one localization of a 30-landmark local map with the RANSAC
// localizer against the exhaustive reference, on the same inputs in the same run, on a
// road-like map and on the
// real NCLT map, and of a 300-landmark local map on the road (RANSAC only); the tracking
// fast path's work for one map and step on the same inputs (TrackedStep); and the
// per-map pair-table build. Each benchmark also reports the
// median time of one call (median_us), the fraction of calls whose best hypothesis is
// within 0.1 m / 1 degree of the truth (success), and the mean number of local pairs
// tried (iterations). Numbers: docs/PERFORMANCE.md, "Localization".
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <memory>

#include "matching/exhaustive_localizer.h"
#include "matching/grid_index.h"
#include "matching/map_matcher.h"
#include "matching/ransac_localizer.h"
#include "sim/layout.h"

using namespace amm;

namespace {

struct Case {
  Pose2 truth;
  std::vector<Vec2> local;
};

struct Scene {
  std::vector<Vec2> map;
  std::vector<Case> cases;
  bool ok = false;
};

// The 0.9 x `size` map poles nearest to a random point near a random pole, with 5 cm
// noise, plus 0.1 x `size` outliers, in a random local frame.
std::vector<Case> make_cases(const std::vector<Vec2>& map, int count, std::uint64_t seed, int size = 30) {
  const int inliers = size * 9 / 10;
  Rng rng(seed);
  std::vector<Case> out;
  std::vector<std::pair<double, int>> by_dist(map.size());
  for (int c = 0; c < count; ++c) {
    const Vec2 at = map[rng.below(map.size())] + Vec2{rng.uniform(-2, 2), rng.uniform(-2, 2)};
    const Pose2 truth{at, rng.uniform(-M_PI, M_PI)};
    for (std::size_t i = 0; i < map.size(); ++i) by_dist[i] = {(map[i] - at).norm2(), static_cast<int>(i)};
    std::partial_sort(by_dist.begin(), by_dist.begin() + inliers, by_dist.end());
    Case k{truth, {}};
    for (int i = 0; i < inliers; ++i) {
      const Vec2 l = truth.inverse_apply(map[static_cast<std::size_t>(by_dist[static_cast<std::size_t>(i)].second)]);
      k.local.push_back({l.x + rng.normal(0, 0.05), l.y + rng.normal(0, 0.05)});
    }
    const double reach = std::sqrt(by_dist[static_cast<std::size_t>(inliers - 1)].first);
    while (static_cast<int>(k.local.size()) < size) {
      const double a = rng.uniform(0, 2 * M_PI), r = reach * std::sqrt(rng.uniform());
      const Vec2 w = at + Vec2{r * std::cos(a), r * std::sin(a)};
      bool near = false;
      for (const Vec2& m : map) near = near || (m - w).norm() < 1.0;
      if (!near) k.local.push_back(truth.inverse_apply(w));
    }
    for (std::size_t i = k.local.size(); i > 1; --i) std::swap(k.local[i - 1], k.local[rng.below(i)]);
    out.push_back(std::move(k));
  }
  return out;
}

std::vector<Vec2> road_map() {
  LayoutDef d;
  d.type = LayoutType::Road;
  Rng rng(7);
  std::vector<Vec2> map = pole_positions(make_prototype(d, rng));
  const Box box = Box{{0, 500}, {1000, 500}}.grown(10.0);  // ORF range, as domain shift does
  const std::size_t extra = map.size() / 10;
  for (std::size_t i = 0; i < extra; ++i)
    map.push_back({rng.uniform(box.lo.x, box.hi.x), rng.uniform(box.lo.y, box.hi.y)});
  return map;
}

// A scene of `map` with `count` cases of local maps of `size` landmarks from Rng(seed).
Scene make_scene(std::vector<Vec2> map, int count, std::uint64_t seed, int size = 30) {
  Scene sc;
  sc.map = std::move(map);
  sc.cases = make_cases(sc.map, count, seed, size);
  sc.ok = true;
  return sc;
}

// The road+10% map with 300-landmark local maps (270 poles over ~150 m of road, 30
// outliers): a whole local map after a long episode.
const Scene& road300_scene() {
  static const Scene s = make_scene(road_map(), 16, 17, 300);
  return s;
}

const Scene& road_scene() {
  static const Scene s = make_scene(road_map(), 64, 11);
  return s;
}

const Scene& nclt_scene() {
  static const Scene s = [] {
    const std::string path = std::string(AMM_POLE_MAPS_DIR) + "/nclt.csv";
    if (!std::filesystem::exists(path)) return Scene{};
    return make_scene(pole_positions(read_pole_csv(path)), 64, 13);
  }();
  return s;
}

const Scene& scene(int which) { return which == 0 ? road_scene() : which == 1 ? nclt_scene() : road300_scene(); }
const char* scene_name(int which) { return which == 0 ? "road+10%" : which == 1 ? "nclt" : "road+10%, 300 landmarks"; }

// The scene of the benchmark's range(0), or nullptr (and the benchmark skipped) when its
// map file is missing.
const Scene* scene_of(benchmark::State& state) {
  const Scene& sc = scene(static_cast<int>(state.range(0)));
  if (sc.ok) return &sc;
  state.SkipWithError("NCLT map not found in data/poles (data/README.md)");
  return nullptr;
}

// The best hypothesis within 10 cm and 1 degree of the truth.
bool found_truth(const std::vector<PoseHypothesis>& h, const Pose2& truth) {
  return !h.empty() && (h[0].pose.p - truth.p).norm() < 0.1 &&
         std::fabs(wrap_angle(h[0].pose.theta - truth.theta)) < deg2rad(1.0);
}

// Counters of a timed localizer loop: the median time of one call and the success rate.
void set_median_and_success(benchmark::State& state, std::vector<double>& us, std::size_t success) {
  std::nth_element(us.begin(), us.begin() + static_cast<std::ptrdiff_t>(us.size() / 2), us.end());
  state.counters["median_us"] = us[us.size() / 2];
  state.counters["success"] = static_cast<double>(success) / static_cast<double>(us.size());
}

template <class L>
void BM_Localize(benchmark::State& state) {
  const Scene* scene_or_null = scene_of(state);
  if (!scene_or_null) return;
  const Scene& sc = *scene_or_null;
  const L loc(sc.map);
  std::vector<double> us;
  std::size_t i = 0, success = 0, iterations = 0;
  Rng rng(5);
  for (auto _ : state) {
    const Case& c = sc.cases[i++ % sc.cases.size()];
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<PoseHypothesis> h;
    if constexpr (std::is_same_v<L, RansacLocalizer>) {
      RansacStats stats;
      h = loc.localize(c.local, rng, stats);
      iterations += static_cast<std::size_t>(stats.iterations);
    } else {
      h = loc.localize(c.local, rng);
    }
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    benchmark::DoNotOptimize(h.data());
    success += found_truth(h, c.truth);
  }
  set_median_and_success(state, us, success);
  if constexpr (std::is_same_v<L, RansacLocalizer>) {
    state.counters["iterations"] = static_cast<double>(iterations) / static_cast<double>(us.size());
  }
  state.SetLabel(std::string(scene_name(static_cast<int>(state.range(0)))) + ", " + std::to_string(sc.map.size()) +
                 " poles");
}

// The tracking fast path's work for one map and step (experiment/step_localizer.cpp): the
// hypotheses of a full search on the local map without its last 10% of landmarks (the
// previous step's), re-refined on the whole local map and ranked.
void BM_TrackedStep(benchmark::State& state) {
  const Scene* scene_or_null = scene_of(state);
  if (!scene_or_null) return;
  const Scene& sc = *scene_or_null;
  const RansacLocalizer loc(sc.map);
  std::vector<std::vector<PoseHypothesis>> carried;
  Rng rng(5);
  for (const Case& c : sc.cases) {
    const std::vector<Vec2> before(c.local.begin(),
                                   c.local.begin() + static_cast<std::ptrdiff_t>(c.local.size() * 9 / 10));
    carried.push_back(loc.localize(before, rng));
  }
  std::vector<double> us;
  std::size_t i = 0, success = 0, hyps = 0;
  for (auto _ : state) {
    const std::size_t k = i++ % sc.cases.size();
    const Case& c = sc.cases[k];
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<PoseHypothesis> refined;
    for (const PoseHypothesis& h : carried[k]) refined.push_back(loc.matcher().refine(h.pose, c.local));
    hyps += refined.size();
    const std::vector<PoseHypothesis> h = rank_hypotheses(std::move(refined), c.local, loc.matcher().def());
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    benchmark::DoNotOptimize(h.data());
    success += found_truth(h, c.truth);
  }
  set_median_and_success(state, us, success);
  state.counters["carried"] = static_cast<double>(hyps) / static_cast<double>(us.size());
  state.SetLabel(scene_name(static_cast<int>(state.range(0))));
}

double thread_cpu_us() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) * 1e-3;
}

// The hypothesis scoring of HypothesisSearch, block (range(1) = 1: AVX2 when the CPU
// has it, 0: portable) against the reference (one landmark at a time), on the same case
// and Rng seed in turn (which goes first alternates), thread CPU time. Reports the ratio
// of the summed times (fast / reference) and checks the two agree.
void BM_Scoring(benchmark::State& state) {
  const Scene* scene_or_null = scene_of(state);
  if (!scene_or_null) return;
  const Scene& sc = *scene_or_null;
  const RansacLocalizer loc(sc.map);
  const bool simd_was = GridIndex::set_simd(state.range(1) != 0);
  const bool simd = GridIndex::simd_enabled();
  const bool ref_was = HypothesisSearch::reference_scoring();
  double ref_us = 0, fast_us = 0;
  std::size_t i = 0, differ = 0, lookups = 0;
  for (auto _ : state) {
    const std::size_t k = i++;
    const Case& c = sc.cases[k % sc.cases.size()];
    std::vector<PoseHypothesis> h[2];
    for (int turn = 0; turn < 2; ++turn) {
      const bool reference = (turn == 0) == (k % 2 == 0);
      HypothesisSearch::set_reference_scoring(reference);
      Rng rng(k);
      RansacStats stats;
      const double t0 = thread_cpu_us();
      h[reference] = loc.localize(c.local, rng, stats);
      (reference ? ref_us : fast_us) += thread_cpu_us() - t0;
      if (reference) lookups += stats.tests;
    }
    differ += h[0].size() != h[1].size() ||
              (!h[0].empty() && (h[0][0].pose.p != h[1][0].pose.p || h[0][0].inliers != h[1][0].inliers));
  }
  HypothesisSearch::set_reference_scoring(ref_was);
  GridIndex::set_simd(simd_was);
  const double n = static_cast<double>(i);
  state.counters["reference_us"] = ref_us / n;
  state.counters["fast_us"] = fast_us / n;
  state.counters["fast/ref"] = fast_us / ref_us;
  state.counters["differ"] = static_cast<double>(differ);
  // Lookups per call, and the time per lookup of each (the whole call's time over them).
  state.counters["lookups"] = static_cast<double>(lookups) / n;
  state.counters["ref_ns/lookup"] = 1e3 * ref_us / static_cast<double>(lookups);
  state.counters["fast_ns/lookup"] = 1e3 * fast_us / static_cast<double>(lookups);
  state.SetLabel(std::string(scene_name(static_cast<int>(state.range(0)))) + (simd ? ", avx2" : ", portable"));
}

void BM_BuildPairTable(benchmark::State& state) {
  const Scene* scene_or_null = scene_of(state);
  if (!scene_or_null) return;
  const Scene& sc = *scene_or_null;
  std::size_t pairs = 0;
  for (auto _ : state) {
    const MapMatcher m(sc.map, RansacDef{});
    pairs = m.pairs().size();
    benchmark::DoNotOptimize(pairs);
  }
  state.counters["pairs"] = static_cast<double>(pairs);
  state.SetLabel(scene_name(static_cast<int>(state.range(0))));
}

}  // namespace

BENCHMARK(BM_Localize<RansacLocalizer>)->Name("LocalizeRansac")->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Scoring)->Name("Scoring")->ArgsProduct({{0, 1, 2}, {0, 1}})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TrackedStep)->Name("TrackedStep")->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Localize<ExhaustiveLocalizer>)
    ->Name("LocalizeExhaustive")
    ->DenseRange(0, 1)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK(BM_BuildPairTable)->DenseRange(0, 1)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
