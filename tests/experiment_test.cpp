#include <gtest/gtest.h>

#include "core/rng.h"
#include "eval/experiment.h"

using namespace amm;

namespace {
Scenario small_scenario() {
  Scenario s;
  s.name = "small";
  s.seed = 3;
  for (LayoutType t : {LayoutType::Circular, LayoutType::Road}) {
    LayoutDef d;
    d.type = t;
    d.name = layout_type_name(t);
    s.layouts.push_back(d);
  }
  s.domain_shift.train_environments = 20;
  s.domain_shift.test_environments = 12;
  s.episode.steps = 30;
  return s;
}
}  // namespace

TEST(Experiment, CurvesAreIdenticalForAnyThreadCount) {
  const Scenario s = small_scenario();
  const std::string one = curves_csv(run_experiment(s, RunOptions{1}));
  const std::string two = curves_csv(run_experiment(s, RunOptions{2}));
  const std::string five = curves_csv(run_experiment(s, RunOptions{5}));
  EXPECT_EQ(one, two);
  EXPECT_EQ(one, five);
  Scenario other = s;
  other.seed = 4;
  EXPECT_NE(one, curves_csv(run_experiment(other, RunOptions{2})));
}

TEST(Experiment, CurvesShape) {
  const Scenario s = small_scenario();
  const ExperimentResult r = run_experiment(s, RunOptions{2});
  ASSERT_EQ(r.curves.size(), 2u);
  for (const MethodCurve& c : r.curves) {
    ASSERT_EQ(c.detected_pct.size(), 31u);
    EXPECT_GT(c.detected_pct[0], 0.0);
    for (std::size_t t = 1; t < c.detected_pct.size(); ++t) EXPECT_GE(c.detected_pct[t], c.detected_pct[t - 1]);
    EXPECT_GT(c.detected_pct.back(), c.detected_pct.front());
    EXPECT_LE(c.detected_pct.back(), 100.0);
  }
  const std::string csv = curves_csv(r);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "layout,method,step,detected_pct,localization_pct");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 2 * 31);
  const std::string json = summary_json(s, r);
  EXPECT_NE(json.find("\"detected_pct_final\""), std::string::npos);
}

TEST(Experiment, LayoutsHaveIndependentStreams) {
  const Scenario s = small_scenario();
  EXPECT_NE(layout_seed(s, s.layouts[0]), layout_seed(s, s.layouts[1]));
  const EnvironmentSet a = make_environment_set(s, s.layouts[0]);
  const EnvironmentSet b = make_environment_set(s, s.layouts[0]);
  EXPECT_EQ(a.test(3).map.hash(), b.test(3).map.hash());
}

// Fixed-seed regression: a change to any stream, layout, domain shift, sensor or
// episode rule shows here. Update the number only for a deliberate change, and say so.
TEST(Experiment, FixedSeedRegression) {
  const std::string csv = curves_csv(run_experiment(small_scenario(), RunOptions{2}));
  EXPECT_EQ(hash_name(csv), 0ULL) << "curves hash changed:\n" << csv.substr(0, 400);
}
