// `amm bench`: measurements that print ratios against a baseline measured in the same run.
#pragma once

#include <string>

namespace amm {

struct BenchOptions {
  std::string scenario;       // empty: the paper-scale layouts built in
  int scans = 2000;           // scans per layout and implementation
  int episodes = 200;         // random-policy episodes for steps per second
  std::string pole_csv;       // optional real map (file layout) to include
  bool localization = false;  // measure the step localizer (its fast paths against the full search) instead
  int noisy_episodes = 0;     // --localization: also this many episodes with odometry noise
  int threads = 1;            // --localization: test episodes run on this many threads (0 = all cores)
};

int run_bench(const BenchOptions& options);
// `amm bench --localization`: random-policy test episodes of the paper's road (whole local
// map, 2 dummy maps), each step localized by the reference (every map searched, no floor)
// and by each fast path (tracking, the rival bound, both) on the same episode and Rng
// stream; prints times, ratios and the agreement (docs/PERFORMANCE.md).
int run_localization_bench(const BenchOptions& options);

}  // namespace amm
