// figures/experiment_figures.h: what the figures take from a run and an episode record.
#include "figures/experiment_figures.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "config/scenario.h"

namespace amm {
namespace {

// A result with `seeds` replicates and one flat curve per layout and method.
ExperimentResult fake_result(const Scenario& s, int seeds) {
  ExperimentResult r;
  for (int k = 0; k < seeds; ++k) r.seeds.push_back(s.seed + static_cast<std::uint64_t>(k));
  for (const LayoutDef& l : s.layouts)
    for (const std::string& m : s.methods) {
      MethodCurve c;
      c.layout = l.name;
      c.method = m;
      c.detected_pct.assign(11, 50.0);
      c.detected_lo.assign(11, 45.0);
      c.detected_hi.assign(11, 55.0);
      c.localization_pct = c.detected_pct;
      c.localization_lo = c.detected_lo;
      c.localization_hi = c.detected_hi;
      r.curves.push_back(c);
    }
  return r;
}

TEST(ExperimentFigures, ResultFigureNamesSeedsAndLayoutLines) {
  const Scenario s = builtin_scenario();
  const ExperimentResult five = fake_result(s, 5), one = fake_result(s, 1);
  const ResultFigureDef d5 = result_figure_def(s, five), d1 = result_figure_def(s, one);
  EXPECT_NE(d5.title.find("5 seeds"), std::string::npos) << d5.title;
  EXPECT_NE(d5.title.find("95 %"), std::string::npos) << d5.title;
  EXPECT_NE(d1.title.find("n = 1 seed: no interval"), std::string::npos) << d1.title;
  for (const char* name : {"LMD: local map descriptor", "RRT: reciprocal rank transfer", "RRF:", "ICS:", "NNQL:"})
    EXPECT_NE(d5.caption.find(name), std::string::npos) << name;
  const ResultFigureInput in5 = result_figure_input(s, five), in1 = result_figure_input(s, one);
  ASSERT_EQ(in5.columns.size(), s.layouts.size());
  for (std::size_t c = 0; c < s.layouts.size(); ++c) {
    const LayoutDef& l = s.layouts[c];
    const ResultColumn& col = in5.columns[c];
    // Road and rectangle have their line (the rectangle closed), the circle has none.
    EXPECT_EQ(col.geometry.empty(), l.type == LayoutType::Circular) << l.name;
    if (l.type == LayoutType::Rectangular) {
      EXPECT_TRUE(col.geometry_closed);
    }
    if (!col.geometry.empty()) {
      EXPECT_FALSE(col.geometry_label.empty());
    }
    // The rectangle's sides lie inside the window.
    if (l.type == LayoutType::Rectangular) {
      EXPECT_LT(col.view.lo.x, l.rect_min.x);
      EXPECT_GT(col.view.hi.y, l.rect_max.y);
    }
    ASSERT_FALSE(col.detected.empty());
    EXPECT_FALSE(col.detected[0].lo.empty());            // bands with 5 seeds
    EXPECT_TRUE(in1.columns[c].detected[0].lo.empty());  // none with one
  }
}

TEST(ExperimentFigures, EpisodeHistoryHasTheOwnEstimateAndTheDummyPoles) {
  const Scenario s = builtin_scenario({"episode.steps=6"});
  const LayoutDef& l = s.layouts.front();
  const EpisodeRecord record = record_test_episode(s, l, "random", 0, RunOptions{1, "", ""});
  const EpisodeHistory h = episode_figure_history(s, l, record);
  ASSERT_EQ(h.estimated.size(), record.steps.size());
  ASSERT_FALSE(h.estimated.empty());
  // Step 0's estimate is the start pose; then the local-map pose mapped by it.
  EXPECT_NEAR((h.estimated[0].p - record.steps[0].pose.p).norm(), 0, 1e-9);
  const Pose2 start = record.steps[0].pose;
  for (std::size_t t = 0; t < h.estimated.size(); ++t)
    EXPECT_NEAR((h.estimated[t].p - start.compose(record.steps[t].local).p).norm(), 0, 1e-9);
  // The poles of the dummy candidate maps, as many as those maps have.
  const EnvironmentSet envs = make_environment_set(s, l);
  const std::vector<int> maps = candidate_maps(s, envs, layout_seed(s, l), 0);
  std::size_t n = 0;
  for (std::size_t m = 1; m < maps.size(); ++m) n += envs.train(maps[m]).map.positions().size();
  EXPECT_EQ(h.dummy_poles.size(), n);
  EXPECT_GT(n, 0u);
  const EpisodeFigureDef def = episode_figure_def(s, l, record);
  EXPECT_NE(def.caption.find("test episode 0"), std::string::npos) << def.caption;
  EXPECT_NE(def.caption.find("RANDOM"), std::string::npos) << def.caption;
}

}  // namespace
}  // namespace amm

namespace amm {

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
  EXPECT_EQ(result_figure_def(s, r).x_label, ResultFigureDef{}.x_label + " (n = 1, no interval)");
  const ResultFigureInput one = result_figure_input(s, r);
  ASSERT_EQ(one.columns.size(), 1u);
  ASSERT_EQ(one.columns[0].detected.size(), 1u);
  EXPECT_TRUE(one.columns[0].detected[0].lo.empty());
  EXPECT_TRUE(one.columns[0].localized[0].hi.empty());
  r.seeds = {1, 2, 3};
  r.curves[0].detected_lo = {4, 8};
  EXPECT_EQ(interval_caption(r), "mean of 3 seeds, 95 % bootstrap interval");
  EXPECT_EQ(result_figure_def(s, r).x_label, ResultFigureDef{}.x_label);
  const ResultFigureInput three = result_figure_input(s, r);
  EXPECT_EQ(three.columns[0].detected[0].lo, (std::vector<double>{4, 8}));
  EXPECT_EQ(three.columns[0].detected[0].hi, (std::vector<double>{5, 10}));
}

}  // namespace amm
