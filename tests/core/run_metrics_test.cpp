// The rliable-style aggregates (core/run_metrics.h) against values worked out by hand and
// against their defining properties.
#include "core/run_metrics.h"

#include <gtest/gtest.h>

#include <stdexcept>

using namespace amm;

TEST(RunMetrics, InterquartileMeanCutsAQuarterOfWholeRunsAtEachEnd) {
  EXPECT_DOUBLE_EQ(interquartile_mean({{1, 2, 3, 4}, {5, 6, 7, 8}}), 4.5);  // 8 runs: (3 + 4 + 5 + 6) / 4
  EXPECT_DOUBLE_EQ(interquartile_mean({{100, 1, 4, 3, 2}}), 3.0);           // 5 runs: one cut each end
  EXPECT_DOUBLE_EQ(interquartile_mean({{1, 2, 9}}), 4.0);                   // 3 runs: nothing cut, the mean
  EXPECT_DOUBLE_EQ(interquartile_mean({{7}}), 7.0);
  // Robust to one wild run among eight, unlike the mean.
  EXPECT_DOUBLE_EQ(interquartile_mean({{10, 10, 10, 10}, {10, 10, 10, 1e9}}), 10.0);
}

TEST(RunMetrics, ProbabilityOfImprovementCountsPairsAndHalvesTies) {
  EXPECT_DOUBLE_EQ(probability_of_improvement({{1, 2}}, {{1, 3}}), 1.5 / 4);  // (1,1) tie, (2,1) win
  // Averaged over tasks, each task its own pairs (3 runs against 2 here).
  EXPECT_DOUBLE_EQ(probability_of_improvement({{1, 2}, {5, 5, 5}}, {{1, 3}, {4, 6}}), (1.5 / 4 + 3.0 / 6) / 2);
  const std::vector<std::vector<double>> x{{3, 1, 4, 1, 5}, {9, 2, 6}}, y{{2, 7, 1}, {8, 2, 8, 1}};
  EXPECT_DOUBLE_EQ(probability_of_improvement(x, y) + probability_of_improvement(y, x), 1.0);
  EXPECT_DOUBLE_EQ(probability_of_improvement(x, x), 0.5);
}

TEST(RunMetrics, BootstrapIsStratifiedByTask) {
  // Task 0 all 0, task 1 all 100: a resample inside each task keeps four of each, so every
  // resample's IQM is 50; resampling across tasks would not.
  const std::vector<std::vector<double>> s{{0, 0, 0, 0}, {100, 100, 100, 100}};
  Rng rng(3);
  const Interval i = interquartile_mean_interval(s, 500, rng);
  EXPECT_DOUBLE_EQ(i.mean, 50);
  EXPECT_DOUBLE_EQ(i.lo, 50);
  EXPECT_DOUBLE_EQ(i.hi, 50);
  // X always better inside each task: every resample gives 1.
  Rng rng2(4);
  const Interval p = probability_of_improvement_interval({{2, 3}, {20, 30}}, {{0, 1}, {10, 11}}, 300, rng2);
  EXPECT_DOUBLE_EQ(p.mean, 1);
  EXPECT_DOUBLE_EQ(p.lo, 1);
  EXPECT_DOUBLE_EQ(p.hi, 1);
}

TEST(RunMetrics, IntervalsAreDeterministicAndBracketTheEstimate) {
  std::vector<std::vector<double>> s(3);
  Rng data(11);
  for (auto& t : s)
    for (int r = 0; r < 10; ++r) t.push_back(data.uniform(0, 100));
  Rng a(7), b(7), c(8);
  const Interval ia = interquartile_mean_interval(s, 400, a), ib = interquartile_mean_interval(s, 400, b);
  EXPECT_EQ(ia.lo, ib.lo);
  EXPECT_EQ(ia.hi, ib.hi);
  const Interval ic = interquartile_mean_interval(s, 400, c);
  EXPECT_NE(ia.lo, ic.lo);  // another stream, other resamples
  EXPECT_LT(ia.lo, ia.mean);
  EXPECT_GT(ia.hi, ia.mean);
  EXPECT_GE(ia.lo, 0);
  EXPECT_LE(ia.hi, 100);
  Rng d(9);
  const Interval p = probability_of_improvement_interval(s, {{50, 50}, {50}, {50, 50, 50}}, 400, d);
  EXPECT_GE(p.lo, 0);
  EXPECT_LE(p.hi, 1);
  EXPECT_LE(p.lo, p.mean);
  EXPECT_GE(p.hi, p.mean);
  // A wider level gives a wider interval from the same resamples.
  Rng e(7);
  const Interval wide = interquartile_mean_interval(s, 400, e, 0.99);
  EXPECT_LE(wide.lo, ia.lo);
  EXPECT_GE(wide.hi, ia.hi);
}

TEST(RunMetrics, BadInputIsRefused) {
  Rng rng(1);
  EXPECT_THROW(interquartile_mean({}), std::invalid_argument);
  EXPECT_THROW(interquartile_mean({{1}, {}}), std::invalid_argument);
  EXPECT_THROW(probability_of_improvement({{1}}, {{1}, {2}}), std::invalid_argument);
  EXPECT_THROW(interquartile_mean_interval({{1, 2}}, 0, rng), std::invalid_argument);
  EXPECT_THROW(interquartile_mean_interval({{1, 2}}, 10, rng, 1.0), std::invalid_argument);
  EXPECT_THROW(probability_of_improvement_interval({{1}}, {{}}, 10, rng), std::invalid_argument);
}
