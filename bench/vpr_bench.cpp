// Google Benchmark for vpr/ (docs/PERFORMANCE.md, "Place recognition (vpr)"):
//  - top-10 ranking over 10,000 classes per query: the production paths (binary
//    counting sort with hardware or portable popcount, float centres) against brute-force
//    sort baselines, in the same run;
//  - clustering 100,000 descriptors into 10,000 classes: kmajority vs faiss vs OpenCV's
//    cv::kmeans (OpenCV only here, as a measured baseline; never in the library).
//
// Synthetic descriptors with realistic structure: 2,000 random 64-bit base codes (the
// "places"), each descriptor a uniformly chosen base code with 0..4 random bits flipped
// (sensor noise, small pose changes), so there are many near-duplicates and a few
// thousand natural clusters, as in descriptors collected along training episodes.
//
// cv::kmeans at full size takes minutes; it is registered at 20,000 -> 2,000 (1/25 of
// the distance work per iteration) next to the other engines at the same size, and at
// full size only when AMM_BENCH_OPENCV_FULL=1.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <bit>
#include <cstdio>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <string>

#include "core/rng.h"
#include "core/text.h"
#include "vpr/hamming.h"
#include "vpr/kmeans_recognizer.h"
#include "vpr/place_classes.h"

using namespace amm;

namespace {

constexpr int kBases = 2000;

// Uniform random codes: no structure at all (the hardest case for k-means: it converges
// slowly, so every iteration runs).
std::vector<std::uint64_t> uniform_descriptors(std::size_t n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<std::uint64_t> out(n);
  for (auto& x : out) x = rng.next_u64();
  return out;
}

std::vector<std::uint64_t> synthetic_descriptors(std::size_t n, std::uint64_t seed) {
  Rng base_rng(1234);  // the same places for every set
  std::vector<std::uint64_t> bases(kBases);
  for (auto& b : bases) b = base_rng.next_u64();
  Rng rng(seed);
  std::vector<std::uint64_t> out(n);
  for (auto& x : out) {
    std::uint64_t mask = 0;
    const int flips = static_cast<int>(rng.below(5));
    while (std::popcount(mask) < flips) mask |= std::uint64_t{1} << rng.below(64);
    x = bases[static_cast<std::size_t>(rng.below(kBases))] ^ mask;
  }
  return out;
}

// ---- Ranking ------------------------------------------------------------------------

struct RankingSetup {
  std::vector<std::uint64_t> queries;
  PlaceClasses binary;  // 10,000 k-means++ seeds (real descriptors)
  PlaceClasses floats;  // the mean of the descriptors nearest to each seed (one Lloyd step)
};

const RankingSetup& ranking_setup() {
  static const RankingSetup s = [] {
    RankingSetup r;
    const auto data = synthetic_descriptors(100000, 1);
    r.queries = synthetic_descriptors(4096, 2);
    PlaceClassesDef def;
    def.iterations = 0;
    Rng rng(3);
    r.binary = build_place_classes(data, def, rng, 2);
    const KMeansPlaceRecognizer seeds(r.binary);
    const std::size_t k = static_cast<std::size_t>(seeds.num_classes());
    std::vector<double> sum(k * 64, 0.0);
    std::vector<int> count(k, 0);
    std::vector<std::int32_t> top;
    for (const std::uint64_t x : data) {
      seeds.top(x, 1, top);
      const auto c = static_cast<std::size_t>(top[0]);
      ++count[c];
      for (int i = 0; i < 64; ++i) sum[c * 64 + static_cast<std::size_t>(i)] += static_cast<double>((x >> i) & 1u);
    }
    r.floats.engine = PlaceEngine::Faiss;
    r.floats.centres.resize(k * 64);
    for (std::size_t c = 0; c < k; ++c)
      for (std::size_t i = 0; i < 64; ++i)
        r.floats.centres[c * 64 + i] = count[c] ? static_cast<float>(sum[c * 64 + i] / count[c])
                                                : static_cast<float>((r.binary.codes[c] >> i) & 1u);
    return r;
  }();
  return s;
}

// Times query(q, out) over the 4,096 queries in turn; one item per query.
template <class Query>
void time_queries(benchmark::State& state, Query query) {
  const RankingSetup& s = ranking_setup();
  std::vector<std::int32_t> out;
  std::size_t i = 0;
  for (auto _ : state) {
    query(s.queries[i++ & 4095], out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

void BM_TopBinary(benchmark::State& state) {
  const RankingSetup& s = ranking_setup();
  const auto path = static_cast<PopcountPath>(state.range(0));
  const KMeansPlaceRecognizer r(s.binary, path);
  time_queries(state, [&](std::uint64_t q, std::vector<std::int32_t>& out) { r.top(q, 10, out); });
  state.SetLabel(std::string("K=") + std::to_string(r.num_classes()) + " popcount " + popcount_path_name(path));
}

void BM_RankBinaryAll(benchmark::State& state) {
  const RankingSetup& s = ranking_setup();
  const KMeansPlaceRecognizer r(s.binary);
  time_queries(state, [&](std::uint64_t q, std::vector<std::int32_t>& out) { r.rank(q, out); });
}

// Baseline: all Hamming distances (same hardware popcount kernel), then sort every class
// by (distance, index) and keep 10 (range 0: std::sort; range 1: std::partial_sort).
void BM_TopBinaryBruteSort(benchmark::State& state) {
  const RankingSetup& s = ranking_setup();
  const std::vector<std::uint64_t>& codes = s.binary.codes;
  const bool partial = state.range(0) != 0;
  std::vector<std::uint8_t> d(codes.size());
  std::vector<std::uint64_t> keys(codes.size());
  time_queries(state, [&](std::uint64_t q, std::vector<std::int32_t>& out) {
    hamming_to_all(q, codes.data(), codes.size(), d.data());
    for (std::size_t c = 0; c < codes.size(); ++c) keys[c] = (std::uint64_t{d[c]} << 32) | c;
    if (partial) {
      std::partial_sort(keys.begin(), keys.begin() + 10, keys.end());
    } else {
      std::sort(keys.begin(), keys.end());
    }
    out.resize(10);
    for (int t = 0; t < 10; ++t)
      out[static_cast<std::size_t>(t)] = static_cast<std::int32_t>(keys[static_cast<std::size_t>(t)] & 0xffffffffu);
  });
  state.SetLabel(partial ? "partial_sort" : "sort");
}

void BM_TopFloat(benchmark::State& state) {
  const RankingSetup& s = ranking_setup();
  const KMeansPlaceRecognizer r(s.floats);
  time_queries(state, [&](std::uint64_t q, std::vector<std::int32_t>& out) { r.top(q, 10, out); });
}

// Baseline for float centres: the textbook loop (squared L2 over 64 components per
// class) and a full sort of (distance, index).
void BM_TopFloatBruteSort(benchmark::State& state) {
  const RankingSetup& s = ranking_setup();
  const std::vector<float>& c = s.floats.centres;
  const std::size_t k = c.size() / 64;
  std::vector<std::pair<float, std::int32_t>> keys(k);
  time_queries(state, [&](std::uint64_t q, std::vector<std::int32_t>& out) {
    float qv[64];
    for (int b = 0; b < 64; ++b) qv[b] = static_cast<float>((q >> b) & 1u);
    for (std::size_t j = 0; j < k; ++j) {
      float acc = 0;
      for (int b = 0; b < 64; ++b) {
        const float diff = qv[b] - c[j * 64 + static_cast<std::size_t>(b)];
        acc += diff * diff;
      }
      keys[j] = {acc, static_cast<std::int32_t>(j)};
    }
    std::sort(keys.begin(), keys.end());
    out.resize(10);
    for (int t = 0; t < 10; ++t) out[static_cast<std::size_t>(t)] = keys[static_cast<std::size_t>(t)].second;
  });
}

// ---- Clustering ---------------------------------------------------------------------

// Mean distance of each descriptor to its nearest class under the recognizer's own
// distance (Hamming = squared L2 for binary centres; squared L2 for float centres), so
// the three engines' distortions are comparable.
double mean_distortion(const PlaceClasses& pc, const std::vector<std::uint64_t>& data) {
  const KMeansPlaceRecognizer r(pc);
  std::vector<std::int32_t> top;
  double sum = 0;
  for (const std::uint64_t x : data) {
    r.top(x, 1, top);
    sum += r.distance(x, top[0]);
  }
  return sum / static_cast<double>(data.size());
}

// Args: n, K, threads, iterations, data (0: structured, 1: uniform random).
void BM_Cluster(benchmark::State& state, PlaceEngine engine) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const bool uniform = state.range(4) != 0;
  const auto data = uniform ? uniform_descriptors(n, 1) : synthetic_descriptors(n, 1);
  PlaceClassesDef def;
  def.engine = engine;
  def.classes = static_cast<int>(state.range(1));
  def.iterations = static_cast<int>(state.range(3));
  const int threads = static_cast<int>(state.range(2));
  PlaceClasses pc;
  PlaceClassesStats stats;
  for (auto _ : state) {
    Rng rng(7);
    pc = build_place_classes(data, def, rng, threads, &stats);
    benchmark::DoNotOptimize(pc.codes.data());
  }
  state.counters["iterations"] = stats.iterations;
  state.counters["converged"] = stats.converged;
  state.counters["reseeded"] = stats.reseeded;
  state.counters["distinct"] = static_cast<double>(stats.distinct);
  state.counters["distortion"] = mean_distortion(pc, data);
  state.SetLabel(std::string(place_engine_name(engine)) + (uniform ? " uniform " : " structured ") +
                 "hash=" + hex(pc.hash()));
}

// cv::kmeans on the same data as 0/1 float rows, k-means++ seeding, 20 iterations (no
// epsilon stop), one attempt, on `threads` OpenCV threads.
void BM_ClusterOpenCV(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const int k = static_cast<int>(state.range(1));
  const auto data = synthetic_descriptors(n, 1);
  cv::Mat rows(static_cast<int>(n), 64, CV_32F);
  for (std::size_t i = 0; i < n; ++i)
    for (int b = 0; b < 64; ++b) rows.at<float>(static_cast<int>(i), b) = static_cast<float>((data[i] >> b) & 1u);
  cv::setNumThreads(static_cast<int>(state.range(2)));
  double compactness = 0;
  for (auto _ : state) {
    cv::theRNG().state = 12345;
    cv::Mat labels, centres;
    compactness =
        cv::kmeans(rows, k, labels, cv::TermCriteria(cv::TermCriteria::COUNT, static_cast<int>(state.range(3)), 0), 1,
                   cv::KMEANS_PP_CENTERS, centres);
    benchmark::DoNotOptimize(centres.data);
  }
  state.counters["iterations"] = static_cast<double>(state.range(3));
  state.counters["distortion"] = compactness / static_cast<double>(n);
  state.SetLabel("opencv cv::kmeans");
}

void register_clustering() {
  const auto add = [](const char* name, PlaceEngine e, std::int64_t n, std::int64_t k, std::int64_t t, std::int64_t it,
                      std::int64_t uniform = 0) {
    benchmark::RegisterBenchmark(name, BM_Cluster, e)
        ->Args({n, k, t, it, uniform})
        ->ArgNames({"n", "K", "threads", "iters", "uniform"})
        ->Iterations(1)
        ->Unit(benchmark::kSecond)
        ->UseRealTime();
  };
  add("ClusterKMajority", PlaceEngine::KMajority, 100000, 10000, 2, 0);  // k-means++ seeding only
  add("ClusterKMajority", PlaceEngine::KMajority, 100000, 10000, 2, 20);
  add("ClusterKMajority", PlaceEngine::KMajority, 100000, 10000, 1, 20);
  add("ClusterFaiss", PlaceEngine::Faiss, 100000, 10000, 2, 20);
  add("ClusterFaiss", PlaceEngine::Faiss, 100000, 10000, 1, 20);
  add("ClusterKMajority", PlaceEngine::KMajority, 100000, 10000, 2, 20, 1);
  add("ClusterFaiss", PlaceEngine::Faiss, 100000, 10000, 2, 20, 1);
  add("ClusterKMajority", PlaceEngine::KMajority, 20000, 2000, 2, 20);
  add("ClusterFaiss", PlaceEngine::Faiss, 20000, 2000, 2, 20);
  const auto opencv = [](std::int64_t n, std::int64_t k) {
    benchmark::RegisterBenchmark("ClusterOpenCV", BM_ClusterOpenCV)
        ->Args({n, k, 2, 20})
        ->ArgNames({"n", "K", "threads", "iters"})
        ->Iterations(1)
        ->Unit(benchmark::kSecond)
        ->UseRealTime();
  };
  opencv(20000, 2000);
  const char* full = std::getenv("AMM_BENCH_OPENCV_FULL");
  if (full && std::string(full) == "1") opencv(100000, 10000);
}

}  // namespace

BENCHMARK(BM_TopBinary)
    ->Name("Top10Binary")
    ->Unit(benchmark::kMicrosecond)
    ->Arg(static_cast<int>(PopcountPath::Avx512))
    ->Arg(static_cast<int>(PopcountPath::Hardware))
    ->Arg(static_cast<int>(PopcountPath::Portable));
BENCHMARK(BM_TopBinaryBruteSort)->Name("Top10BinaryBruteSort")->Unit(benchmark::kMicrosecond)->Arg(0)->Arg(1);
BENCHMARK(BM_RankBinaryAll)->Name("RankBinaryAll")->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TopFloat)->Name("Top10Float")->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TopFloatBruteSort)->Name("Top10FloatBruteSort")->Unit(benchmark::kMicrosecond);

int main(int argc, char** argv) {
  register_clustering();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
