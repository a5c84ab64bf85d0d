// Interval estimates for replicated experiments (docs/DESIGN.md, "Statistics").
//
// Promise: every function is deterministic: the t interval is closed-form; the
// bootstrap draws only from the Rng it is given, in a fixed order, so the same data
// and stream give the same interval on every machine and for any thread count.
#pragma once

#include <cstdint>
#include <vector>

#include "core/rng.h"

namespace amm {

// Arithmetic mean (summed in order); 0 for an empty vector.
double mean_of(const std::vector<double>& v);
// Sample standard deviation (n - 1 in the denominator); 0 when n < 2.
double sample_stddev(const std::vector<double>& v);

// The p-quantile (0 < p < 1) of Student's t distribution with `dof` >= 1 degrees of
// freedom (e.g. p = 0.975, dof = 4 gives 2.776...). Accurate to ~1e-10.
double student_t_quantile(double p, int dof);

struct Interval {
  double mean = 0, lo = 0, hi = 0;
};

// The mean of `v` and its two-sided `level` confidence interval by Student's t with
// n - 1 degrees of freedom; lo = hi = mean when n = 1 (and for an empty vector, all 0).
Interval t_interval(const std::vector<double>& v, double level = 0.95);

// A paired, two-level bootstrap of a mean difference. d[s][e] is the paired difference
// (method minus baseline) of episode e in replicate (seed) s. The statistic is the mean
// over replicates of each replicate's mean over its episodes. A resample draws the
// replicates with replacement and, inside each drawn replicate, its episodes with
// replacement (the pairing is kept: an episode's method and baseline values move
// together). Returns the statistic on the data and the percentile interval
// [(1-level)/2, (1+level)/2] of `resamples` resamples. Replicates must be non-empty.
Interval paired_bootstrap(const std::vector<std::vector<double>>& d, int resamples, Rng& rng, double level = 0.95);

}  // namespace amm
