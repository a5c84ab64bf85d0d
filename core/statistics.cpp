#include "core/statistics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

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

double incomplete_beta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  const double front =
      std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x));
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

Interval paired_bootstrap(const std::vector<std::vector<double>>& d, int resamples, Rng& rng, double level) {
  if (d.empty()) throw std::invalid_argument("paired_bootstrap: no replicates");
  for (const auto& r : d)
    if (r.empty()) throw std::invalid_argument("paired_bootstrap: a replicate without episodes");
  if (resamples < 1) throw std::invalid_argument("paired_bootstrap: resamples must be >= 1");
  Interval out;
  std::vector<double> per(d.size());
  for (std::size_t s = 0; s < d.size(); ++s) per[s] = mean_of(d[s]);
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
  std::sort(stats.begin(), stats.end());
  // Percentiles by linear interpolation between order statistics.
  const auto quantile = [&](double q) {
    const double pos = q * static_cast<double>(stats.size() - 1);
    const std::size_t i = static_cast<std::size_t>(std::floor(pos));
    const std::size_t j = std::min(i + 1, stats.size() - 1);
    return stats[i] + (pos - static_cast<double>(i)) * (stats[j] - stats[i]);
  };
  out.lo = quantile((1 - level) / 2);
  out.hi = quantile((1 + level) / 2);
  return out;
}

}  // namespace amm
