#include "core/statistics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace amm {

double mean_of(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double sum = 0;
  for (double x : v) sum += x;
  return sum / static_cast<double>(v.size());
}

double sample_stddev(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = mean_of(v);
  double ss = 0;
  for (double x : v) ss += (x - m) * (x - m);
  return std::sqrt(ss / static_cast<double>(v.size() - 1));
}

namespace {

// The continued fraction of the regularized incomplete beta function I_x(a, b), by the
// modified Lentz method; converges quickly for x < (a + 1) / (a + b + 2).
double beta_fraction(double a, double b, double x) {
  constexpr double kTiny = 1e-300;
  const double qab = a + b, qap = a + 1, qam = a - 1;
  double c = 1, d = 1 - qab * x / qap;
  if (std::fabs(d) < kTiny) d = kTiny;
  d = 1 / d;
  double h = d;
  for (int m = 1; m <= 300; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1) < 1e-15) break;
  }
  return h;
}

// log |Gamma(x)| without touching the global `signgam` that std::lgamma writes (a data race
// when intervals are computed on several threads; ThreadSanitizer, .ci/run). The same value.
double log_gamma(double x) {
  int sign = 0;
  return lgamma_r(x, &sign);
}

double incomplete_beta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  const double front = std::exp(log_gamma(a + b) - log_gamma(a) - log_gamma(b) + a * std::log(x) + b * std::log1p(-x));
  if (x < (a + 1) / (a + b + 2)) return front * beta_fraction(a, b, x) / a;
  return 1 - front * beta_fraction(b, a, 1 - x) / b;
}

// P(T <= t) for Student's t with dof degrees of freedom.
double student_t_cdf(double t, int dof) {
  const double v = dof;
  const double tail = 0.5 * incomplete_beta(v / 2, 0.5, v / (v + t * t));
  return t >= 0 ? 1 - tail : tail;
}

}  // namespace

double student_t_quantile(double p, int dof) {
  if (!(p > 0 && p < 1) || dof < 1) throw std::invalid_argument("student_t_quantile: need 0 < p < 1 and dof >= 1");
  if (p == 0.5) return 0;
  if (p < 0.5) return -student_t_quantile(1 - p, dof);
  // Bisection on the monotone CDF: the bracket [0, hi] grows until it holds p.
  double lo = 0, hi = 1;
  while (student_t_cdf(hi, dof) < p) hi *= 2;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * std::max(1.0, hi); ++i) {
    const double mid = 0.5 * (lo + hi);
    (student_t_cdf(mid, dof) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

Interval t_interval(const std::vector<double>& v, double level) {
  Interval out;
  out.mean = mean_of(v);
  out.lo = out.hi = out.mean;
  if (v.size() < 2) return out;
  const double half = student_t_quantile(0.5 + level / 2, static_cast<int>(v.size()) - 1) * sample_stddev(v) /
                      std::sqrt(static_cast<double>(v.size()));
  out.lo = out.mean - half;
  out.hi = out.mean + half;
  return out;
}

double interpolated_quantile(std::vector<double>& v, double q) {
  if (v.empty()) return NAN;
  const double pos = std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(pos));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(i), v.end());
  const double a = v[i];
  if (i + 1 >= v.size()) return a;
  // Everything after position i is >= a; the smallest of it is order statistic i + 1.
  const double b = *std::min_element(v.begin() + static_cast<std::ptrdiff_t>(i) + 1, v.end());
  return std::clamp(a + (pos - static_cast<double>(i)) * (b - a), a, b);
}

namespace {

void check_level(double level, const char* who) {
  if (!(level > 0 && level < 1)) throw std::invalid_argument(std::string(who) + ": need 0 < level < 1");
}

// The interval between the tail- and (1 - tail)-quantiles of the resampled statistics,
// kept within [lo_bound, hi_bound] (the data's range: the last bit of rounding in a
// resample's sum cannot leave it).
void percentile_interval(std::vector<double>& stats, double tail, double lo_bound, double hi_bound, Interval& out) {
  out.lo = std::clamp(interpolated_quantile(stats, tail), lo_bound, hi_bound);
  out.hi = std::clamp(interpolated_quantile(stats, 1 - tail), lo_bound, hi_bound);
}

}  // namespace

double expanded_tail(int n, double level) {
  if (n < 2) throw std::invalid_argument("expanded_tail: need n >= 2");
  check_level(level, "expanded_tail");
  const double z = std::sqrt(static_cast<double>(n) / (n - 1)) * student_t_quantile(0.5 + level / 2, n - 1);
  return 0.5 * std::erfc(z / std::sqrt(2.0));  // Phi(-z)
}

std::vector<Interval> replicate_bootstrap(const std::vector<std::vector<double>>& values, int resamples, Rng& rng,
                                          double level) {
  if (values.empty()) throw std::invalid_argument("replicate_bootstrap: no replicates");
  const std::size_t n = values.size(), m = values.front().size();
  for (const auto& r : values)
    if (r.size() != m) throw std::invalid_argument("replicate_bootstrap: replicates of different lengths");
  if (resamples < 1) throw std::invalid_argument("replicate_bootstrap: resamples must be >= 1");
  check_level(level, "replicate_bootstrap");
  std::vector<Interval> out(m);
  std::vector<double> column(n);
  for (std::size_t j = 0; j < m; ++j) {
    for (std::size_t k = 0; k < n; ++k) column[k] = values[k][j];
    out[j].mean = mean_of(column);
    out[j].lo = out[j].hi = out[j].mean;
  }
  if (n == 1) return out;
  const double tail = expanded_tail(static_cast<int>(n), level);
  // One draw of replicate indices per resample and slot, shared by every statistic.
  const std::size_t draws = static_cast<std::size_t>(resamples) * n;
  std::vector<std::uint32_t> drawn(draws);
  for (std::uint32_t& i : drawn) i = static_cast<std::uint32_t>(rng.below(n));
  std::vector<double> stats(static_cast<std::size_t>(resamples));
  for (std::size_t j = 0; j < m; ++j) {
    double lo = values[0][j], hi = lo;
    for (std::size_t k = 1; k < n; ++k) {
      lo = std::min(lo, values[k][j]);
      hi = std::max(hi, values[k][j]);
    }
    for (std::size_t b = 0; b < stats.size(); ++b) {
      double sum = 0;
      for (std::size_t k = 0; k < n; ++k) sum += values[drawn[b * n + k]][j];
      stats[b] = sum / static_cast<double>(n);
    }
    percentile_interval(stats, tail, lo, hi, out[j]);
  }
  return out;
}

Interval paired_bootstrap(const std::vector<std::vector<double>>& d, int resamples, Rng& rng, double level) {
  if (d.empty()) throw std::invalid_argument("paired_bootstrap: no replicates");
  for (const auto& r : d)
    if (r.empty()) throw std::invalid_argument("paired_bootstrap: a replicate without episodes");
  if (resamples < 1) throw std::invalid_argument("paired_bootstrap: resamples must be >= 1");
  check_level(level, "paired_bootstrap");
  Interval out;
  std::vector<double> per(d.size());
  double lo = d.front().front(), hi = lo;
  for (std::size_t s = 0; s < d.size(); ++s) {
    per[s] = mean_of(d[s]);
    for (double x : d[s]) {
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  }
  out.mean = mean_of(per);
  std::vector<double> stats(static_cast<std::size_t>(resamples));
  const std::uint64_t n = d.size();
  for (int b = 0; b < resamples; ++b) {
    double total = 0;
    for (std::uint64_t i = 0; i < n; ++i) {
      const std::vector<double>& r = d[rng.below(n)];
      const std::uint64_t m = r.size();
      double sum = 0;
      for (std::uint64_t j = 0; j < m; ++j) sum += r[rng.below(m)];
      total += sum / static_cast<double>(m);
    }
    stats[static_cast<std::size_t>(b)] = total / static_cast<double>(n);
  }
  percentile_interval(stats, (1 - level) / 2, lo, hi, out);
  return out;
}

}  // namespace amm
