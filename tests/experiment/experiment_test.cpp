#include "experiment/experiment.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/binary_io.h"
#include "core/rng.h"
#include "core/text.h"
#include "experiment/stages.h"
#include "learning/model.h"
#include "support/scenario_support.h"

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
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "layout,method,step,detected_pct,localization_pct,detected_lo,detected_hi,localization_lo,localization_hi");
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

TEST(Experiment, ModelHashIgnoresTestOnlySettings) {
  const Scenario s = learned_scenario();
  const std::uint64_t h = model_hash(s, s.layouts[0], "lmd_rrt_axis");
  Scenario t = s;
  t.localization.rival_bound = !t.localization.rival_bound;
  t.localization.tracking = !t.localization.tracking;
  t.localization.dummy_maps = 0;
  t.localization.ransac.inlier_radius = 0.3;
  t.domain_shift.test_environments = 7;
  t.nnql.unseen = NnqlUnseen::Q0;
  t.output.early_steps = 30;
  t.output.bootstrap_resamples = 500;
  t.output.episodes = 3;
  EXPECT_EQ(model_hash(t, t.layouts[0], "lmd_rrt_axis"), h);
  t.nnql.gamma = 0.5;  // training does depend on this
  EXPECT_NE(model_hash(t, t.layouts[0], "lmd_rrt_axis"), h);
  EXPECT_NE(model_hash(s, s.layouts[0], "lmd_rrt_none"), h);
  // The ICS axis rule changes what is trained (at its default it is not in the text).
  Scenario robust = s;
  robust.perception.ics.axis_rule = IcsAxisRule::Robust;
  EXPECT_NE(model_hash(robust, robust.layouts[0], "lmd_rrt_axis"), h);
  EXPECT_NE(runner_detail::stage_hash(robust, robust.layouts[0], "lmd_rrt_axis"),
            runner_detail::stage_hash(s, s.layouts[0], "lmd_rrt_axis"));
  // A test stage depends on localization, not on the output settings, nor on the other
  // methods of the run.
  const std::uint64_t st = runner_detail::stage_hash(s, s.layouts[0], "random");
  Scenario o = s;
  o.output.early_steps = 30;
  o.output.baselines = {"random"};
  EXPECT_EQ(runner_detail::stage_hash(o, o.layouts[0], "random"), st);
  o.methods = {"forward", "random"};
  EXPECT_EQ(runner_detail::stage_hash(o, o.layouts[0], "random"), st);
  EXPECT_NE(runner_detail::stage_hash(o, o.layouts[0], "forward"), st);
  o.localization.rival_bound = !o.localization.rival_bound;
  EXPECT_NE(runner_detail::stage_hash(o, o.layouts[0], "random"), st);
}

namespace {
// Every episode of every run, as its stage line.
std::vector<std::string> episode_lines(const ExperimentResult& r) {
  std::vector<std::string> lines;
  for (const MethodRun& run : r.runs) {
    for (std::size_t k = 0; k < run.episodes.size(); ++k) {
      lines.push_back(run.layout + " " + runner_detail::episode_line(run.method, k, run.episodes[k]));
    }
  }
  return lines;
}
}  // namespace

// The stage hash of a method without a model leaves out the learning sections: this holds
// it to the code, episode for episode, on both layouts.
TEST(Experiment, AMethodWithoutAModelReadsNoLearningSetting) {
  Scenario s = small_scenario();
  s.episode.steps = 12;
  s.domain_shift.test_environments = 4;
  s.localization.dummy_maps = 1;
  s.methods = {"random", "forward", "greedy_oracle", "frontier", "lookahead_oracle"};
  Scenario t = s;
  t.perception.descriptor.cell = 3.0;
  t.perception.descriptor.seed = 7;
  t.perception.descriptor.grid = 4;
  t.vpr.classes = 5;
  t.rrf.top = 3;
  t.nnql.alpha = 0.5;
  t.nnql.rho = 7;
  t.nnql.ground = NnqlGround::Axis;
  const ExperimentResult a = run_experiment(s, RunOptions{2, "", ""});
  EXPECT_EQ(episode_lines(run_experiment(t, RunOptions{2, "", ""})), episode_lines(a));
  for (const LayoutDef& layout : s.layouts) {
    for (const std::string& m : s.methods) {
      EXPECT_EQ(runner_detail::stage_hash(t, layout, m), runner_detail::stage_hash(s, layout, m)) << m;
      EXPECT_NE(runner_detail::full_stage_hash(t, layout, m), runner_detail::full_stage_hash(s, layout, m)) << m;
    }
    // A learned method reads all of it.
    EXPECT_NE(runner_detail::stage_hash(t, layout, "lmd_rrt_axis"),
              runner_detail::stage_hash(s, layout, "lmd_rrt_axis"));
    EXPECT_EQ(runner_detail::stage_hash(s, layout, "lmd_rrt_axis"),
              runner_detail::full_stage_hash(s, layout, "lmd_rrt_axis"));
  }
  // The horizon: only lookahead_oracle reads it (and its episodes do change with it).
  Scenario h = s;
  h.reference.horizon = 1;
  const ExperimentResult b = run_experiment(h, RunOptions{2, "", ""});
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    const std::string& m = a.runs[i].method;
    const LayoutDef& layout = s.layouts[(i / s.methods.size()) % s.layouts.size()];
    const bool reads = m == "lookahead_oracle";
    EXPECT_EQ(runner_detail::stage_hash(h, layout, m) != runner_detail::stage_hash(s, layout, m), reads) << m;
    if (reads) continue;
    for (std::size_t k = 0; k < a.runs[i].episodes.size(); ++k) {
      EXPECT_EQ(runner_detail::episode_line(m, k, b.runs[i].episodes[k]),
                runner_detail::episode_line(m, k, a.runs[i].episodes[k]));
    }
  }
  EXPECT_NE(episode_lines(b), episode_lines(a));
  // Something a reference policy does read still changes its hash.
  Scenario o = s;
  o.perception.ics.origin_snap = 3.0;
  EXPECT_NE(runner_detail::stage_hash(o, o.layouts[0], "forward"),
            runner_detail::stage_hash(s, s.layouts[0], "forward"));
}

// Td (ics.origin_snap) acts in ICS mode axis+origin only: the methods in another mode play
// the same episodes at any Td and hash their stages and models without it; the mode's
// own methods do read it.
TEST(Experiment, OnlyAxisOriginMethodsReadTheOriginSnap) {
  Scenario s = small_scenario();
  s.episode.steps = 12;
  s.domain_shift.test_environments = 4;
  s.localization.dummy_maps = 1;
  s.methods = {"random", "lmd_rrt_none", "lmd_rrt_axis", "lmd_rrt_axis_origin"};
  Scenario t = s;
  t.perception.ics.origin_snap = 5.0;
  const ExperimentResult a = run_experiment(s, RunOptions{2, "", ""});
  const ExperimentResult b = run_experiment(t, RunOptions{2, "", ""});
  bool snap_changed_episodes = false;
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    const std::string& m = a.runs[i].method;
    const LayoutDef& layout = s.layouts[(i / s.methods.size()) % s.layouts.size()];
    const bool reads = m == "lmd_rrt_axis_origin";
    EXPECT_EQ(runner_detail::stage_hash(t, layout, m) != runner_detail::stage_hash(s, layout, m), reads) << m;
    EXPECT_NE(runner_detail::full_stage_hash(t, layout, m), runner_detail::full_stage_hash(s, layout, m)) << m;
    if (m != "random") {
      EXPECT_EQ(model_hash(t, layout, m) != model_hash(s, layout, m), reads) << m;
    }
    for (std::size_t k = 0; k < a.runs[i].episodes.size(); ++k) {
      const bool same = runner_detail::episode_line(m, k, b.runs[i].episodes[k]) ==
                        runner_detail::episode_line(m, k, a.runs[i].episodes[k]);
      if (!reads) {
        EXPECT_TRUE(same) << m << " episode " << k;
      }
      if (reads && !same) snap_changed_episodes = true;
    }
  }
  EXPECT_TRUE(snap_changed_episodes) << "Td 5 m should move some axis+origin episode";
}

// A sweep over a learning setting tests random and the reference policies once, and a
// stage written under the full hash (as every run before the reduced hash) is still read.
TEST(Experiment, StagesOfMethodsWithoutAModelAreReusedAcrossLearningSettings) {
  Scenario s = learned_scenario();
  s.methods = {"random", "forward", "lmd_rrt_axis_origin"};
  const auto dir = std::filesystem::temp_directory_path() / ("amm_exp_reduced_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const std::string out = (dir / "run").string();
  const ExperimentResult first = run_experiment(s, RunOptions{2, out, ""});
  Scenario t = s;
  t.nnql.alpha = 0.3;
  const ExperimentResult second = run_experiment(t, RunOptions{2, out, ""});
  EXPECT_EQ(second.timing.layouts[0].stages_reused, 2);  // random and forward
  EXPECT_EQ(second.timing.layouts[0].stages_run, 1);     // the learned method
  for (std::size_t m = 0; m < 2; ++m) {
    const MethodRun &x = first.runs[m], &y = second.runs[m];
    for (std::size_t k = 0; k < x.episodes.size(); ++k) {
      EXPECT_EQ(runner_detail::episode_line(y.method, k, y.episodes[k]),
                runner_detail::episode_line(x.method, k, x.episodes[k]));
    }
  }
  // random's stage rewritten under the full hash, as an earlier binary wrote it: read.
  const LayoutDef& layout = s.layouts[0];
  const std::string path = runner_detail::stage_path(RunOptions{2, out, ""}, layout, s.seed, "random");
  write_file_atomic(path,
                    runner_detail::encode_stage(runner_detail::full_stage_hash(t, layout, "random"), first.runs[0]));
  const runner_detail::StageExpectation e = runner_detail::stage_expectation(t, nullptr);
  MethodRun run;
  run.method = "random";
  EXPECT_EQ(runner_detail::read_stage(read_file(path), t, layout, "random", e, run), "");
  EXPECT_EQ(run.episodes.size(), first.runs[0].episodes.size());
  // ... but not by another scenario.
  Scenario other = t;
  other.nnql.alpha = 0.7;
  MethodRun none;
  none.method = "random";
  EXPECT_NE(runner_detail::read_stage(read_file(path), other, layout, "random", e, none), "");
  EXPECT_TRUE(none.episodes.empty());
  std::filesystem::remove_all(dir);
}

TEST(Experiment, InterruptedRunResumesToTheSameBytes) {
  Scenario s = learned_scenario();
  s.layouts = small_scenario().layouts;  // two layouts: the second can be "unfinished"
  const auto dir = std::filesystem::temp_directory_path() / ("amm_exp_resume_" + std::to_string(::getpid()));
  const std::string full = (dir / "full").string(), part = (dir / "part").string();
  const ExperimentResult first = run_experiment(s, RunOptions{2, full, ""});
  const std::string reference = curves_csv(first);
  // Simulate a run stopped after the first layout: its stage and models exist, the
  // second layout's do not.
  run_experiment(s, RunOptions{1, part, ""});
  for (const std::string& method : s.methods)
    std::filesystem::remove(part + "/stages/road__seed3__" + method + ".test.csv");
  std::filesystem::remove(part + "/models/road__lmd_code__seed3.ammmodel");
  const ExperimentResult resumed = run_experiment(s, RunOptions{2, part, ""});
  EXPECT_EQ(curves_csv(resumed), reference);
  EXPECT_TRUE(resumed.curves[0].seconds.reused);
  EXPECT_FALSE(resumed.curves.back().seconds.reused);
  EXPECT_TRUE(std::filesystem::exists(part + "/models/road__lmd_code__seed3.ammmodel"));
  // Every output but the wall times is the same after a resume (train steps and model
  // sizes included: they travel with the stage).
  EXPECT_EQ(summary_json(s, resumed, false), summary_json(s, first, false));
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
  EXPECT_EQ(fnv1a64(csv), 341583718036195367ULL) << "curves hash changed:\n" << csv.substr(0, 600);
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
  EXPECT_EQ(fnv1a64(csv), 16735560058413196537ULL) << "quick curves hash changed";
  EXPECT_EQ(fnv1a64(read_file(out + "/models/circular__lmd_rrt_axis_origin__seed1.ammmodel")), 5181531079602761780ULL)
      << "quick model hash changed";
  std::filesystem::remove_all(dir);
}

// ---------------------------------------------------------------------------------
// Replicates, intervals and paired comparisons (docs/DESIGN.md, "Statistics").

namespace {
Scenario replicated_scenario() {
  Scenario s = learned_scenario();
  s.domain_shift.train_environments = 15;
  s.domain_shift.test_environments = 5;
  s.episode.steps = 8;
  s.vpr.classes = 20;
  s.methods = {"random", "lmd_rrt_axis_origin", "forward"};
  s.output.bootstrap_resamples = 300;
  s.seeds = 3;
  return s;
}

std::vector<std::string> rows_of_seed(const std::string& csv, std::uint64_t seed) {
  std::vector<std::string> out;
  for (auto line : split(csv, '\n')) {
    if (line.rfind(std::to_string(seed) + ",", 0) == 0) out.emplace_back(line);
  }
  return out;
}
}  // namespace

TEST(Replicates, ReplicateKEqualsTheSingleRunWithSeedPlusK) {
  const Scenario s = replicated_scenario();
  const ExperimentResult all = run_experiment(s, RunOptions{2, "", ""});
  ASSERT_EQ(all.seeds, (std::vector<std::uint64_t>{s.seed, s.seed + 1, s.seed + 2}));
  const std::string by_seed = curves_by_seed_csv(all);
  for (int k = 0; k < s.seeds; ++k) {
    Scenario one = s;
    one.seed = s.seed + static_cast<std::uint64_t>(k);
    one.seeds = 1;
    const ExperimentResult single = run_experiment(one, RunOptions{1, "", ""});
    const auto rows = rows_of_seed(by_seed, one.seed);
    EXPECT_EQ(rows.size(), 3u * 9u);
    EXPECT_EQ(rows, rows_of_seed(curves_by_seed_csv(single), one.seed)) << "replicate " << k;
    EXPECT_EQ(replicate_scenario(s, k).seed, one.seed);
    // Its curves are that run's per-replicate means (one replicate: lo = hi = mean).
    EXPECT_EQ(single.curves[1].detected_lo, single.curves[1].detected_pct);
  }
  // A different replicate really differs.
  EXPECT_NE(rows_of_seed(by_seed, s.seed).front().substr(2), rows_of_seed(by_seed, s.seed + 1).front().substr(2));
}

TEST(Replicates, OutputsAreIdenticalForAnyThreadCount) {
  const Scenario s = replicated_scenario();
  const ExperimentResult one = run_experiment(s, RunOptions{1, "", ""});
  const ExperimentResult two = run_experiment(s, RunOptions{2, "", ""});
  const ExperimentResult three = run_experiment(s, RunOptions{3, "", ""});
  for (const ExperimentResult* r : {&two, &three}) {
    EXPECT_EQ(curves_csv(one), curves_csv(*r));
    EXPECT_EQ(curves_by_seed_csv(one), curves_by_seed_csv(*r));
    EXPECT_EQ(comparisons_csv(one), comparisons_csv(*r));
    EXPECT_EQ(summary_json(s, one, false), summary_json(s, *r, false));
  }
}

TEST(Replicates, CurvesAreMeansOverReplicatesWithBootstrapIntervals) {
  const Scenario s = replicated_scenario();
  const ExperimentResult r = run_experiment(s, RunOptions{2, "", ""});
  ASSERT_EQ(r.runs.size(), 3u * 1u * 3u);
  ASSERT_EQ(r.curves.size(), 3u);
  for (std::size_t m = 0; m < 3; ++m) {
    const MethodCurve& c = r.curves[m];
    EXPECT_EQ(c.replicates, 3u);
    std::vector<double> det_means, loc_means;
    for (std::size_t k = 0; k < 3; ++k) {
      det_means.push_back(mean_of(r.runs[k * 3 + m].detected_pct()));
      loc_means.push_back(mean_of(r.runs[k * 3 + m].localization_pct()));
    }
    for (std::size_t t = 0; t < c.detected_pct.size(); ++t) {
      std::vector<double> det, loc;
      for (std::size_t k = 0; k < 3; ++k) {
        det.push_back(r.runs[k * 3 + m].detected_pct()[t]);
        loc.push_back(r.runs[k * 3 + m].localization_pct()[t]);
      }
      // The means are the old ones (mean of the replicate means).
      EXPECT_NEAR(c.detected_pct[t], (det[0] + det[1] + det[2]) / 3, 1e-9);
      EXPECT_NEAR(c.localization_pct[t], (loc[0] + loc[1] + loc[2]) / 3, 1e-9);
      // With three replicates the expanded tail is ~7e-8 and every replicate is drawn
      // thrice in ~1/27 of the resamples: the interval is the replicates' range (up to the
      // rounding of (x + x + x) / 3), by hand.
      EXPECT_NEAR(c.detected_lo[t], *std::min_element(det.begin(), det.end()), 1e-9) << t;
      EXPECT_NEAR(c.detected_hi[t], *std::max_element(det.begin(), det.end()), 1e-9) << t;
      EXPECT_NEAR(c.localization_lo[t], *std::min_element(loc.begin(), loc.end()), 1e-9) << t;
      EXPECT_NEAR(c.localization_hi[t], *std::max_element(loc.begin(), loc.end()), 1e-9) << t;
      EXPECT_GE(c.localization_lo[t], 0.0);
      EXPECT_LE(c.localized_ever_hi[t], 100.0);
      EXPECT_LE(c.localized_ever_pct[t], 100.0);
      EXPECT_GE(c.localized_ever_pct[t], c.localization_pct[t] - 1e-9);
      if (t) {
        EXPECT_GE(c.localized_ever_pct[t], c.localized_ever_pct[t - 1]);
      }
    }
    EXPECT_NEAR(c.detected_mean.mean, mean_of(det_means), 1e-9);
    EXPECT_NEAR(c.detected_mean.lo, *std::min_element(det_means.begin(), det_means.end()), 1e-9);
    EXPECT_NEAR(c.localization_mean.hi, *std::max_element(loc_means.begin(), loc_means.end()), 1e-9);
  }
}

TEST(Replicates, TheTableSaysNoIntervalForOneSeed) {
  Scenario s = replicated_scenario();
  const std::string three = results_table(run_experiment(s, RunOptions{2, "", ""}));
  EXPECT_NE(three.find("detected % (t=T) [95% CI]"), std::string::npos) << three;
  EXPECT_EQ(three.find("no interval"), std::string::npos) << three;
  s.seeds = 1;
  const std::string one = results_table(run_experiment(s, RunOptions{2, "", ""}));
  EXPECT_EQ(one.find("[95% CI]"), std::string::npos) << one;
  EXPECT_NE(one.find("(n = 1, no interval)"), std::string::npos) << one;
  EXPECT_NE(one.find("over episodes only"), std::string::npos) << one;
}

TEST(Replicates, ComparisonsArePairedDifferences) {
  Scenario s = replicated_scenario();
  s.output.baselines = {"forward"};
  s.output.early_steps = 3;
  const ExperimentResult r = run_experiment(s, RunOptions{2, "", ""});
  // random is a baseline of the other two; forward of the other two: 4 pairs x 2 metrics x
  // 3 windows (final, mean, early).
  ASSERT_EQ(r.comparisons.size(), 24u);
  const std::string csv = comparisons_csv(r);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "layout,method,baseline,metric,window,diff,lo,hi");
  for (const Comparison& c : r.comparisons) {
    const auto idx = [&](const std::string& m) {
      return static_cast<std::size_t>(std::find(s.methods.begin(), s.methods.end(), m) - s.methods.begin());
    };
    double diff = 0;
    for (std::size_t k = 0; k < 3; ++k) {
      const MethodRun& a = r.runs[k * 3 + idx(c.method)];
      const MethodRun& b = r.runs[k * 3 + idx(c.baseline)];
      double sum = 0;
      for (std::size_t e = 0; e < a.episodes.size(); ++e) {
        const auto value = [&](const EpisodeOutcome& o) {
          double v = 0;
          const std::size_t n = o.detected.size();
          const std::size_t last = c.window == "early" ? 4 : n;  // steps 0..3
          for (std::size_t t = (c.window == "final" ? n - 1 : 0); t < last; ++t) {
            v += c.metric == "detected" ? o.detected_pct(t) : 100.0 * o.localized[t];
          }
          return c.window == "final" ? v : v / static_cast<double>(last);
        };
        sum += value(a.episodes[e]) - value(b.episodes[e]);
      }
      diff += sum / static_cast<double>(a.episodes.size()) / 3.0;
    }
    EXPECT_NEAR(c.diff, diff, 1e-9) << c.method << " - " << c.baseline << " " << c.metric << " " << c.window;
    EXPECT_LE(c.lo, c.diff + 1e-9);
    EXPECT_GE(c.hi, c.diff - 1e-9);
  }
  // Forward against random on detection at t=T is a large, certain gain on circular.
  const auto it = std::find_if(r.comparisons.begin(), r.comparisons.end(), [](const Comparison& c) {
    return c.method == "forward" && c.baseline == "random" && c.metric == "detected" && c.window == "final";
  });
  ASSERT_NE(it, r.comparisons.end());
  EXPECT_GT(it->lo, 0.0);
}

TEST(Replicates, AChangedStageFileIsRecomputedNotTrusted) {
  Scenario s = replicated_scenario();
  s.seeds = 2;
  const auto dir = std::filesystem::temp_directory_path() / ("amm_exp_stage_" + std::to_string(::getpid()));
  const std::string out = (dir / "out").string();
  const ExperimentResult first = run_experiment(s, RunOptions{2, out, ""});
  const std::string stage = out + "/stages/circular__seed4__random.test.csv";
  ASSERT_TRUE(std::filesystem::exists(stage));
  ASSERT_TRUE(std::filesystem::exists(out + "/models/circular__lmd_rrt_axis_origin__seed4.ammmodel"));
  // A re-run reuses every stage and gives the same bytes.
  const ExperimentResult again = run_experiment(s, RunOptions{2, out, ""});
  EXPECT_TRUE(again.curves[0].seconds.reused);
  EXPECT_EQ(curves_by_seed_csv(again), curves_by_seed_csv(first));
  EXPECT_EQ(summary_json(s, again, false), summary_json(s, first, false));
  // One changed digit: the checksum no longer matches, the stage is recomputed.
  std::string text = read_file(stage);
  const std::size_t pos = text.find(",0,", text.find('\n'));
  ASSERT_NE(pos, std::string::npos);
  text[pos + 1] = '7';
  write_file_atomic(stage, text);
  testing::internal::CaptureStderr();
  const ExperimentResult third = run_experiment(s, RunOptions{2, out, ""});
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("not reusing " + stage + ": checksum mismatch"), std::string::npos) << err;
  EXPECT_FALSE(third.runs[3].seconds.reused);  // replicate 1 (seed 4), random: its stage was recomputed
  EXPECT_TRUE(third.runs[4].seconds.reused);   // the same unit's other methods have stages of their own
  EXPECT_TRUE(third.runs[0].seconds.reused);
  EXPECT_EQ(curves_by_seed_csv(third), curves_by_seed_csv(first));
  EXPECT_NE(read_file(stage), text);
  // Garbage in place of a stage is recomputed too.
  write_file_atomic(stage, "garbage\n");
  testing::internal::CaptureStderr();
  const ExperimentResult fourth = run_experiment(s, RunOptions{1, out, ""});
  EXPECT_NE(testing::internal::GetCapturedStderr().find("not an amm test stage"), std::string::npos);
  EXPECT_EQ(curves_by_seed_csv(fourth), curves_by_seed_csv(first));
  std::filesystem::remove_all(dir);
}

// A stage per method (experiment/stages.h): adding a method to a finished run tests and
// trains only that method, a subset reuses its stages, and the outputs are the bytes a
// fresh run of the same methods gives.
TEST(Replicates, AddedMethodsAndSubsetsReuseTheOtherMethodsStages) {
  Scenario s = replicated_scenario();
  s.seeds = 2;
  const auto dir = std::filesystem::temp_directory_path() / ("amm_exp_permethod_" + std::to_string(::getpid()));
  const std::string out = (dir / "out").string(), fresh = (dir / "fresh").string();
  Scenario two = s;
  two.methods = {"random", "forward"};
  const ExperimentResult first = run_experiment(two, RunOptions{2, out, ""});
  EXPECT_EQ(first.timing.models_trained, 0);
  ASSERT_EQ(first.timing.layouts.size(), 1u);
  EXPECT_EQ(first.timing.layouts[0].stages_run, 4);  // 2 replicates x 2 methods
  // Add a learned method in the middle: only its two models and stages are made.
  const ExperimentResult added = run_experiment(s, RunOptions{1, out, ""});
  EXPECT_EQ(added.timing.models_trained, 2);
  EXPECT_EQ(added.timing.layouts[0].stages_run, 2);
  EXPECT_EQ(added.timing.layouts[0].stages_reused, 4);
  const ExperimentResult whole = run_experiment(s, RunOptions{2, fresh, ""});
  EXPECT_EQ(curves_by_seed_csv(added), curves_by_seed_csv(whole));
  EXPECT_EQ(comparisons_csv(added), comparisons_csv(whole));
  EXPECT_EQ(summary_json(s, added, false), summary_json(s, whole, false));
  for (std::uint64_t seed : {3u, 4u}) {
    for (const std::string& m : s.methods) {
      const std::string name = "/stages/circular__seed" + std::to_string(seed) + "__" + m + ".test.csv";
      EXPECT_EQ(read_file(out + name), read_file(fresh + name)) << name;
    }
  }
  // A subset, in another order: everything reused, nothing trained.
  Scenario subset = s;
  subset.methods = {"forward", "lmd_rrt_axis_origin"};
  const ExperimentResult sub = run_experiment(subset, RunOptions{2, out, ""});
  EXPECT_EQ(sub.timing.models_trained + sub.timing.models_loaded, 0);
  EXPECT_EQ(sub.timing.layouts[0].stages_run, 0);
  EXPECT_EQ(sub.timing.layouts[0].stages_reused, 4);
  EXPECT_EQ(sub.curves[0].detected_pct, whole.curves[2].detected_pct);
  EXPECT_EQ(sub.curves[1].detected_pct, whole.curves[1].detected_pct);
  EXPECT_EQ(sub.curves[1].model_items, whole.curves[1].model_items);  // sizes travel with the stage
  std::filesystem::remove_all(dir);
}

// The earlier stage format (v3: every method of one unit in one file) is reused when its
// hash matches the scenario with the methods it names, and re-run otherwise.
TEST(Replicates, StagesOfTheEarlierFormatAreReadOrRerunNeverMisread) {
  Scenario s = replicated_scenario();
  s.seeds = 1;
  const auto dir = std::filesystem::temp_directory_path() / ("amm_exp_legacy_" + std::to_string(::getpid()));
  const std::string out = (dir / "out").string();
  const RunOptions options{2, out, ""};
  const ExperimentResult first = run_experiment(s, options);
  const LayoutDef& layout = s.layouts[0];
  const Scenario rep = replicate_scenario(s, 0);
  std::vector<std::string> stages;
  for (const std::string& m : s.methods) {
    stages.push_back(runner_detail::stage_path(options, layout, rep.seed, m));
    ASSERT_TRUE(std::filesystem::exists(stages.back()));
  }
  // What an earlier run wrote: one file for random and forward only.
  Scenario old = rep;
  old.methods = {"random", "forward"};
  const std::vector<MethodRun> old_runs{first.runs[0], first.runs[2]};
  const std::string legacy = runner_detail::legacy_stage_path(options, layout, rep.seed);
  write_file_atomic(legacy,
                    runner_detail::encode_legacy_stage(runner_detail::legacy_stage_hash(old, layout), old_runs));
  const std::string random_stage = read_file(stages[0]), forward_stage = read_file(stages[2]);
  std::filesystem::remove(stages[0]);
  std::filesystem::remove(stages[2]);
  testing::internal::CaptureStderr();
  const ExperimentResult again = run_experiment(s, options);
  EXPECT_EQ(testing::internal::GetCapturedStderr().find("not reusing"), std::string::npos);
  EXPECT_EQ(again.timing.layouts[0].stages_reused, 3);
  EXPECT_EQ(again.timing.layouts[0].stages_run, 0);
  EXPECT_EQ(curves_by_seed_csv(again), curves_by_seed_csv(first));
  EXPECT_EQ(read_file(stages[0]), random_stage);  // kept as stages of their own
  EXPECT_EQ(read_file(stages[2]), forward_stage);
  // A v3 file whose methods were renamed: the hash no longer matches, so it is re-run.
  std::string text = read_file(legacy);
  for (std::size_t at = 0; (at = text.find("forward", at)) != std::string::npos; at += 13)
    text.replace(at, 7, "greedy_oracle");
  write_file_atomic(legacy, text);
  std::filesystem::remove(stages[2]);
  testing::internal::CaptureStderr();
  const ExperimentResult third = run_experiment(s, options);
  EXPECT_NE(testing::internal::GetCapturedStderr().find("not reusing " + legacy + ": made by another scenario"),
            std::string::npos);
  EXPECT_EQ(third.timing.layouts[0].stages_run, 1);
  EXPECT_EQ(curves_by_seed_csv(third), curves_by_seed_csv(first));
  // A per-method file under another method's name is refused by its hash.
  std::filesystem::copy_file(stages[0], stages[2], std::filesystem::copy_options::overwrite_existing);
  testing::internal::CaptureStderr();
  const ExperimentResult fourth = run_experiment(s, options);
  EXPECT_NE(testing::internal::GetCapturedStderr().find("not reusing " + stages[2]), std::string::npos);
  EXPECT_EQ(curves_by_seed_csv(fourth), curves_by_seed_csv(first));
  std::filesystem::remove_all(dir);
}

// ---------------------------------------------------------------------------------
// Under drift (docs/LOCALIZATION.md, "Under drift"): noisy odometry and sensing, the
// registered local map and the drift localizer.

namespace {
Scenario drift_scenario() {
  Scenario s = learned_scenario();
  s.layouts = small_scenario().layouts;
  test::add_drift(s);
  s.methods = {"random", "lmd_rrt_axis_origin", "forward"};
  return s;
}
}  // namespace

TEST(Drift, OutputsAreIdenticalForAnyThreadCountAndAfterAResume) {
  const Scenario s = drift_scenario();
  const auto dir = std::filesystem::temp_directory_path() / ("amm_exp_drift_" + std::to_string(::getpid()));
  const std::string out = (dir / "out").string();
  const ExperimentResult one = run_experiment(s, RunOptions{1, out, ""});
  const ExperimentResult two = run_experiment(s, RunOptions{2, "", ""});
  EXPECT_EQ(curves_csv(one), curves_csv(two));
  EXPECT_EQ(summary_json(s, one, false), summary_json(s, two, false));
  // The per-step errors travel with the stage: a run that reuses it says the same.
  const ExperimentResult reused = run_experiment(s, RunOptions{2, out, ""});
  EXPECT_TRUE(reused.curves[0].seconds.reused);
  EXPECT_EQ(summary_json(s, reused, false), summary_json(s, one, false));
  // Localization works under drift: most steps of every method are localized, and
  // precisely.
  for (std::size_t i = 0; i < one.curves.size(); ++i) {
    const MethodCurve& c = one.curves[i];
    double mean = 0;
    for (double v : c.localization_pct) mean += v / static_cast<double>(c.localization_pct.size());
    EXPECT_GT(mean, 50.0) << c.layout << " " << c.method;
    const LocalizationQuality q = localization_quality(s, one, i / s.methods.size(), i % s.methods.size());
    EXPECT_LT(q.error_median_m, 0.3) << c.layout << " " << c.method;
  }
  std::filesystem::remove_all(dir);
}

// Pinned: the drift scenario's curves. Update only for a deliberate change, and say so
// in the commit.
TEST(Drift, FixedSeedRegression) {
  const std::string csv = curves_csv(run_experiment(drift_scenario(), RunOptions{2, "", ""}));
  EXPECT_EQ(fnv1a64(csv), 1957166587450582914ULL) << "drift curves hash changed:\n" << csv.substr(0, 600);
}
