#include "core/statistics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.h"

using namespace amm;

TEST(Statistics, StudentTQuantilesMatchTables) {
  // Two-sided 95 % critical values from standard tables.
  EXPECT_NEAR(student_t_quantile(0.975, 1), 12.7062047, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 2), 4.3026527, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 4), 2.7764451, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 10), 2.2281389, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 30), 2.0422725, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 100), 1.9839715, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.995, 5), 4.0321430, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.025, 4), -2.7764451, 1e-6);
  EXPECT_EQ(student_t_quantile(0.5, 7), 0.0);
  EXPECT_THROW(student_t_quantile(1.0, 3), std::invalid_argument);
  EXPECT_THROW(student_t_quantile(0.9, 0), std::invalid_argument);
}

TEST(Statistics, TIntervalMatchesAHandComputation) {
  // {1,2,3,4,5}: mean 3, s = sqrt(2.5), half width = t(0.975, 4) * s / sqrt(5).
  const Interval i = t_interval({1, 2, 3, 4, 5});
  const double half = 2.7764451051977987 * std::sqrt(2.5) / std::sqrt(5.0);
  EXPECT_DOUBLE_EQ(i.mean, 3.0);
  EXPECT_NEAR(i.lo, 3.0 - half, 1e-9);
  EXPECT_NEAR(i.hi, 3.0 + half, 1e-9);
  // One replicate: no spread to estimate, the interval is the point.
  const Interval one = t_interval({42.5});
  EXPECT_EQ(one.mean, 42.5);
  EXPECT_EQ(one.lo, 42.5);
  EXPECT_EQ(one.hi, 42.5);
  const Interval same = t_interval({7, 7, 7});
  EXPECT_EQ(same.lo, 7.0);
  EXPECT_EQ(same.hi, 7.0);
}

TEST(Statistics, BootstrapIsDeterministicAndBracketsTheMean) {
  std::vector<std::vector<double>> d(3);
  Rng data(5);
  for (auto& r : d)
    for (int e = 0; e < 40; ++e) r.push_back(data.normal(1.0, 2.0));
  Rng a = Rng::stream(9, "bootstrap", 0), b = Rng::stream(9, "bootstrap", 0), c = Rng::stream(10, "bootstrap", 0);
  const Interval x = paired_bootstrap(d, 2000, a), y = paired_bootstrap(d, 2000, b), z = paired_bootstrap(d, 2000, c);
  EXPECT_EQ(x.lo, y.lo);
  EXPECT_EQ(x.hi, y.hi);
  EXPECT_NE(x.lo, z.lo);
  EXPECT_EQ(x.mean, z.mean);  // the statistic itself needs no draws
  EXPECT_LT(x.lo, x.mean);
  EXPECT_GT(x.hi, x.mean);
  // The statistic: mean over replicates of per-replicate means.
  double expect = 0;
  for (const auto& r : d) expect += mean_of(r) / 3.0;
  EXPECT_NEAR(x.mean, expect, 1e-12);
}

TEST(Statistics, BootstrapOfConstantDifferencesIsAPoint) {
  const std::vector<std::vector<double>> d{{2, 2, 2}, {2, 2}};
  Rng rng(1);
  const Interval i = paired_bootstrap(d, 500, rng);
  EXPECT_EQ(i.mean, 2.0);
  EXPECT_EQ(i.lo, 2.0);
  EXPECT_EQ(i.hi, 2.0);
}

TEST(Statistics, BootstrapCoversTheTrueMeanAboutAsOftenAsItShould) {
  // 200 data sets with true mean 0: a 95 % interval should miss about 10 of them.
  int misses = 0;
  for (int k = 0; k < 200; ++k) {
    Rng data = Rng::stream(77, "coverage", static_cast<std::uint64_t>(k));
    std::vector<std::vector<double>> d(1);
    for (int e = 0; e < 60; ++e) d[0].push_back(data.normal(0.0, 1.0));
    Rng rng = Rng::stream(78, "coverage", static_cast<std::uint64_t>(k));
    const Interval i = paired_bootstrap(d, 400, rng);
    misses += (i.lo > 0 || i.hi < 0);
  }
  EXPECT_GE(misses, 2);
  EXPECT_LE(misses, 25);
}

TEST(Statistics, BootstrapRefusesEmptyInput) {
  Rng rng(1);
  EXPECT_THROW(paired_bootstrap({}, 100, rng), std::invalid_argument);
  EXPECT_THROW(paired_bootstrap({{1.0}, {}}, 100, rng), std::invalid_argument);
}

// ---------------------------------------------------------------------------------
// The percentile bootstrap over replicates (curves.csv) and the quantile it reads.

namespace {

// Plain reference: sort, then interpolate between order statistics.
double sorted_quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(pos));
  const std::size_t j = std::min(i + 1, v.size() - 1);
  return v[i] + (pos - static_cast<double>(i)) * (v[j] - v[i]);
}

// Plain reference of replicate_bootstrap(): the same draws (resample-major, one per
// slot), each statistic resampled on its own and its sorted resamples read at the tail a.
std::vector<Interval> reference_replicate_bootstrap(const std::vector<std::vector<double>>& values, int resamples,
                                                    Rng rng, double a) {
  const std::size_t n = values.size(), m = values.front().size();
  std::vector<std::vector<std::size_t>> drawn(static_cast<std::size_t>(resamples), std::vector<std::size_t>(n));
  for (auto& r : drawn)
    for (auto& i : r) i = rng.below(n);
  std::vector<Interval> out(m);
  for (std::size_t j = 0; j < m; ++j) {
    double sum = 0;
    for (std::size_t k = 0; k < n; ++k) sum += values[k][j];
    out[j].mean = sum / static_cast<double>(n);
    std::vector<double> stats;
    for (const auto& r : drawn) {
      double s = 0;
      for (std::size_t i : r) s += values[i][j];
      stats.push_back(s / static_cast<double>(n));
    }
    out[j].lo = sorted_quantile(stats, a);
    out[j].hi = sorted_quantile(stats, 1 - a);
  }
  return out;
}

}  // namespace

TEST(Statistics, InterpolatedQuantileEqualsTheSortedReference) {
  Rng data(3);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<double> v;
    const int size = 1 + static_cast<int>(data.below(300));
    for (int i = 0; i < size; ++i) v.push_back(trial % 3 == 0 ? static_cast<double>(data.below(5)) : data.normal());
    for (double q : {0.0, 0.025, 0.1, 0.5, 0.9, 0.975, 1.0}) {
      std::vector<double> w = v;
      EXPECT_DOUBLE_EQ(interpolated_quantile(w, q), sorted_quantile(v, q)) << "size " << size << " q " << q;
    }
  }
  std::vector<double> one{4.0}, none;
  EXPECT_EQ(interpolated_quantile(one, 0.975), 4.0);
  EXPECT_TRUE(std::isnan(interpolated_quantile(none, 0.5)));
}

TEST(Statistics, ReplicateBootstrapEqualsThePlainReference) {
  // 5 replicates, 40 "steps" of percentages.
  std::vector<std::vector<double>> values(5);
  Rng data(11);
  for (auto& r : values)
    for (int t = 0; t < 40; ++t) r.push_back(std::min(100.0, std::max(0.0, 60.0 + t + data.normal(0, 15))));
  const Rng start = Rng::stream(4, "bootstrap-curves/test", 0);
  Rng rng = start;
  const std::vector<Interval> got = replicate_bootstrap(values, 3000, rng);
  // The expanded tail for n = 5 by hand: Phi(-sqrt(5/4) t(0.975, 4)), t from tables.
  const double a = 0.5 * std::erfc(std::sqrt(5.0 / 4.0) * 2.7764451051977987 / std::sqrt(2.0));
  const std::vector<Interval> want = reference_replicate_bootstrap(values, 3000, start, a);
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t j = 0; j < got.size(); ++j) {
    EXPECT_DOUBLE_EQ(got[j].mean, want[j].mean) << j;
    // The tail's t quantile is computed to ~1e-10, not tabled: the ends agree to 1e-9.
    EXPECT_NEAR(got[j].lo, want[j].lo, 1e-9) << j;
    EXPECT_NEAR(got[j].hi, want[j].hi, 1e-9) << j;
    EXPECT_LE(got[j].lo, got[j].hi);
    EXPECT_GE(got[j].lo, 0.0);
    EXPECT_LE(got[j].hi, 100.0);
  }
  // The same stream gives the same bytes; another stream other intervals, the same means.
  Rng again = start, other = Rng::stream(5, "bootstrap-curves/test", 0);
  const std::vector<Interval> same = replicate_bootstrap(values, 3000, again);
  const std::vector<Interval> diff = replicate_bootstrap(values, 3000, other);
  int differ = 0;  // five replicates' resample means take few values: many ends agree
  for (std::size_t j = 0; j < got.size(); ++j) {
    EXPECT_EQ(same[j].lo, got[j].lo);
    EXPECT_EQ(same[j].hi, got[j].hi);
    EXPECT_EQ(diff[j].mean, got[j].mean);
    differ += diff[j].lo != got[j].lo || diff[j].hi != got[j].hi;
  }
  EXPECT_GT(differ, 0);
}

TEST(Statistics, ExpandedTailMatchesAHandComputation) {
  // Phi(-sqrt(n/(n-1)) t(0.975, n-1)), computed outside amm.
  EXPECT_NEAR(expanded_tail(5), 0.000954100552, 1e-9);
  EXPECT_NEAR(expanded_tail(6), 0.002431803166, 1e-9);
  EXPECT_NEAR(expanded_tail(10), 0.008550639026, 1e-9);
  EXPECT_LT(expanded_tail(2), 1e-20);      // two replicates: the ends are their two values
  EXPECT_GT(expanded_tail(1000), 0.0245);  // tends to the plain (1 - level) / 2
  EXPECT_LT(expanded_tail(1000), 0.025);
  EXPECT_THROW(expanded_tail(1), std::invalid_argument);
}

TEST(Statistics, ReplicateBootstrapApproachesTheExactBootstrapDistribution) {
  // n = 6 replicates: the exact bootstrap distribution of the mean puts 1/6^6 on each
  // index tuple. The Monte Carlo interval's ends lie between its quantiles at 0.8 a and
  // 1.25 a (and 1 - those), a = expanded_tail(6) = 0.00243.
  const std::vector<double> x{12.5, 40.0, 47.5, 55.0, 71.25, 90.0};
  std::vector<double> exact;
  for (int i = 0; i < 46656; ++i) {
    double sum = 0;
    for (int d = 0, r = i; d < 6; ++d, r /= 6) sum += x[static_cast<std::size_t>(r % 6)];
    exact.push_back(sum / 6);
  }
  std::vector<std::vector<double>> values;
  for (double v : x) values.push_back({v});
  Rng rng = Rng::stream(1, "exact-bootstrap", 0);
  const Interval i = replicate_bootstrap(values, 200000, rng).front();
  const double a = 0.002431803166;
  EXPECT_NEAR(i.mean, 52.708333333333336, 1e-12);
  EXPECT_GE(i.lo, sorted_quantile(exact, 0.8 * a));
  EXPECT_LE(i.lo, sorted_quantile(exact, 1.25 * a));
  EXPECT_GE(i.hi, sorted_quantile(exact, 1 - 1.25 * a));
  EXPECT_LE(i.hi, sorted_quantile(exact, 1 - 0.8 * a));
}

TEST(Statistics, ReplicateBootstrapCoversAboutAsOftenAsItShould) {
  // 400 data sets of 5 replicates, each the % of 20 episodes that succeed with p = 0.8
  // (true mean 80). Measured on 4,000 such sets with 2,000 resamples: the expanded
  // interval misses 7.2 %, the plain percentile interval 14.4 %, Student's t 5.3 %.
  int misses = 0;
  for (int k = 0; k < 400; ++k) {
    Rng data = Rng::stream(91, "coverage", static_cast<std::uint64_t>(k));
    std::vector<std::vector<double>> values(5);
    for (auto& r : values) {
      int ok = 0;
      for (int e = 0; e < 20; ++e) ok += data.bernoulli(0.8);
      r.push_back(5.0 * ok);
    }
    Rng rng = Rng::stream(92, "coverage", static_cast<std::uint64_t>(k));
    const Interval i = replicate_bootstrap(values, 2000, rng).front();
    misses += (i.lo > 80.0 || i.hi < 80.0);
  }
  EXPECT_GE(misses, 12);
  EXPECT_LE(misses, 48);
}

TEST(Statistics, ReplicateBootstrapEdgeCases) {
  // One replicate: no interval (lo = hi = mean) and no draw from the stream.
  Rng rng(8), untouched(8);
  const std::vector<Interval> one = replicate_bootstrap({{41.34, 100.0, 0.0}}, 1000, rng);
  EXPECT_EQ(one[0].mean, 41.34);
  EXPECT_EQ(one[0].lo, 41.34);
  EXPECT_EQ(one[0].hi, 41.34);
  EXPECT_EQ(one[1].hi, 100.0);
  EXPECT_EQ(rng.next_u64(), untouched.next_u64());
  // All replicates equal (0, 100 and in between): a point, exactly.
  const std::vector<Interval> equal =
      replicate_bootstrap({{0, 100, 41.34}, {0, 100, 41.34}, {0, 100, 41.34}}, 1000, rng);
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_EQ(equal[j].lo, equal[j].mean) << j;
    EXPECT_EQ(equal[j].hi, equal[j].mean) << j;
  }
  EXPECT_EQ(equal[0].mean, 0.0);
  EXPECT_EQ(equal[1].mean, 100.0);
  EXPECT_EQ(equal[2].mean, 41.34);
  // Near the bound: Student's t runs past 100 (the "88.52 [60.35, 116.69]"
  // kind), the bootstrap cannot.
  const std::vector<double> high{100, 100, 100, 100, 42.6};
  const Interval t = t_interval(high);
  EXPECT_GT(t.hi, 100.0);
  std::vector<std::vector<double>> rows;
  for (double v : high) rows.push_back({v, 100.0 - v});
  const std::vector<Interval> b = replicate_bootstrap(rows, 10000, rng);
  EXPECT_NEAR(b[0].mean, t.mean, 1e-12);
  EXPECT_EQ(b[0].hi, 100.0);
  EXPECT_GE(b[0].lo, 42.6);
  EXPECT_LT(b[0].lo, b[0].mean);
  EXPECT_EQ(b[1].lo, 0.0);  // the mirror image stays above 0
  EXPECT_LE(b[1].hi, 57.4);
  EXPECT_THROW(replicate_bootstrap({}, 100, rng), std::invalid_argument);
  EXPECT_THROW(replicate_bootstrap({{1.0, 2.0}, {1.0}}, 100, rng), std::invalid_argument);
  EXPECT_THROW(replicate_bootstrap({{1.0}, {2.0}}, 0, rng), std::invalid_argument);
  EXPECT_THROW(replicate_bootstrap({{1.0}, {2.0}}, 100, rng, 1.0), std::invalid_argument);
}

TEST(Statistics, PairedBootstrapStaysWithinTheDifferencesRange) {
  // Paired differences of percentages lie in [-100, 100]; so does their interval.
  Rng rng(2);
  const Interval top = paired_bootstrap({{100, 100}, {100, 100, 100}}, 1000, rng);
  EXPECT_EQ(top.lo, 100.0);
  EXPECT_EQ(top.hi, 100.0);
  const Interval mixed = paired_bootstrap({{100, -100, 100}, {100, 100}, {-100}}, 5000, rng);
  EXPECT_GE(mixed.lo, -100.0);
  EXPECT_LE(mixed.hi, 100.0);
  EXPECT_LT(mixed.lo, mixed.hi);
}
