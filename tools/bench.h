// `amm bench`: measurements that print ratios against a baseline measured in the same run.
#pragma once

#include <string>

namespace amm {

struct BenchOptions {
  std::string scenario;  // empty: the paper-scale layouts built in
  int scans = 2000;      // scans per layout and implementation
  int episodes = 200;    // random-policy episodes for steps per second
  std::string pole_csv;  // optional real map (file layout) to include
};

int run_bench(const BenchOptions& options);

}  // namespace amm
