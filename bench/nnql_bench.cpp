// Google Benchmark: exact radius queries of the NNQL memories, fast engine against brute
// force on the same data in the same run, at 10^5 and 10^6 stored items.
//
// Data: n/20 random base codes, each stored item a base with 0-3 random bit flips (the
// LMD codes of an experiment cluster like this); RRFs are the top-10 of rankings over
// 10,000 classes, each a base ranking (n/20 bases) with a few swaps among its first 12
// places. Queries are drawn the same way, so a query has some tens of neighbours within
// radius 2 at any n (a memory of distinct states does not hold hundreds of near copies
// of one state; with a fixed number of bases the answers themselves grow with n). The
// 50-class runs draw the base rankings from 50 classes, as the scenarios' vpr.classes.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <ctime>
#include <map>
#include <memory>

#include "core/rng.h"
#include "learning/nnql.h"
#include "learning/state_index.h"

using namespace amm;

namespace {

std::uint64_t near_code(const std::vector<std::uint64_t>& bases, Rng& rng) {
  std::uint64_t c = bases[rng.below(bases.size())];
  const int flips = static_cast<int>(rng.below(4));
  for (int i = 0; i < flips; ++i) c ^= 1ULL << rng.below(64);
  return c;
}

Rrf near_rrf(const std::vector<std::vector<std::int32_t>>& bases, Rng& rng) {
  std::vector<std::int32_t> r = bases[rng.below(bases.size())];
  const int swaps = static_cast<int>(rng.below(3));
  for (int s = 0; s < swaps; ++s) std::swap(r[rng.below(12)], r[rng.below(12)]);
  r.resize(10);
  return make_rrf(r);
}

// The n base codes of the data, drawn from `rng` (queries draw from the same bases).
std::vector<std::uint64_t> code_bases(Rng& rng, std::size_t n) {
  std::vector<std::uint64_t> bases(n / 20);
  for (auto& b : bases) b = rng.next_u64();
  return bases;
}

// The index that fill(index, n) fills with n items, built once per (call site, n, classes).
template <class Index, class Fill>
Index& cached_index(std::size_t n, Fill fill, int classes = 0) {
  static std::map<std::pair<std::size_t, int>, std::unique_ptr<Index>> cache;
  auto& slot = cache[{n, classes}];
  if (!slot) {
    slot = std::make_unique<Index>();
    fill(*slot, n);
  }
  return *slot;
}

template <class Index>
Index& code_index(std::size_t n) {
  return cached_index<Index>(n, [](Index& index, std::size_t size) {
    Rng rng(1);
    const std::vector<std::uint64_t> bases = code_bases(rng, size);
    for (std::size_t i = 0; i < size; ++i) index.add(near_code(bases, rng));
  });
}

template <class Index>
void BM_CodeQuery(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const Index& index = code_index<Index>(n);
  Rng rng(1);  // the same bases as the data
  const std::vector<std::uint64_t> bases = code_bases(rng, n);
  Rng q(7);
  std::vector<std::int32_t> out;
  std::size_t found = 0;
  for (auto _ : state) {
    index.query(near_code(bases, q), 2, out);
    found += out.size();
  }
  state.counters["neighbours"] = benchmark::Counter(static_cast<double>(found), benchmark::Counter::kAvgIterations);
  state.counters["bytes_per_item"] = static_cast<double>(index.bytes()) / static_cast<double>(n);
}

// n/20 base rankings (12 classes each) over `classes` classes: 10,000 (the paper's
// codebook) or 50 (the scenarios' vpr.classes, where every item holds a fifth of the
// classes and a query has hundreds of neighbours).
std::vector<std::vector<std::int32_t>> rrf_bases(std::size_t n, int classes = 10000) {
  Rng rng(2);
  std::vector<std::vector<std::int32_t>> bases(n / 20);
  for (auto& b : bases) {
    while (b.size() < 12) {
      const auto c = static_cast<std::int32_t>(rng.below(static_cast<std::uint64_t>(classes)));
      if (std::find(b.begin(), b.end(), c) == b.end()) b.push_back(c);
    }
  }
  return bases;
}

template <class Index>
Index& rrf_index(std::size_t n, int classes = 10000) {
  return cached_index<Index>(
      n,
      [classes](Index& index, std::size_t size) {
        const auto bases = rrf_bases(size, classes);
        Rng rng(3);
        for (std::size_t i = 0; i < size; ++i) index.add(near_rrf(bases, rng));
      },
      classes);
}

template <class Index>
void BM_RrfQuery(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const Index& index = rrf_index<Index>(n);
  const auto bases = rrf_bases(n);
  Rng q(8);
  std::vector<std::int32_t> out;
  std::size_t found = 0;
  for (auto _ : state) {
    index.query(near_rrf(bases, q), 2 * kRrfUnit, out);
    found += out.size();
  }
  state.counters["neighbours"] = benchmark::Counter(static_cast<double>(found), benchmark::Counter::kAvgIterations);
  state.counters["bytes_per_item"] = static_cast<double>(index.bytes()) / static_cast<double>(n);
}

// The three RRF engines on the same queries in the same run: each engine answers the
// whole query set in turn (so one engine's reads do not evict another's working set
// within a query), timed in thread CPU time; the counters give the mean per query, the
// ratios, and the run fails if the engines disagree on any answer.
double thread_cpu_us() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) * 1e-3;
}

// `count` query states near the bases (the same fixed stream for every benchmark).
std::vector<Rrf> near_queries(const std::vector<std::vector<std::int32_t>>& bases, int count) {
  Rng q(8);
  std::vector<Rrf> out;
  for (int i = 0; i < count; ++i) out.push_back(near_rrf(bases, q));
  return out;
}

void BM_RrfCompare(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const int classes = state.range(1) > 0 ? static_cast<int>(state.range(1)) : 10000;
  const auto& brute = rrf_index<BruteForceRrfIndex>(n, classes);
  const auto& lists = rrf_index<ClassListRrfIndex>(n, classes);
  const auto& inv = rrf_index<InvertedRrfIndex>(n, classes);
  const std::vector<Rrf> queries = near_queries(rrf_bases(n, classes), 50);
  std::vector<std::vector<std::int32_t>> a(queries.size()), b(queries.size()), c(queries.size());
  double t_brute = 0, t_lists = 0, t_inv = 0;
  auto run = [&](const RrfIndex& index, std::vector<std::vector<std::int32_t>>& out) {
    const double t0 = thread_cpu_us();
    for (std::size_t i = 0; i < queries.size(); ++i) index.query(queries[i], 2 * kRrfUnit, out[i]);
    return thread_cpu_us() - t0;
  };
  run(lists, b);  // warm-up, untimed (the first query on a thread also builds its plan)
  run(inv, c);
  std::size_t runs = 0;
  for (auto _ : state) {
    t_brute += run(brute, a);
    for (int rep = 0; rep < 10; ++rep) t_lists += run(lists, b);
    for (int rep = 0; rep < 10; ++rep) t_inv += run(inv, c);
    if (a != b || a != c) state.SkipWithError("engines disagree");
    runs += queries.size();
  }
  const double r = static_cast<double>(runs);
  state.counters["brute_us"] = t_brute / r;
  state.counters["classlists_us"] = t_lists / (10 * r);
  state.counters["rank_pairs_us"] = t_inv / (10 * r);
  state.counters["x_vs_brute"] = t_brute * 10 / t_inv;
  state.counters["x_vs_classlists"] = t_lists / t_inv;
  state.counters["bytes_item_classlists"] = static_cast<double>(lists.bytes()) / static_cast<double>(n);
  state.counters["bytes_item_rank_pairs"] = static_cast<double>(inv.bytes()) / static_cast<double>(n);
  std::size_t found = 0;
  for (const auto& v : c) found += v.size();
  state.counters["neighbours"] = static_cast<double>(found) / static_cast<double>(queries.size());
}

// What the neighbour cache does on a repeat: test the last 256 items appended, by
// l1_units on the stored states (RrfIndex's linear path, which the cache used before) and
// from InvertedRrfIndex's rows against the query's table, on the same queries in the
// same run; fails if the two disagree.
void BM_RrfAppendedCompare(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const int classes = static_cast<int>(state.range(1));
  const auto& brute = rrf_index<BruteForceRrfIndex>(n, classes);
  const auto& inv = rrf_index<InvertedRrfIndex>(n, classes);
  const std::vector<Rrf> queries = near_queries(rrf_bases(n, classes), 200);
  const auto first = static_cast<std::int32_t>(n - std::min<std::size_t>(n, 256));
  std::vector<std::vector<std::int32_t>> a(queries.size()), b(queries.size());
  auto run = [&](const RrfIndex& index, std::vector<std::vector<std::int32_t>>& out) {
    const double t0 = thread_cpu_us();
    for (std::size_t i = 0; i < queries.size(); ++i) {
      out[i].clear();
      index.query_from(queries[i], 2 * kRrfUnit, first, out[i]);
    }
    return thread_cpu_us() - t0;
  };
  run(inv, b);  // warm-up
  double t_l1 = 0, t_rows = 0;
  for (auto _ : state) {
    for (int rep = 0; rep < 10; ++rep) t_l1 += run(brute, a);
    for (int rep = 0; rep < 10; ++rep) t_rows += run(inv, b);
    if (a != b) state.SkipWithError("query_from paths disagree");
  }
  const double r = 10.0 * static_cast<double>(state.iterations()) * static_cast<double>(queries.size());
  state.counters["l1_units_us"] = t_l1 / r;
  state.counters["rows_us"] = t_rows / r;
  state.counters["x_rows_vs_l1"] = t_l1 / t_rows;
}

}  // namespace

BENCHMARK(BM_CodeQuery<BruteForceCodeIndex>)
    ->Name("CodeRadius2/BruteForce")
    ->Arg(100000)
    ->Arg(1000000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CodeQuery<MultiIndexCodeIndex>)
    ->Name("CodeRadius2/MultiIndexHash")
    ->Arg(100000)
    ->Arg(1000000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RrfQuery<BruteForceRrfIndex>)
    ->Name("RrfL1le2/BruteForce")
    ->Arg(100000)
    ->Arg(1000000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RrfQuery<ClassListRrfIndex>)
    ->Name("RrfL1le2/ClassLists")
    ->Arg(100000)
    ->Arg(1000000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RrfQuery<InvertedRrfIndex>)
    ->Name("RrfL1le2/RankPairLists")
    ->Arg(100000)
    ->Arg(1000000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RrfCompare)
    ->Name("RrfL1le2/SameQueries")
    ->Args({10000, 0})
    ->Args({100000, 0})
    ->Args({1000000, 0})
    ->Iterations(1)
    ->Unit(benchmark::kMicrosecond);
// 50 classes: one action memory at the end of paper-scale training (~3,000 items) and a
// whole memory's distinct states (~55,000).
BENCHMARK(BM_RrfCompare)
    ->Name("RrfL1le2/SameQueries50Classes")
    ->Args({3000, 50})
    ->Args({55000, 50})
    ->Iterations(1)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RrfAppendedCompare)
    ->Name("RrfL1le2/Last256Appended50Classes")
    ->Args({3000, 50})
    ->Iterations(3)
    ->Unit(benchmark::kMicrosecond);
// Q-learning steps with the neighbour-list cache against asking the index every step, on
// the same stream: 16 actions, states a random walk over codes with 14 bits in play
// (Hamming rho = 2), so states recur as in training with coarse place classes.
// items_per_second counts training steps (choose + update).
void BM_NnqlTraining(benchmark::State& state) {
  const bool cached = state.range(0) != 0;
  const int episodes = 100, steps = 100, actions = 16;
  for (auto _ : state) {
    NnqlDef def;
    NnqlPlanner p("walk", def, StateKind::Code, actions, nullptr);
    NeighbourCacheDef cache;
    cache.enabled = cached;
    p.set_neighbour_cache(cache);
    Rng rng(3);
    std::vector<std::uint8_t> exec(static_cast<std::size_t>(actions), 1);
    for (int e = 0; e < episodes; ++e) {
      p.set_training(true, e);
      p.begin_episode();
      std::uint64_t code = 0;
      for (int t = 1; t <= steps; ++t) {
        PlanContext ctx;
        ctx.step = t;
        ctx.executable = &exec;
        ctx.executable_count = actions;
        ctx.code = code;
        const int a = p.choose(ctx, rng);
        code ^= 1ULL << ((static_cast<std::uint64_t>(a) + rng.below(5)) % 14);
        p.observe(a, static_cast<double>((code >> (a % 14)) & 1));
      }
      p.end_episode();
    }
    benchmark::DoNotOptimize(p.memory().items());
  }
  state.SetItemsProcessed(state.iterations() * episodes * steps);
}

BENCHMARK(BM_NnqlTraining)->Name("NnqlTraining/IndexEveryStep")->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NnqlTraining)->Name("NnqlTraining/NeighbourCache")->Arg(1)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
