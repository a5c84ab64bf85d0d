// Aggregate metrics over runs of several tasks, as rliable reports them (Agarwal et al.,
// "Deep RL at the edge of the statistical precipice", 2021): the interquartile mean and
// the probability of improvement, each with a stratified bootstrap interval.
//
// Promise: scores[t][r] is task t's run r (here: a layout's replicate); every task has at
// least one run. The interquartile mean pools every run of every task, sorts them and
// averages what is left after floor(N / 4) are cut from each end (N pooled runs; rliable's
// trim_mean(0.25)); a cut of a whole run at each end, never a fraction of one. The
// probability of improvement P(X > Y) is, per task, the Mann-Whitney statistic over all
// pairs of X's and Y's runs (1 when x > y, 1/2 when equal), averaged over the tasks; X and
// Y have the same tasks, not necessarily the same run counts. A stratified bootstrap
// resample draws, task by task, as many runs as the task has, with replacement, from that
// task alone (for P(X > Y), X's and Y's runs are drawn independently, as rliable does);
// the interval is the plain percentile interval [(1 - level) / 2, (1 + level) / 2] of
// `resamples` resamples (linear interpolation between order statistics), clamped to the
// range the statistic can take on the data. Deterministic: draws only from `rng`, in a
// fixed order. std::invalid_argument for empty tasks, a task without runs, mismatched task
// counts, resamples < 1 or a level outside (0, 1).
#pragma once

#include <vector>

#include "core/rng.h"
#include "core/statistics.h"

namespace amm {

double interquartile_mean(const std::vector<std::vector<double>>& scores);
double probability_of_improvement(const std::vector<std::vector<double>>& x, const std::vector<std::vector<double>>& y);

Interval interquartile_mean_interval(const std::vector<std::vector<double>>& scores, int resamples, Rng& rng,
                                     double level = 0.95);
Interval probability_of_improvement_interval(const std::vector<std::vector<double>>& x,
                                             const std::vector<std::vector<double>>& y, int resamples, Rng& rng,
                                             double level = 0.95);

}  // namespace amm
