// Transfers NAME@LAYOUT (config/method.h): the learned method NAME with the model that
// layout LAYOUT trains, tested on every layout beside NAME trained in-domain.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "config/method.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "experiment/experiment.h"
#include "experiment/stages.h"

using namespace amm;

namespace {

// Two circular layouts that differ (radius, pole count): "small" and "big".
Scenario transfer_scenario() {
  Scenario s;
  s.name = "transfer";
  s.seed = 5;
  LayoutDef small;
  small.type = LayoutType::Circular;
  small.name = "small";
  LayoutDef big = small;
  big.name = "big";
  big.radius *= 1.6;
  big.count = static_cast<int>(big.count * 1.6);
  s.layouts = {small, big};
  s.domain_shift.train_environments = 24;
  s.domain_shift.test_environments = 6;
  s.episode.steps = 12;
  s.vpr.classes = 20;
  s.methods = {"random", "lmd_code", "lmd_code@small"};
  return s;
}

std::size_t method_index(const Scenario& s, const std::string& m) {
  return static_cast<std::size_t>(std::find(s.methods.begin(), s.methods.end(), m) - s.methods.begin());
}

void expect_same_episodes(const MethodRun& a, const MethodRun& b) {
  ASSERT_EQ(a.episodes.size(), b.episodes.size());
  for (std::size_t k = 0; k < a.episodes.size(); ++k) {
    EXPECT_EQ(a.episodes[k].detected, b.episodes[k].detected) << "episode " << k;
    EXPECT_EQ(a.episodes[k].localized, b.episodes[k].localized) << "episode " << k;
  }
}

struct TempDir {
  std::filesystem::path path = std::filesystem::temp_directory_path() / ("amm_transfer_" + std::to_string(::getpid()));
  ~TempDir() { std::filesystem::remove_all(path); }
};

}  // namespace

TEST(Transfer, MethodNamesSplitAtTheAt) {
  EXPECT_EQ(split_method("lmd_rrt_axis").base, "lmd_rrt_axis");
  EXPECT_EQ(split_method("lmd_rrt_axis").trained_on, "");
  EXPECT_EQ(split_method("lmd_rrt_axis@road").base, "lmd_rrt_axis");
  EXPECT_EQ(split_method("lmd_rrt_axis@road").trained_on, "road");
  EXPECT_EQ(method_spec("lmd_rrt_axis@road").name, "lmd_rrt_axis");
  EXPECT_EQ(method_display("lmd_rrt_axis@road"), method_spec("lmd_rrt_axis").display + " (trained on road)");
  EXPECT_EQ(method_display("lmd_rrt_axis"), method_spec("lmd_rrt_axis").display);
  EXPECT_EQ(find_method_spec("lmd_rrt_axis@road"), nullptr);  // a user's name: registered names only
  EXPECT_THROW(method_spec("nope@road"), Error);
}

// On its own source layout a transfer is the in-domain method, episode for episode (the
// same model, the same streams); elsewhere it uses the source's model, shared, not
// trained again, and is compared with the in-domain method.
TEST(Transfer, UsesTheSourceLayoutsModelAndIsPairedWithTheInDomainMethod) {
  const Scenario s = transfer_scenario();
  const ExperimentResult r = run_experiment(s, RunOptions{2, "", ""});
  EXPECT_EQ(r.timing.models_trained, 2);  // lmd_code on small and on big; the transfer shares small's
  const std::size_t code = method_index(s, "lmd_code"), moved = method_index(s, "lmd_code@small");
  const MethodRun& on_small = run_at(s, r, 0, 0, moved);
  expect_same_episodes(on_small, run_at(s, r, 0, 0, code));
  const MethodRun& on_big = run_at(s, r, 0, 1, moved);
  EXPECT_EQ(on_big.model_items, run_at(s, r, 0, 0, code).model_items);  // small's model
  EXPECT_EQ(on_big.train_steps, run_at(s, r, 0, 0, code).train_steps);
  // Every test episode of a layout starts from the same pose for every method.
  for (std::size_t k = 0; k < on_big.episodes.size(); ++k)
    EXPECT_EQ(on_big.episodes[k].poles, run_at(s, r, 0, 1, code).episodes[k].poles);
  int paired = 0;
  for (const Comparison& c : r.comparisons) {
    if (c.method != "lmd_code@small" || c.baseline != "lmd_code") continue;
    ++paired;
    if (c.layout == "small") {
      EXPECT_EQ(c.diff, 0) << c.metric << " " << c.window;
    }
  }
  EXPECT_EQ(paired, 2 * 2 * 2);  // 2 layouts x 2 metrics x (final, mean)
}

// A run with the transfer alone trains the source's model once and gives the same
// episodes as the run with the in-domain methods beside it.
TEST(Transfer, ATransferAloneGivesTheSameEpisodes) {
  const Scenario s = transfer_scenario();
  Scenario alone = s;
  alone.methods = {"lmd_code@small"};
  const TempDir dir;
  const ExperimentResult a = run_experiment(alone, RunOptions{1, dir.path.string(), ""});
  EXPECT_EQ(a.timing.models_trained, 1);
  int model_files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path / "models")) {
    EXPECT_EQ(e.path().filename().string(), "small__lmd_code__seed5.ammmodel");  // the source's model
    ++model_files;
  }
  EXPECT_EQ(model_files, 1);
  const ExperimentResult r = run_experiment(s, RunOptions{2, "", ""});
  for (std::size_t l = 0; l < 2; ++l) expect_same_episodes(run_at(alone, a, 0, l, 0), run_at(s, r, 0, l, 2));
}

// A transfer's stage depends on its source layout: changing the source re-runs the
// transfer's stage on the other layout, the other methods' stages there are reused.
TEST(Transfer, ItsStageIsStaleWhenItsSourceLayoutChanges) {
  const TempDir dir;
  const std::string out = dir.path.string();
  Scenario s = transfer_scenario();
  run_experiment(s, RunOptions{2, out, ""});
  const std::string big_transfer = out + "/stages/big__seed5__lmd_code@small.test.csv";
  ASSERT_TRUE(std::filesystem::exists(big_transfer));
  const ExperimentResult again = run_experiment(s, RunOptions{2, out, ""});
  EXPECT_EQ(again.timing.layouts[1].stages_reused, 3);
  EXPECT_EQ(again.timing.models_trained + again.timing.models_loaded, 0);
  s.layouts[0].count += 5;  // the source changes
  const ExperimentResult changed = run_experiment(s, RunOptions{2, out, ""});
  EXPECT_EQ(changed.timing.layouts[0].stages_run, 3);
  EXPECT_EQ(changed.timing.layouts[1].stages_run, 1);  // the transfer's; random and lmd_code on big reused
  EXPECT_EQ(changed.timing.layouts[1].stages_reused, 2);
  const ExperimentResult fresh = run_experiment(s, RunOptions{1, "", ""});
  expect_same_episodes(run_at(s, changed, 0, 1, 2), run_at(s, fresh, 0, 1, 2));
}

// ---------------------------------------------------------------------------------
// Cross-layout transfers NAME@A+B: one model trained on the training environments of A
// and B together, tested on every layout.

TEST(Transfer, CrossLayoutNamesSplitAtThePlus) {
  const MethodName n = split_method("lmd_code@small+big");
  EXPECT_EQ(n.base, "lmd_code");
  EXPECT_EQ(n.trained_on, "small+big");
  EXPECT_EQ(n.sources, (std::vector<std::string>{"small", "big"}));
  EXPECT_EQ(split_method("lmd_code@small").sources, std::vector<std::string>{"small"});
  EXPECT_TRUE(split_method("lmd_code").sources.empty());
  EXPECT_EQ(method_display("lmd_code@small+big"), method_spec("lmd_code").display + " (trained on small+big)");
  const std::vector<std::string> layouts{"small", "big", "mid"};
  EXPECT_EQ(transfer_error("lmd_code@small+big", layouts), "");
  EXPECT_EQ(transfer_error("lmd_code@big+small+mid", layouts), "");
  EXPECT_NE(transfer_error("lmd_code@small+small", layouts).find("twice"), std::string::npos);
  EXPECT_NE(transfer_error("lmd_code@small+", layouts).find("got ''"), std::string::npos);
  EXPECT_NE(transfer_error("lmd_code@small+park", layouts).find("got 'park'"), std::string::npos);
  EXPECT_NE(transfer_error("random@small+big", layouts).find("learned method"), std::string::npos);
}

namespace {
// Three circular layouts: train on two, test on the third.
Scenario cross_scenario() {
  Scenario s = transfer_scenario();
  LayoutDef mid = s.layouts[0];
  mid.name = "mid";
  mid.radius *= 1.3;
  mid.count = static_cast<int>(mid.count * 1.3);
  s.layouts.push_back(mid);
  s.methods = {"random", "lmd_code", "lmd_code@small+big"};
  return s;
}
}  // namespace

TEST(Transfer, ACrossLayoutModelTrainsOnceOnBothLayoutsAndIsTestedEverywhere) {
  const Scenario s = cross_scenario();
  const TempDir dir;
  const std::string out = dir.path.string();
  const ExperimentResult r = run_experiment(s, RunOptions{2, out, ""});
  EXPECT_EQ(r.timing.models_trained, 4);  // lmd_code on each of the 3 layouts, and the cross-layout model
  EXPECT_TRUE(std::filesystem::exists(dir.path / "models" / "small+big__lmd_code__seed5.ammmodel"));
  const std::size_t code = method_index(s, "lmd_code"), cross = method_index(s, "lmd_code@small+big");
  for (std::size_t l = 0; l < 3; ++l) {
    const MethodRun& c = run_at(s, r, 0, l, cross);
    EXPECT_EQ(c.train_steps, 2 * run_at(s, r, 0, l, code).train_steps) << "both layouts' training episodes";
    EXPECT_EQ(c.model_items, run_at(s, r, 0, 0, cross).model_items) << "one model for every layout";
    for (std::size_t k = 0; k < c.episodes.size(); ++k)
      EXPECT_EQ(c.episodes[k].poles, run_at(s, r, 0, l, code).episodes[k].poles) << "the same test episodes";
  }
  // Not the model of either layout alone.
  EXPECT_NE(model_hash(s, {&s.layouts[0], &s.layouts[1]}, "lmd_code"), model_hash(s, s.layouts[0], "lmd_code"));
  EXPECT_NE(model_hash(s, {&s.layouts[0], &s.layouts[1]}, "lmd_code"),
            model_hash(s, {&s.layouts[1], &s.layouts[0]}, "lmd_code"));
  int paired = 0;
  for (const Comparison& c : r.comparisons) paired += c.method == "lmd_code@small+big" && c.baseline == "lmd_code";
  EXPECT_EQ(paired, 3 * 2 * 2);  // 3 layouts x 2 metrics x (final, mean)
  // Any thread count, and a second run loads the model and reuses every stage.
  const ExperimentResult one = run_experiment(s, RunOptions{1, "", ""});
  for (std::size_t l = 0; l < 3; ++l) expect_same_episodes(run_at(s, one, 0, l, cross), run_at(s, r, 0, l, cross));
  const ExperimentResult again = run_experiment(s, RunOptions{2, out, ""});
  EXPECT_EQ(again.timing.models_trained, 0);
  EXPECT_EQ(again.timing.layouts[2].stages_reused, 3);
  // A change of a source layout makes the cross-layout stages stale, on the third layout too.
  Scenario changed = s;
  changed.layouts[1].count += 5;  // big
  const ExperimentResult after = run_experiment(changed, RunOptions{2, out, ""});
  EXPECT_EQ(after.timing.layouts[2].stages_run, 1);  // mid: the cross-layout method's alone
  EXPECT_EQ(after.timing.layouts[0].stages_run, 1);  // small: likewise (lmd_code on small is unchanged)
}
