// Sweep files (sweep/sweep.h).
#include "sweep/sweep.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/run_metrics.h"
#include "core/text.h"

using namespace amm;

namespace {

namespace fs = std::filesystem;

struct SweepFiles : ::testing::Test {
  fs::path dir = fs::temp_directory_path() / ("amm_sweep_test_" + std::to_string(::getpid()));
  void SetUp() override {
    fs::create_directories(dir);
    write("base.yaml", "name: base\nlayouts: [circular]\nmethods: [random]\n");
  }
  void TearDown() override { fs::remove_all(dir); }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  }
  // The ScenarioError message of loading `text` as a sweep file.
  std::string error(const std::string& text) {
    const std::string path = write("s.yaml", text);
    try {
      load_sweep_file(path);
    } catch (const ScenarioError& e) {
      const std::string what = e.what();
      return what.rfind(path, 0) == 0 ? what.substr(path.size()) : what;
    }
    return "no error";
  }
};

TEST_F(SweepFiles, PointsAndGrid) {
  const Sweep p = load_sweep_file(write(
      "p.yaml", "scenario: base.yaml\nset: [episode.steps=7]\npoints:\n  - nnql.epochs=2\n  - [seed=4, seeds=2]\n"));
  EXPECT_EQ(p.name, "p");
  ASSERT_EQ(p.points.size(), 2u);
  EXPECT_EQ(p.points[0].overrides, std::vector<std::string>{"nnql.epochs=2"});
  EXPECT_EQ(p.points[0].scenario.nnql.epochs, 2);
  EXPECT_EQ(p.points[0].scenario.episode.steps, 7);
  EXPECT_EQ(p.points[1].scenario.seed, 4u);
  EXPECT_EQ(p.points[1].scenario.seeds, 2);

  // The first key varies slowest; the command line's overrides come last.
  const Sweep g = load_sweep_file(write("g.yaml",
                                        "name: grid\nscenario: base.yaml\ngrid:\n  seed: [1, 2]\n  "
                                        "episode.steps: [5, 6, 7]\n"),
                                  {"nnql.epochs=3"});
  EXPECT_EQ(g.name, "grid");
  ASSERT_EQ(g.points.size(), 6u);
  EXPECT_EQ(g.points[1].overrides, (std::vector<std::string>{"seed=1", "episode.steps=6"}));
  EXPECT_EQ(g.points[3].scenario.seed, 2u);
  EXPECT_EQ(g.points[3].scenario.episode.steps, 5);
  EXPECT_EQ(g.points[5].scenario.nnql.epochs, 3);

  // The bytes rank 0 sends give the same points.
  const Sweep back = decode_sweep(encode_sweep(g));
  ASSERT_EQ(back.points.size(), g.points.size());
  for (std::size_t i = 0; i < g.points.size(); ++i) {
    EXPECT_EQ(back.points[i].overrides, g.points[i].overrides);
    EXPECT_EQ(to_yaml(back.points[i].scenario), to_yaml(g.points[i].scenario));
  }
}

// sweep_summary.csv: per point and method the IQM over layouts x replicates of the
// per-replicate values, and P(method > random); random itself has no improvement.
TEST_F(SweepFiles, SummaryHasTheInterquartileMeanAndTheProbabilityOfImprovement) {
  write("two.yaml",
        "name: two\nlayouts: [circular, road]\nmethods: [random, forward]\nseeds: 3\nepisode: {steps: 8}\n"
        "domain_shift: {train_environments: 10, test_environments: 4}\n");
  const Sweep sw =
      load_sweep_file(write("s.yaml", "scenario: two.yaml\npoints:\n  - episode.steps=6\n  - episode.steps=8\n"));
  std::vector<ExperimentResult> results;
  for (const SweepPoint& p : sw.points) results.push_back(run_experiment(p.scenario, RunOptions{1, "", ""}));
  const std::string csv = sweep_summary_csv(sw, results);
  const std::vector<std::string_view> rows = split(csv, '\n');
  ASSERT_EQ(rows[0],
            "point,overrides,method,metric,window,layouts,seeds,iqm,iqm_lo,iqm_hi,improvement_vs_random,"
            "improvement_lo,improvement_hi");
  // 2 points x 2 methods x 2 metrics x 2 windows, and the final empty line.
  ASSERT_EQ(rows.size(), 1u + 16u + 1u);
  // Point 1, forward, detected, final: by hand from the runs.
  const Scenario& s = sw.points[1].scenario;
  std::vector<std::vector<double>> forward(2), random(2);
  for (std::size_t l = 0; l < 2; ++l)
    for (std::size_t k = 0; k < 3; ++k) {
      forward[l].push_back(run_at(s, results[1], k, l, 1).detected_pct().back());
      random[l].push_back(run_at(s, results[1], k, l, 0).detected_pct().back());
    }
  const std::string want =
      "1,\"episode.steps=8\",forward,detected,final,2,3," + format_fixed(interquartile_mean(forward));
  bool found = false;
  for (const std::string_view row : rows) {
    if (!row.starts_with(want)) continue;
    found = true;
    const std::vector<std::string_view> f = split(row, ',');
    ASSERT_EQ(f.size(), 13u);
    EXPECT_EQ(f[10], format_fixed(probability_of_improvement(forward, random)));
    EXPECT_LE(*parse_double(f[8]), *parse_double(f[7]));
    EXPECT_GE(*parse_double(f[9]), *parse_double(f[7]));
  }
  EXPECT_TRUE(found) << want << "\n" << csv;
  EXPECT_NE(csv.find("0,\"episode.steps=6\",random,detected,final,2,3,"), std::string::npos);
  for (const std::string_view row : rows) {
    if (row.find(",random,") != std::string_view::npos) {
      EXPECT_TRUE(row.ends_with(",,,")) << row;
    }
  }
}

// A point tests only the methods its overrides touch: over a learning setting, random and
// forward come from point 0's stages, and every point's curves are a fresh run's.
TEST_F(SweepFiles, APointReusesTheStagesItsOverridesDoNotTouch) {
  write("learn.yaml",
        "name: learn\nlayouts: [circular]\nmethods: [random, forward, lmd_rrt_axis_origin]\nseeds: 2\n"
        "episode: {steps: 8}\ndomain_shift: {train_environments: 12, test_environments: 3}\nvpr: {classes: 20}\n");
  const Sweep sw = load_sweep_file(write("a.yaml", "scenario: learn.yaml\ngrid:\n  nnql.alpha: [0.1, 0.4, 0.1]\n"));
  const std::string out = (dir / "out").string();
  const std::vector<ExperimentResult> results = run_sweep(sw, out, RunOptions{2, "", ""}, false);
  ASSERT_EQ(results.size(), 3u);
  EXPECT_EQ(results[0].timing.layouts[0].stages_run, 6);  // 2 replicates x 3 methods
  EXPECT_EQ(results[0].timing.layouts[0].stages_reused, 0);
  EXPECT_EQ(results[1].timing.layouts[0].stages_run, 2);  // the learned method
  EXPECT_EQ(results[1].timing.layouts[0].stages_reused, 4);
  EXPECT_EQ(results[2].timing.layouts[0].stages_run, 0);  // point 0's scenario again
  EXPECT_EQ(results[2].timing.layouts[0].stages_reused, 6);
  for (std::size_t i = 0; i < results.size(); ++i) {
    EXPECT_EQ(curves_csv(results[i]), curves_csv(run_experiment(sw.points[i].scenario, RunOptions{2, "", ""}))) << i;
    // A point's folder holds every stage of its run.
    EXPECT_EQ(
        std::distance(fs::directory_iterator(out + "/point" + std::to_string(i) + "/stages"), fs::directory_iterator()),
        6);
  }
  EXPECT_NE(curves_csv(results[1]), curves_csv(results[0]));
}

// sweep_summary.csv draws each statistic's resamples from the same stream at every point:
// two points whose runs are the same bytes (a setting no method reads) have the same
// numbers, intervals included (5 replicates, so an interval depends on the draws; with 2
// it is nearly always the two values' range).
TEST_F(SweepFiles, SummaryOfTheSameRunsIsTheSameAtEveryPoint) {
  write("same.yaml",
        "name: same\nlayouts: [circular]\nmethods: [random, forward]\nseeds: 5\nepisode: {steps: 8}\n"
        "domain_shift: {train_environments: 12, test_environments: 3}\n");
  const Sweep sw = load_sweep_file(write("a.yaml", "scenario: same.yaml\ngrid:\n  nnql.alpha: [0.1, 0.4]\n"));
  std::vector<ExperimentResult> results;
  for (const SweepPoint& p : sw.points) results.push_back(run_experiment(p.scenario, RunOptions{1, "", ""}));
  ASSERT_EQ(curves_csv(results[0]), curves_csv(results[1]));
  std::vector<std::string> rows[2];  // per point: each row from its method on
  const std::string summary = sweep_summary_csv(sw, results);
  for (const std::string_view row : split(summary, '\n')) {
    const std::vector<std::string_view> f = split(row, ',');
    if (f.size() != 13u || f[0] == "point") continue;
    rows[std::stoi(std::string(f[0]))].emplace_back(
        row.substr(row.find(",random,") != std::string_view::npos ? row.find(",random,") : row.find(",forward,")));
  }
  ASSERT_EQ(rows[0].size(), 8u);  // 2 methods x 2 metrics x 2 windows
  EXPECT_EQ(rows[1], rows[0]);
  bool wide = false;  // some interval is more than its mean
  for (const std::string& row : rows[0]) {
    const std::vector<std::string_view> f = split(row, ',');  // "", method, metric, window, layouts, seeds, iqm, lo, hi
    wide = wide || (*parse_double(f[7]) < *parse_double(f[6]) && *parse_double(f[8]) > *parse_double(f[6]));
  }
  EXPECT_TRUE(wide) << summary;
}

// sweep_pairs.csv: every other point's methods against the same method at point K,
// episode by episode; the mean paired difference is the difference of the two curves'
// means at t = T, a point that is point K's scenario again differs by exactly 0.
TEST_F(SweepFiles, PairedWithComparesEveryPointWithPointK) {
  write("learn.yaml",
        "name: learn\nlayouts: [circular, road]\nmethods: [random, lmd_rrt_axis_origin]\nseeds: 2\n"
        "episode: {steps: 8}\ndomain_shift: {train_environments: 12, test_environments: 3}\nvpr: {classes: 20}\n");
  const Sweep sw =
      load_sweep_file(write("a.yaml", "scenario: learn.yaml\npaired_with: 1\ngrid:\n  nnql.alpha: [0.4, 0.1, 0.1]\n"));
  EXPECT_EQ(sw.paired_with, 1);
  EXPECT_EQ(decode_sweep(encode_sweep(sw)).paired_with, 1);
  const std::vector<ExperimentResult> results = run_sweep(sw, (dir / "out").string(), RunOptions{2, "", ""}, false);
  const std::string csv = sweep_pairs_csv(sw, results);
  const std::vector<std::string_view> rows = split(csv, '\n');
  // points 0 and 2 x layouts x methods x metrics x windows, and the final empty line
  ASSERT_EQ(rows.size(), 1u + 2 * 2 * 2 * 2 * 2 + 1);
  EXPECT_EQ(rows.back(), "");
  EXPECT_EQ(rows[0], "point,overrides,layout,method,metric,window,seeds,diff,lo,hi");
  const auto curve = [&](std::size_t point, const std::string& layout, const std::string& method) {
    for (const MethodCurve& c : results[point].curves)
      if (c.layout == layout && c.method == method) return c.detected_pct.back();
    return -1.0;
  };
  int learned_differs = 0;
  for (std::size_t j = 1; j + 1 < rows.size(); ++j) {
    const std::string_view row = rows[j];
    const std::vector<std::string_view> f = split(row, ',');
    ASSERT_EQ(f.size(), 10u) << row;
    EXPECT_NE(f[0], "1") << "point K itself has no row";
    EXPECT_EQ(f[6], "2");
    const double diff = *parse_double(f[7]), lo = *parse_double(f[8]), hi = *parse_double(f[9]);
    EXPECT_LE(lo, diff);
    EXPECT_GE(hi, diff);
    if (f[0] == "2" || f[3] == "random") {  // the same episodes: random's never change
      EXPECT_EQ(diff, 0.0) << row;
      EXPECT_EQ(lo, 0.0) << row;
      EXPECT_EQ(hi, 0.0) << row;
    }
    if (f[4] == "detected" && f[5] == "final") {
      EXPECT_NEAR(diff,
                  curve(std::stoul(std::string(f[0])), std::string(f[2]), std::string(f[3])) -
                      curve(1, std::string(f[2]), std::string(f[3])),
                  1e-5)
          << row;
      if (f[0] == "0" && f[3] == "lmd_rrt_axis_origin" && diff != 0.0) ++learned_differs;
    }
  }
  EXPECT_GT(learned_differs, 0) << csv;  // alpha 0.4 plays other episodes somewhere
  // Without paired_with: no pairs.
  EXPECT_EQ(sweep_pairs_csv(load_sweep_file(write("b.yaml", "scenario: learn.yaml\npoints: [seed=1]\n")), {}), "");
}

TEST_F(SweepFiles, PairedWithNeedsThePointsTestEpisodes) {
  EXPECT_EQ(error("scenario: base.yaml\npaired_with: 2\npoints: [nnql.alpha=0.2, nnql.alpha=0.3]\n"),
            ":2:14: 'paired_with' must be in [0, 1], got 2");
  EXPECT_EQ(error("scenario: base.yaml\npaired_with: 0\npoints:\n  - nnql.alpha=0.2\n  - "
                  "domain_shift.test_environments=4\n"),
            ":5:5: point 1 cannot be paired with point 0 ('paired_with'): its 'domain_shift' differs, so its test "
            "episodes are others");
  EXPECT_EQ(error("scenario: base.yaml\npaired_with: 1\ngrid:\n  seed: [1, 2]\n"),
            ":4:3: point 0 cannot be paired with point 1 ('paired_with'): its 'seed' differs, so its test episodes "
            "are others");
}

TEST_F(SweepFiles, ErrorsNameLineAndColumn) {
  EXPECT_EQ(error("scenario: base.yaml\npoint:\n  - seed=2\n"),
            ":2:1: unknown key 'point' in the sweep; did you mean 'points'?");
  EXPECT_EQ(error("points:\n  - seed=2\n"),
            ":1:1: missing required key 'scenario' (the base scenario file, relative to the sweep file)");
  EXPECT_EQ(error("scenario: base.yaml\npoints:\n  - seed\n"),
            ":3:5: expected an override KEY.PATH=VALUE for 'points.0', got 'seed'");
  EXPECT_NE(
      error("scenario: base.yaml\npoints:\n  - [episode.steps=abc]\n").find(":3:5: point 0: --set episode.steps=abc: "),
      std::string::npos);
  EXPECT_NE(error("scenario: base.yaml\ngrid:\n  episode.steps: [3, -1]\n").find(":3:22: 'episode.steps=-1': --set"),
            std::string::npos);
  EXPECT_EQ(error("scenario: base.yaml\npoints: [seed=1]\ngrid: {seed: [1]}\n"),
            ":2:9: give exactly one of 'points' (a list of override lists) and 'grid' (values per key)");
  EXPECT_EQ(error("scenario: base.yaml\npoints: [seed=1]\npoints: [seed=2]\n"),
            ":3:1: duplicate key 'points' (first given at line 2, column 1)");
  EXPECT_EQ(error("scenario: base.yaml\nname: a/b\npoints: [seed=1]\n"),
            ":2:7: 'name' must be 1 to 64 characters from [A-Za-z0-9_.-] (not '.' or '..'), got 'a/b'");
  // Size limits: at most 1000 points.
  std::string big = "scenario: base.yaml\ngrid:\n  seed: [";
  for (int i = 0; i < 40; ++i) big += std::to_string(i) + (i < 39 ? ", " : "]\n");
  big += "  episode.steps: [";
  for (int i = 1; i <= 30; ++i) big += std::to_string(i) + (i < 30 ? ", " : "]\n");
  EXPECT_EQ(error(big), ":4:18: the grid has more than 1000 points");
  // The base scenario's own errors name its file.
  write("bad.yaml", "layouts: [circular]\nepisode: {steps: x}\n");
  EXPECT_NE(error("scenario: bad.yaml\npoints: [seed=1]\n").find("bad.yaml:2:18: expected an integer"),
            std::string::npos);
}

// Sweep files are read by the scenario's YAML tree and typed reader (config/yaml_tree.h,
// config/reader.h): its limits and checks, with messages that name the sweep.
TEST_F(SweepFiles, TheScenarioReadersLimitsAndChecksApply) {
  // Nesting: the 64th list opened (after the top-level map) is one level too deep.
  const std::string deep = "scenario: base.yaml\npoints: " + std::string(70, '[') + std::string(70, ']') + "\n";
  EXPECT_EQ(error(deep), ":2:72: YAML nesting is deeper than 64 levels");
  EXPECT_EQ(error("scenario: base.yaml\npoints: [seed=1]\n" + std::string(2 << 20, '#') + "\n"),
            ": cannot read: larger than 1048576 bytes");
  // Aliases count as the nodes they stand for.
  std::string bomb = "scenario: base.yaml\nset: &a0 [seed=1, seed=1, seed=1, seed=1, seed=1, seed=1, seed=1, seed=1]\n";
  for (int i = 1; i < 8; ++i) {
    bomb += "x" + std::to_string(i) + ": &a" + std::to_string(i) + " [*a" + std::to_string(i - 1);
    for (int k = 1; k < 8; ++k) bomb += ", *a" + std::to_string(i - 1);
    bomb += "]\n";
  }
  EXPECT_NE(error(bomb + "points: [seed=1]\n").find("too many YAML nodes"), std::string::npos) << error(bomb);
  EXPECT_EQ(error("scenario: base.yaml\npoints: [seed=1]\ngrid:\n  seed: [1]\n  seed: [2]\n"),
            ":5:3: duplicate key 'grid.seed' (first given at line 4, column 3)");
  EXPECT_EQ(error("scenario: base.yaml\npoints: !!seq [seed=1]\n"),
            ":2:9: YAML tags are not supported (got 'tag:yaml.org,2002:seq')");
  EXPECT_EQ(error("scenario: base.yaml\npoints: [seed=1]\n---\nx: 1\n"),
            ":3:1: expected a single YAML document, found another one here");
  // The top level is the sweep's, not a scenario's.
  EXPECT_EQ(error("scenario: base.yaml\n\"points\": [seed=1]\n"),
            ":2:1: a key in the sweep must be a plain name, got string 'points'");
  EXPECT_EQ(error("scenario: base.yaml\nzzz: [seed=1]\n"),
            ":2:1: unknown key 'zzz' in the sweep; valid keys: name, scenario, set, points, grid, paired_with");
  EXPECT_EQ(error(""), ":1:1: empty sweep file: expected 'scenario' and 'points' or 'grid'");
  EXPECT_EQ(error("[scenario]\n"), ":1:1: expected a map of sweep keys at the top level, got a list");
  // The reader's descriptions: a plain true/yes is a boolean, a NUL is refused.
  EXPECT_EQ(error("scenario: base.yaml\npoints: yes\n"), ":2:9: expected a list for 'points', got boolean 'yes'");
  EXPECT_EQ(error("scenario: base.yaml\ngrid: true\n"),
            ":2:7: expected a map KEY.PATH: [values] for 'grid', got boolean 'true'");
  EXPECT_EQ(error("scenario: base.yaml\nname: \"a\\0b\"\npoints: [seed=1]\n"),
            ":2:7: a NUL byte (\\0) in 'name' is not allowed");
  EXPECT_EQ(error("scenario: base.yaml\npoints:\n  - [seed=1, [x]]\n"),
            ":3:14: expected a string for 'points.0.1', got a list");
  EXPECT_EQ(error("scenario: base.yaml\ngrid:\n  seed: []\n"),
            ":3:9: 'grid.seed' must have between 1 and 1000 items, got 0");
}

// An override of `set` that the base scenario refuses is named at its node; one of the
// command line is the command line's.
TEST_F(SweepFiles, ASetOverrideThatDoesNotLoadNamesItsNode) {
  EXPECT_EQ(error("scenario: base.yaml\nset: [seeds=2, episode.steps=0]\npoints: [seed=1]\n"),
            ":2:16: 'set.1': --set episode.steps=0: 'episode.steps' must be in [1, 100000], got 0");
  EXPECT_EQ(error("scenario: base.yaml\nset: episode.steps=0\npoints: [seed=1]\n"),
            ":2:6: 'set': --set episode.steps=0: 'episode.steps' must be in [1, 100000], got 0");
  const std::string path = write("s.yaml", "scenario: base.yaml\nset: [seeds=2]\npoints: [seed=1]\n");
  try {
    load_sweep_file(path, {"seeds=0"});
    ADD_FAILURE() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()), "--set seeds=0: 'seeds' must be in [1, 1000], got 0");
  }
}

// A sweep file is told from a scenario by its top-level 'scenario' key.
TEST_F(SweepFiles, IsSweepFile) {
  EXPECT_TRUE(is_sweep_file(write("a.yaml", "scenario: base.yaml\npoints: [seed=1]\n")));
  EXPECT_TRUE(is_sweep_file(write("b.yaml", "scenario: 3\n")));  // then the loader says what is wrong
  EXPECT_FALSE(is_sweep_file((dir / "base.yaml").string()));
  EXPECT_FALSE(is_sweep_file(write("c.yaml", "- scenario\n")));
  EXPECT_FALSE(is_sweep_file(write("d.yaml", "points: [seed=1\nscenario: base.yaml\n")));  // not YAML
  EXPECT_FALSE(is_sweep_file(write("e.yaml", "")));
  EXPECT_FALSE(is_sweep_file((dir / "missing.yaml").string()));
  EXPECT_FALSE(is_sweep_file(dir.string()));
}

TEST(Sweeps, TheShippedExampleLoads) {
  const Sweep s = load_sweep_file(std::string(AMM_SOURCE_DIR) + "/scenarios/sweeps/example.yaml");
  EXPECT_EQ(s.name, "sweep_example");
  ASSERT_EQ(s.points.size(), 4u);
  EXPECT_EQ(s.points[3].overrides, (std::vector<std::string>{"nnql.epochs=3", "localization.dummy_maps=2"}));
  EXPECT_EQ(s.points[3].scenario.seeds, 2);
}

}  // namespace
