#include <gtest/gtest.h>

#include "config/scenario.h"
#include "figures/experiment_figures.h"

using namespace amm;

// With one replicate the result figure draws no band and says why; with more it draws
// the bootstrap band of the curves.
TEST(ExperimentFigures, OneSeedHasNoBandAndSaysSo) {
  Scenario s = builtin_scenario();
  s.layouts.resize(1);
  ExperimentResult r;
  MethodCurve c;
  c.layout = s.layouts[0].name;
  c.method = "random";
  c.detected_pct = c.detected_lo = c.detected_hi = {5, 10};
  c.localization_pct = c.localization_lo = c.localization_hi = {0, 50};
  r.curves = {c};
  r.seeds = {1};
  EXPECT_EQ(interval_caption(r), "n = 1, no interval");
  EXPECT_EQ(result_figure_def(r).x_label, ResultFigureDef{}.x_label + " (n = 1, no interval)");
  const ResultFigureInput one = result_figure_input(s, r);
  ASSERT_EQ(one.columns.size(), 1u);
  ASSERT_EQ(one.columns[0].detected.size(), 1u);
  EXPECT_TRUE(one.columns[0].detected[0].lo.empty());
  EXPECT_TRUE(one.columns[0].localized[0].hi.empty());
  r.seeds = {1, 2, 3};
  r.curves[0].detected_lo = {4, 8};
  EXPECT_EQ(interval_caption(r), "mean of 3 seeds, 95 % bootstrap interval");
  EXPECT_EQ(result_figure_def(r).x_label, ResultFigureDef{}.x_label);
  const ResultFigureInput three = result_figure_input(s, r);
  EXPECT_EQ(three.columns[0].detected[0].lo, (std::vector<double>{4, 8}));
  EXPECT_EQ(three.columns[0].detected[0].hi, (std::vector<double>{5, 10}));
}
