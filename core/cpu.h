// What the processor can run, and the process-wide switches of the SIMD paths.
//
// Promise: cpu_has_avx2() asks the processor once per call (GCC's __builtin_cpu_supports).
// A SimdSwitch starts on exactly when its path can run here; set(true) turns it on only
// then, set(false) always turns it off; set() returns what the switch was. Reading and
// setting are atomic (tests flip a switch to compare a SIMD path with its portable one).
#pragma once

#include <atomic>

namespace amm {

bool cpu_has_avx2();

class SimdSwitch {
 public:
  explicit SimdSwitch(bool can_run) : can_run_(can_run), on_(can_run) {}
  bool on() const { return on_.load(std::memory_order_relaxed); }
  bool set(bool on) { return on_.exchange(on && can_run_); }

 private:
  const bool can_run_;
  std::atomic<bool> on_;
};

}  // namespace amm
