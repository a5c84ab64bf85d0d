#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.h"
#include "core/statistics.h"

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
