// Deterministic parallel loops.
//
// Promise: parallel_for(n, threads, fn) calls fn(i) exactly once for each i in [0, n)
// on up to `threads` threads; results must be written to slot i (never accumulated in
// completion order), so the outcome is the same for any thread count. If fn throws, the
// exception of the smallest failing index is rethrown after all threads stop; a
// cancellation request (Ctrl-C) stops the loop and throws Cancelled.
#pragma once

#include <cstddef>
#include <functional>

namespace amm {

class ProgressBar;

// Number of threads to use for a request of `requested` (0 = all hardware threads).
int resolve_threads(int requested);

void parallel_for(std::size_t n, int threads, const std::function<void(std::size_t)>& fn,
                  ProgressBar* progress = nullptr);

}  // namespace amm
