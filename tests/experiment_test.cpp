#include <gtest/gtest.h>

#include <filesystem>

#include "agent/model.h"
#include "core/atomic_file.h"
#include "core/binary_io.h"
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
  const std::string one = curves_csv(run_experiment(s, RunOptions{1, "", ""}));
  const std::string two = curves_csv(run_experiment(s, RunOptions{2, "", ""}));
  const std::string five = curves_csv(run_experiment(s, RunOptions{5, "", ""}));
  EXPECT_EQ(one, two);
  EXPECT_EQ(one, five);
  Scenario other = s;
  other.seed = 4;
  EXPECT_NE(one, curves_csv(run_experiment(other, RunOptions{2, "", ""})));
}

TEST(Experiment, CurvesShape) {
  const Scenario s = small_scenario();
  const ExperimentResult r = run_experiment(s, RunOptions{2, "", ""});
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

namespace {
Scenario learned_scenario() {
  Scenario s = small_scenario();
  s.layouts.resize(1);
  s.domain_shift.train_environments = 30;
  s.domain_shift.test_environments = 6;
  s.episode.steps = 15;
  s.vpr.classes = 50;
  s.methods = {"random", "lmd_rrt_axis_origin", "lmd_code"};
  return s;
}
}  // namespace

TEST(Experiment, ModelsAreByteIdenticalForAnyThreadCount) {
  const Scenario s = learned_scenario();
  const auto dir = std::filesystem::temp_directory_path() / ("amm_exp_models_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  for (const std::string method : {"lmd_rrt_axis_origin", "lmd_code"}) {
    const std::string a = (dir / (method + "_1")).string(), b = (dir / (method + "_2")).string();
    RunOptions one{1, "", ""}, two{2, "", ""};
    const TrainedModelInfo info = train_and_save(s, s.layouts[0], method, a, one);
    train_and_save(s, s.layouts[0], method, b, two);
    EXPECT_GT(info.items, 50u);
    EXPECT_EQ(read_file(a), read_file(b)) << method;
    // A model of another scenario is refused.
    Scenario other = s;
    other.nnql.alpha = 0.3;
    EXPECT_THROW(load_model(a, model_hash(other, other.layouts[0], method)), ModelError);
    EXPECT_NO_THROW(load_model(a, model_hash(s, s.layouts[0], method)));
  }
  std::filesystem::remove_all(dir);
}

TEST(Experiment, InterruptedRunResumesToTheSameBytes) {
  Scenario s = learned_scenario();
  s.layouts = small_scenario().layouts;  // two layouts: the second can be "unfinished"
  const auto dir = std::filesystem::temp_directory_path() / ("amm_exp_resume_" + std::to_string(::getpid()));
  const std::string full = (dir / "full").string(), part = (dir / "part").string();
  const std::string reference = curves_csv(run_experiment(s, RunOptions{2, full, ""}));
  // Simulate a run stopped after the first layout: its stage and models exist, the
  // second layout's do not.
  run_experiment(s, RunOptions{1, part, ""});
  std::filesystem::remove(part + "/stages/road.test.csv");
  std::filesystem::remove(part + "/models/road__lmd_code.ammmodel");
  const ExperimentResult resumed = run_experiment(s, RunOptions{2, part, ""});
  EXPECT_EQ(curves_csv(resumed), reference);
  EXPECT_TRUE(resumed.curves[0].seconds.reused);
  EXPECT_FALSE(resumed.curves.back().seconds.reused);
  EXPECT_TRUE(std::filesystem::exists(part + "/models/road__lmd_code.ammmodel"));
  std::filesystem::remove_all(dir);
}

TEST(Experiment, LearnedMethodsHaveCurvesAndLocalization) {
  const ExperimentResult r = run_experiment(learned_scenario(), RunOptions{2, "", ""});
  ASSERT_EQ(r.curves.size(), 3u);
  for (const MethodCurve& c : r.curves) {
    ASSERT_EQ(c.localization_pct.size(), c.detected_pct.size());
    for (double v : c.localization_pct) {
      EXPECT_GE(v, 0.0);
      EXPECT_LE(v, 100.0);
    }
  }
  EXPECT_GT(r.curves[1].model_items, 0u);
}

// Fixed-seed regression: a change to any stream, layout, domain shift, sensor, episode
// rule, perception, NNQL or localizer shows here. Update the number only for a
// deliberate change, and say so in the commit.
TEST(Experiment, FixedSeedRegression) {
  const std::string csv = curves_csv(run_experiment(learned_scenario(), RunOptions{2, "", ""}));
  EXPECT_EQ(fnv1a64(csv), 15862655097820127639ULL) << "curves hash changed:\n" << csv.substr(0, 600);
}

// The built-in quick scenario (scenarios/quick.yaml): every method on the three layouts,
// its curves and one model pinned. (Thread independence is tested on the smaller
// scenarios above, which run the same code paths.) Update the numbers only for a
// deliberate change, and say so in the commit.
TEST(Experiment, QuickScenarioIsPinned) {
  const Scenario s = builtin_scenario();
  const auto dir = std::filesystem::temp_directory_path() / ("amm_exp_quick_" + std::to_string(::getpid()));
  const std::string out = (dir / "out").string();
  const std::string csv = curves_csv(run_experiment(s, RunOptions{2, out, ""}));
  std::size_t models = 0;
  for (const auto& e : std::filesystem::directory_iterator(out + "/models")) models += e.is_regular_file();
  EXPECT_EQ(models, 3u * 4u);  // three layouts, four learned methods
  EXPECT_EQ(fnv1a64(csv), 11957494997504405520ULL) << "quick curves hash changed";
  EXPECT_EQ(fnv1a64(read_file(out + "/models/circular__lmd_rrt_axis_origin.ammmodel")), 12602779631752589883ULL)
      << "quick model hash changed";
  std::filesystem::remove_all(dir);
}
