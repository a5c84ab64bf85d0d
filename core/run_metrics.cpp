#include "core/run_metrics.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace amm {

namespace {

void check_tasks(const std::vector<std::vector<double>>& scores, const char* what) {
  if (scores.empty()) throw std::invalid_argument(std::string(what) + ": no tasks");
  for (const auto& t : scores)
    if (t.empty()) throw std::invalid_argument(std::string(what) + ": a task without runs");
}

void check_resampling(int resamples, double level, const char* what) {
  if (resamples < 1) throw std::invalid_argument(std::string(what) + ": resamples must be >= 1");
  if (!(level > 0 && level < 1)) throw std::invalid_argument(std::string(what) + ": level must be in (0, 1)");
}

double trimmed_mean(std::vector<double>& pooled) {
  std::sort(pooled.begin(), pooled.end());
  const std::size_t cut = pooled.size() / 4;
  double sum = 0;
  for (std::size_t i = cut; i < pooled.size() - cut; ++i) sum += pooled[i];
  return sum / static_cast<double>(pooled.size() - 2 * cut);
}

// One task's Mann-Whitney statistic: the share of (x, y) pairs with x > y, ties half.
double task_improvement(const std::vector<double>& x, const std::vector<double>& y) {
  double wins = 0;
  for (const double a : x)
    for (const double b : y) wins += a > b ? 1.0 : (a == b ? 0.5 : 0.0);
  return wins / (static_cast<double>(x.size()) * static_cast<double>(y.size()));
}

// A stratified resample of `scores` into `out` (same shape): each task's runs drawn with
// replacement from that task.
void stratified_resample(const std::vector<std::vector<double>>& scores, Rng& rng,
                         std::vector<std::vector<double>>& out) {
  out.resize(scores.size());
  for (std::size_t t = 0; t < scores.size(); ++t) {
    out[t].resize(scores[t].size());
    for (double& v : out[t]) v = scores[t][rng.below(scores[t].size())];
  }
}

Interval percentile(std::vector<double>& stats, double mean, double level, double lo_bound, double hi_bound) {
  Interval out;
  out.mean = mean;
  const double tail = (1 - level) / 2;
  out.lo = std::clamp(interpolated_quantile(stats, tail), lo_bound, hi_bound);
  out.hi = std::clamp(interpolated_quantile(stats, 1 - tail), lo_bound, hi_bound);
  return out;
}

}  // namespace

double interquartile_mean(const std::vector<std::vector<double>>& scores) {
  check_tasks(scores, "interquartile_mean");
  std::vector<double> pooled;
  for (const auto& t : scores) pooled.insert(pooled.end(), t.begin(), t.end());
  return trimmed_mean(pooled);
}

double probability_of_improvement(const std::vector<std::vector<double>>& x,
                                  const std::vector<std::vector<double>>& y) {
  check_tasks(x, "probability_of_improvement");
  check_tasks(y, "probability_of_improvement");
  if (x.size() != y.size())
    throw std::invalid_argument("probability_of_improvement: X and Y have different task counts");
  double sum = 0;
  for (std::size_t t = 0; t < x.size(); ++t) sum += task_improvement(x[t], y[t]);
  return sum / static_cast<double>(x.size());
}

Interval interquartile_mean_interval(const std::vector<std::vector<double>>& scores, int resamples, Rng& rng,
                                     double level) {
  const double mean = interquartile_mean(scores);
  check_resampling(resamples, level, "interquartile_mean_interval");
  double lo = scores.front().front(), hi = lo;
  for (const auto& t : scores)
    for (const double v : t) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  std::vector<double> stats(static_cast<std::size_t>(resamples));
  std::vector<std::vector<double>> drawn;
  for (double& s : stats) {
    stratified_resample(scores, rng, drawn);
    s = interquartile_mean(drawn);
  }
  return percentile(stats, mean, level, lo, hi);
}

Interval probability_of_improvement_interval(const std::vector<std::vector<double>>& x,
                                             const std::vector<std::vector<double>>& y, int resamples, Rng& rng,
                                             double level) {
  const double mean = probability_of_improvement(x, y);
  check_resampling(resamples, level, "probability_of_improvement_interval");
  std::vector<double> stats(static_cast<std::size_t>(resamples));
  std::vector<std::vector<double>> dx, dy;
  for (double& s : stats) {
    stratified_resample(x, rng, dx);
    stratified_resample(y, rng, dy);
    s = probability_of_improvement(dx, dy);
  }
  return percentile(stats, mean, level, 0.0, 1.0);
}

}  // namespace amm
