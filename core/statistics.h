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

// The expanded percentile bootstrap of a mean over replicates (Hesterberg 2015), for
// many statistics at once. values[k][j] is replicate k's value of statistic j (e.g. a
// curve's step j); every replicate has the same number of statistics. A resample draws
// n = values.size() replicates with replacement, once for all j (a resample is a set of
// whole replicates, so the steps of a curve move together), and takes each statistic's
// mean over the drawn replicates. Returns per j the mean over the data's replicates and
// the interval between the a- and (1 - a)-quantiles of `resamples` resamples (linear
// interpolation between order statistics), a = expanded_tail(n, level): the plain
// percentile interval, (1 - level) / 2, covers too rarely with few replicates (measured
// in docs/DESIGN.md, "Statistics"). Every lo and hi lies within [min_k, max_k] of
// values[k][j]: an interval of percentages stays in [0, 100]. With n = 1 there is no
// interval (lo = hi = mean, and no draw is made); callers say "n = 1, no interval".
// Otherwise draws n * resamples integers below n from `rng`, resample by resample.
std::vector<Interval> replicate_bootstrap(const std::vector<std::vector<double>>& values, int resamples, Rng& rng,
                                          double level = 0.95);

// The tail a of the expanded percentile interval of n >= 2 values: Phi(-sqrt(n / (n - 1))
// t), t the (1 + level) / 2 quantile of Student's t with n - 1 degrees of freedom, so
// that a normal sample's interval is as wide as its t interval (e.g. n = 5: 0.00095).
double expanded_tail(int n, double level = 0.95);

// The q-quantile (0 <= q <= 1) of `v` by linear interpolation between order statistics
// (v is reordered; the result lies within [min, max] of v). NaN for an empty vector.
double interpolated_quantile(std::vector<double>& v, double q);

// A paired, two-level bootstrap of a mean difference. d[s][e] is the paired difference
// (method minus baseline) of episode e in replicate (seed) s. The statistic is the mean
// over replicates of each replicate's mean over its episodes. A resample draws the
// replicates with replacement and, inside each drawn replicate, its episodes with
// replacement (the pairing is kept: an episode's method and baseline values move
// together). Returns the statistic on the data and the percentile interval
// [(1-level)/2, (1+level)/2] of `resamples` resamples. Replicates must be non-empty.
// Every lo and hi lies within [min, max] of d's values: differences of percentages
// stay in [-100, 100].
Interval paired_bootstrap(const std::vector<std::vector<double>>& d, int resamples, Rng& rng, double level = 0.95);

}  // namespace amm
