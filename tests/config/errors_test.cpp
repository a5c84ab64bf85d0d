// The scenario loader's errors: FILE:LINE:COL: message, limits, unreadable files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "config/scenario.h"
#include "tests/support/scenario_support.h"
#include "tests/support/scenes.h"

using namespace amm;
using namespace amm::test;
namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------
// Errors: FILE:LINE:COL: message.

struct BadCase {
  const char* text;
  int line;
  const char* at;       // the text on that line the column must point to (nullptr: column 1)
  const char* message;  // a substring of the message after the location
};

// The column of `at` on line `line` of `text` (1-based).
int column_of(const std::string& text, int line, const char* at) {
  if (!at) return 1;
  std::istringstream in(text);
  std::string l;
  for (int i = 0; i < line; ++i) std::getline(in, l);
  const auto p = l.find(at);
  return p == std::string::npos ? -1 : static_cast<int>(p) + 1;
}

const BadCase kBadCases[] = {
    // unknown keys
    {"layout: [circular]\n", 1, nullptr, "unknown key 'layout'; did you mean 'layouts'?"},
    {"layouts: [circular]\nrobot:\n  orf:\n    max_rang: 3\n", 4, "max_rang",
     "unknown key 'robot.orf.max_rang'; did you mean 'max_range'?"},
    {"layouts: [circular]\nrobot:\n  orf:\n    zzz: 3\n", 4, "zzz",
     "unknown key 'robot.orf.zzz'; valid keys: rays, resolution_deg, max_range, range_noise, dropout"},
    {"layouts: [circular]\ndescriptors: {grid: 4}\n", 2, nullptr,
     "unknown key 'descriptors'; did you mean 'descriptor'?"},
    {"layouts: [circular]\nzzz: 1\n", 2, nullptr, "unknown key 'zzz'; valid keys: name, seed, seeds, layouts"},
    {"layouts:\n  - {type: circular, radious: 3}\n", 2, "radious",
     "unknown key 'layouts.0.radious'; did you mean 'radius'?"},
    // wrong types
    {"layouts: [circular]\nrobot:\n  orf:\n    max_range: abc\n", 4, "abc",
     "expected a number for 'robot.orf.max_range', got 'abc'"},
    {"layouts: [circular]\nrobot:\n  orf:\n    max_range: true\n", 4, "true",
     "expected a number for 'robot.orf.max_range', got boolean 'true'"},
    {"layouts: [circular]\nrobot: {radius: [1]}\n", 2, "[1]", "expected a number for 'robot.radius', got a list"},
    {"layouts: [circular]\nseed: \"3\"\n", 2, "\"3\"", "expected a non-negative integer for 'seed', got string '3'"},
    {"layouts: [circular]\nseed: -1\n", 2, "-1", "expected a non-negative integer for 'seed', got '-1'"},
    {"layouts:\n  - {type: circular, count: 1.5}\n", 2, "1.5", "expected an integer for 'layouts.0.count', got '1.5'"},
    {"layouts:\n  - {type: circular, count: yes}\n", 2, "yes",
     "expected an integer for 'layouts.0.count', got boolean 'yes'"},
    {"layouts: [circular]\nrobot:\n", 2, nullptr, "expected a map for 'robot', got null"},
    {"layouts: [circular]\nepisode:\n  steps:\n", 3, "steps", "expected an integer for 'episode.steps', got null"},
    {"layouts: [circular]\nrobot: [1, 2]\n", 2, "[1", "expected a map for 'robot', got a list"},
    {"hello\n", 1, nullptr, "expected a map of sections at the top level, got 'hello'"},
    {"layouts: circular\n", 1, "circular", "expected a list for 'layouts', got 'circular'"},
    {"layouts: [[1]]\n", 1, "[1]", "expected a layout type name or a map for 'layouts.0', got a list"},
    {"layouts:\n  - {type: circular, center: [1, 2, 3]}\n", 2, "[1, 2, 3]",
     "expected a point [x, y] for 'layouts.0.center', got a list of 3"},
    {"layouts:\n  - {type: circular, center: [1, x]}\n", 2, "x]",
     "expected a number for 'layouts.0.center.1', got 'x'"},
    {"layouts: [circular]\nmethods: random\n", 2, "random", "expected a list for 'methods', got 'random'"},
    {"layouts: [circular]\noutput: {dir: [a]}\n", 2, "[a]", "expected a string for 'output.dir', got a list"},
    {"layouts: [circular]\nseed: !!int 3\n", 2, "!!int", "YAML tags are not supported"},
    // out of range
    {"layouts: [circular]\nrobot:\n  orf:\n    dropout: 1\n", 4, "1", "'robot.orf.dropout' must be in [0, 1), got 1"},
    {"layouts: [circular]\nrobot:\n  orf:\n    rays: 0\n", 4, "0", "'robot.orf.rays' must be in [1, 36000], got 0"},
    {"layouts: [circular]\nrobot:\n  orf:\n    max_range: 0\n", 4, "0",
     "'robot.orf.max_range' must be in (0, 10000], got 0"},
    {"layouts: [circular]\nrobot:\n  orf:\n    range_noise: -0.5\n", 4, "-0.5",
     "'robot.orf.range_noise' must be in [0, 10000], got -0.5"},
    {"layouts: [circular]\nrobot:\n  orf:\n    resolution_deg: 0\n", 4, "0",
     "'robot.orf.resolution_deg' must be in (0, 360], got 0"},
    {"layouts: [circular]\nrobot: {radius: 0}\n", 2, "0}", "'robot.radius' must be in (0, 100], got 0"},
    {"layouts: [circular]\nrobot: {odometry: {rotation_noise_deg: -1}}\n", 2, "-1",
     "'robot.odometry.rotation_noise_deg' must be in [0, 360], got -1"},
    {"layouts: [circular]\ndomain_shift: {train_change_fraction: 1.5}\n", 2, "1.5",
     "'domain_shift.train_change_fraction' must be in [0, 1], got 1.5"},
    {"layouts: [circular]\ndomain_shift: {train_environments: 0}\n", 2, "0}",
     "'domain_shift.train_environments' must be in [1, 100000], got 0"},
    {"layouts: [circular]\ndomain_shift: {test_environments: 100001}\n", 2, "100001",
     "'domain_shift.test_environments' must be in [1, 100000], got 100001"},
    {"layouts: [circular]\nepisode: {steps: 0}\n", 2, "0}", "'episode.steps' must be in [1, 100000], got 0"},
    {"layouts: [circular]\noutput: {episodes: 1001}\n", 2, "1001", "'output.episodes' must be in [0, 1000], got 1001"},
    {"layouts:\n  - {type: circular, count: 0}\n", 2, "0}", "'layouts.0.count' must be in [1, 1000000], got 0"},
    {"layouts:\n  - {type: circular, count: 99999999999999999999}\n", 2, "9999",
     "'layouts.0.count' must be in [1, 1000000], got 99999999999999999999"},
    {"layouts:\n  - {type: circular, radius: -1}\n", 2, "-1", "'layouts.0.radius' must be in (0, 100000], got -1"},
    {"layouts:\n  - {type: road, spacing: 0}\n", 2, "0}", "'layouts.0.spacing' must be in (0, 100000], got 0"},
    {"layouts:\n  - {type: road, pole_radius: 0}\n", 2, "0}", "'layouts.0.pole_radius' must be in (0, 100], got 0"},
    {"layouts:\n  - {type: circular, center: [1e6, 0]}\n", 2, "1e6",
     "'layouts.0.center.0' must be in [-100000, 100000], got 1e6"},
    {"layouts: [circular]\nseed: 18446744073709551616\n", 2, "1844",
     "'seed' must be in [0, 18446744073709551615], got 18446744073709551616"},
    {"layouts: [circular]\nactions: {rotations_deg: [0, 360]}\n", 2, "360",
     "'actions.rotations_deg.1' must be in (-360, 360), got 360"},
    {"layouts: [circular]\nactions: {translation_steps: [10, -5]}\n", 2, "-5",
     "'actions.translation_steps.1' must be in (0, 10000], got -5"},
    {"layouts: [circular]\nactions: {translation_steps: []}\n", 2, "[]",
     "'actions.translation_steps' must have between 1 and 100 items, got 0"},
    {"layouts: [circular]\nactions: {translation_steps: [10, 10]}\n", 2, "10]",
     "'actions.translation_steps.1' repeats 'actions.translation_steps.0'"},
    {"layouts: [circular]\nactions: {rotations_deg: [90, -270]}\n", 2, "-270",
     "'actions.rotations_deg.1' repeats 'actions.rotations_deg.0'"},
    // choices added in round 4 of docs/EXPERIMENTS.md
    {"layouts: [road]\nics: {sign: sparse_sid}\n", 2, "sparse_sid",
     "unknown value 'sparse_sid' for 'ics.sign'; did you mean 'sparse_side'?"},
    {"layouts: [road]\nics:\n  sign: forward\n", 3, "forward",
     "unknown value 'forward' for 'ics.sign'; valid values: heading, sparse_side"},
    // ics.axis_rule (docs/EXPERIMENTS.md, "ICS axis under domain shift")
    {"layouts: [road]\nics: {axis_rule: robus}\n", 2, "robus",
     "unknown value 'robus' for 'ics.axis_rule'; did you mean 'robust'?"},
    {"layouts: [road]\nics:\n  axis_rule: ransac\n", 3, "ransac",
     "unknown value 'ransac' for 'ics.axis_rule'; valid values: entropy, robust"},
    {"layouts: [road]\nics: {axis_rule: 1}\n", 2, "1}", "unknown value '1' for 'ics.axis_rule'"},
    {"layouts: [road]\nnnql: {target: montecarlo}\n", 2, "montecarlo",
     "unknown value 'montecarlo' for 'nnql.target'; did you mean 'monte_carlo'?"},
    {"layouts: [road]\nnnql: {unseen: known}\n", 2, "known", "unknown value 'known' for 'nnql.unseen'"},
    // nnql.reward (docs/DESIGN.md, "Rewards")
    {"layouts: [road]\nnnql: {reward: localisation}\n", 2, "localisation",
     "unknown value 'localisation' for 'nnql.reward'; did you mean 'localization'?"},
    {"layouts: [road]\nnnql:\n  reward: poles\n", 3, "poles",
     "unknown value 'poles' for 'nnql.reward'; valid values: detected, localization, mixed"},
    {"layouts: [road]\nnnql: {localization_weight: -1}\n", 2, "-1}",
     "'nnql.localization_weight' must be in [0, 1000000], got -1"},
    {"layouts: [road]\nnnql: {n_steps: 0}\n", 2, "0}", "'nnql.n_steps' must be in [1, 1000], got 0"},
    // nnql.ground (docs/DESIGN.md, "NNQL: a state that shows new ground")
    {"layouts: [road]\nnnql: {ground: ahaed}\n", 2, "ahaed",
     "unknown value 'ahaed' for 'nnql.ground'; did you mean 'ahead'?"},
    {"layouts: [road]\nnnql:\n  ground: frontier\n", 3, "frontier",
     "unknown value 'frontier' for 'nnql.ground'; valid values: none, ahead, ahead_behind, axis"},
    {"layouts: [road]\nnnql: {ground_range: 0.5}\n", 2, "0.5}", "'nnql.ground_range' must be in [1, 1000], got 0.5"},
    // the reference policies (docs/SCENARIOS.md, `reference`)
    {"layouts: [road]\nreference: {horizon: 0}\n", 2, "0}", "'reference.horizon' must be in [1, 5], got 0"},
    {"layouts: [road]\nreference: {horizon: 6}\n", 2, "6}", "'reference.horizon' must be in [1, 5], got 6"},
    {"layouts: [road]\nreference: {depth: 2}\n", 2, "depth", "unknown key 'reference.depth'; valid keys: horizon"},
    // names
    {"name: a b\nlayouts: [circular]\n", 1, "a b", "'name' must be 1 to 64 characters from [A-Za-z0-9_.-]"},
    {"name: ..\nlayouts: [circular]\n", 1, "..", "(not '.' or '..'), got '..'"},
    {"layouts:\n  - {type: road, name: a/b}\n", 2, "a/b", "'layouts.0.name' must be 1 to 64 characters"},
    // layouts
    {"layouts: []\n", 1, "[]", "'layouts' must have between 1 and 64 items, got 0"},
    {"layouts: [circular, circular]\n", 1, "circular]",
     "duplicate layout name 'circular' (also 'layouts.0'); give each layout a distinct 'name'"},
    {"layouts:\n  - {type: road, name: x}\n  - {type: circular, name: x}\n", 3, "x}", "duplicate layout name 'x'"},
    {"layouts: [circuler]\n", 1, "circuler",
     "unknown layout type 'circuler' for 'layouts.0'; did you mean 'circular'?"},
    {"layouts:\n  - {type: hexagon}\n", 2, "hexagon",
     "unknown layout type 'hexagon' for 'layouts.0.type'; valid types: circular, road, rectangular, file"},
    {"layouts:\n  - {radius: 3}\n", 2, "{", "missing required key 'layouts.0.type'"},
    {"layouts:\n  - type: road\n    radius: 3\n", 3, "radius",
     "key 'radius' is not valid for layout type 'road'; valid keys: type, name, pole_radius, start, end_x, spacing"},
    {"layouts:\n  - type: circular\n    path: x.csv\n", 3, "path",
     "key 'path' is not valid for layout type 'circular'"},
    {"layouts: [file]\n", 1, "file", "layout type 'file' needs a 'path'"},
    {"layouts:\n  - type: file\n", 2, "type", "missing required key 'layouts.0.path' for layout type 'file'"},
    {"layouts:\n  - {type: file, path: \"\"}\n", 2, "\"\"", "'layouts.0.path' must not be empty"},
    {"layouts:\n  - {type: file, path: does-not-exist.csv}\n", 2, "does-not",
     "does-not-exist.csv': No such file or directory"},
    {"layouts:\n  - {type: road, start: [10, 0], end_x: 5}\n", 2, "5}",
     "'layouts.0.end_x' (5) must be greater than start.x (10)"},
    {"layouts:\n  - {type: rectangular, min: [0, 0], max: [10, 0]}\n", 2, "[10",
     "'layouts.0.max' must be greater than 'layouts.0.min' in both x and y"},
    // methods
    {"layouts: [circular]\nmethods: [randon]\n", 2, "randon",
     "unknown method 'randon' in 'methods.0'; did you mean 'random'?"},
    {"layouts: [circular]\nmethods: [nnql_xyz]\n", 2, "nnql",
     "unknown method 'nnql_xyz' in 'methods.0'; known methods: random"},
    {"layouts: [circular]\nmethods: [random, random]\n", 2, "random]", "'methods.1' repeats 'methods.0'"},
    // transfers NAME@LAYOUT: a learned method, a layout of the scenario
    {"layouts: [circular, road]\nmethods: [random@road]\n", 2, "random@",
     "transfer 'random@road' in 'methods.0': NAME@LAYOUT needs a learned method before the '@'"},
    {"layouts: [circular, road]\nmethods: [lmd_code@rectangular]\n", 2, "lmd_code@",
     "transfer 'lmd_code@rectangular' in 'methods.0': NAME@LAYOUT needs one of the scenario's layout names after "
     "the '@' (circular, road; several joined by '+'), got 'rectangular'"},
    {"layouts: [circular]\nmethods: [\"lmd_code@\"]\n", 2, "\"lmd_code@",
     "needs one of the scenario's layout names after the '@' (circular; several joined by '+'), got ''"},
    // cross-layout transfers NAME@A+B
    {"layouts: [circular, road]\nmethods: [lmd_code@road+park]\n", 2, "lmd_code@",
     "transfer 'lmd_code@road+park' in 'methods.0': NAME@LAYOUT needs one of the scenario's layout names after "
     "the '@' (circular, road; several joined by '+'), got 'park'"},
    {"layouts: [circular, road]\nmethods: [\"lmd_code@road+\"]\n", 2, "\"lmd_code@",
     "layout names after the '@' (circular, road; several joined by '+'), got ''"},
    {"layouts: [circular, road]\nmethods: [lmd_code@road+road]\n", 2, "lmd_code@",
     "transfer 'lmd_code@road+road' in 'methods.0': NAME@A+B names layout 'road' twice"},
    {"layouts: [circular, road]\nmethods: [lmd_code@road, lmd_code@road]\n", 2, "lmd_code@road]",
     "'methods.1' repeats 'methods.0'"},
    {"layouts: [circular]\nmethods: []\n", 2, "[]", "'methods' must have between 1 and 64 items, got 0"},
    // cross-field and size limits
    {"layouts: [circular]\nrobot:\n  orf:\n    rays: 720\n", 4, "720",
     "rays * resolution_deg must be at most 360 degrees (the rays would overlap), got 720 * 1 = 720"},
    {"layouts: [circular]\nrobot:\n  orf:\n    rays: 361\n    resolution_deg: 1\n", 5, "1",
     "rays * resolution_deg must be at most 360 degrees"},
    {"layouts:\n  - {type: road, end_x: 100000, spacing: 0.1}\n", 2, "0.1",
     "layout 'road' with 1000 training and 100 test environments would generate about 2662001331 poles in total; "
     "the limit is 2000000000"},
    {"layouts:\n  - {type: road, spacing: 1e-5}\n", 2, "1e-5",
     "layout 'road' would have about 200000001 poles; the limit is 10000000"},
    {"layouts:\n  - {type: rectangular, spacing: 1e-4}\ndomain_shift: {train_environments: 10}\n", 2, "1e-4",
     "layout 'rectangular' would have about 16000001 poles"},
    {"layouts:\n  - {type: circular, count: 1000000}\ndomain_shift:\n  train_environments: 2000\n", 4, "2000",
     "layout 'circular' with 2000 training and 100 test environments would generate about"},
    // agent sections
    {"layouts: [circular]\nics: {refine_axis: yes}\n", 2, "yes",
     "expected a boolean (true or false) for 'ics.refine_axis', got boolean 'yes'"},
    {"layouts: [circular]\nnnql: {fast_index: 1}\n", 2, "1}",
     "expected a boolean (true or false) for 'nnql.fast_index'"},
    {"layouts: [circular]\nvpr: {engine: fais}\n", 2, "fais",
     "unknown value 'fais' for 'vpr.engine'; did you mean 'faiss'?"},
    {"layouts: [circular]\nvpr: {init: zzz}\n", 2, "zzz",
     "unknown value 'zzz' for 'vpr.init'; valid values: kmeans++, random"},
    {"layouts: [circular]\nvpr: {classes: 0}\n", 2, "0}", "'vpr.classes' must be in [1, 1000000], got 0"},
    {"layouts: [circular]\nrrf: {top: 41}\n", 2, "41", "'rrf.top' must be in [1, 40], got 41"},
    {"layouts: [circular]\ndescriptor:\n  projection_rows: 16\n", 3, "16",
     "'descriptor.fold' (32) must not exceed 'descriptor.projection_rows' (16)"},
    {"layouts: [circular]\ndescriptor: {fold: 33}\n", 2, "33", "'descriptor.fold' must be in [1, 32], got 33"},
    {"layouts: [circular]\ndescriptor: {seed: -1}\n", 2, "-1",
     "expected a non-negative integer for 'descriptor.seed', got '-1'"},
    {"layouts: [circular]\nics: {bin_phases: 17}\n", 2, "17", "'ics.bin_phases' must be in [1, 16], got 17"},
    {"layouts: [circular]\nics: {mode: axis}\n", 2, "mode", "unknown key 'ics.mode'"},
    {"layouts: [circular]\nlocal_map: {pole_radius: 0.2}\n", 2, "pole_radius", "unknown key 'local_map.pole_radius'"},
    {"layouts: [circular]\nlocal_map: {free_resolution: 0.001}\n", 2, "0.001",
     "'local_map.free_resolution' must be in [0.01, 10], got 0.001"},
    {"layouts: [circular]\nnnql: {alpha: 1.5}\n", 2, "1.5", "'nnql.alpha' must be in [0, 1], got 1.5"},
    {"layouts: [circular]\nnnql: {epsilon_offset: 0}\n", 2, "0}", "'nnql.epsilon_offset' must be in (0, 1000000000]"},
    {"layouts: [circular]\nnnql: {epochs: 0}\n", 2, "0}", "'nnql.epochs' must be in [1, 1000], got 0"},
    {"layouts: [circular]\nmethods: [lmd_code]\nepisode: {steps: 200}\nnnql:\n  epochs: 1000\n", 5, "1000",
     "training would take 200000000 steps (domain_shift.train_environments * episode.steps * nnql.epochs)"},
    {"layouts: [circular]\nlocalization: {success_radius: 0}\n", 2, "0}",
     "'localization.success_radius' must be in (0, 1000], got 0"},
    {"layouts: [circular]\nlocalization:\n  ransac: {min_pair_length: 30}\n", 3, "30",
     "'localization.ransac.min_pair_length' (30) must not exceed 'localization.ransac.max_pair_length' (20)"},
    {"layouts: [circular]\nlocalization:\n  ransac: {pair_tolerance: 0.5}\n", 3, "0.5",
     "'localization.ransac.pair_tolerance' (0.5) must not exceed 'localization.ransac.inlier_radius' (0.2)"},
    {"layouts: [circular]\nlocalization:\n  ransac: {score_slack: -1}\n", 3, "-1",
     "'localization.ransac.score_slack' must be in [0, 1000], got -1"},
    {"layouts: [circular]\nlocalization:\n  ransac: {confidence: 1}\n", 3, "1}",
     "'localization.ransac.confidence' must be in (0, 1), got 1"},
    {"layouts: [circular]\nlocalization:\n  ransac: {max_pairs: 0}\n", 3, "0}",
     "'localization.ransac.max_pairs' must be in [1, 1000000000], got 0"},
    {"layouts: [circular]\nlocalization:\n  ransac: {max_pairs: 99999999999999999999}\n", 3, "9999",
     "'localization.ransac.max_pairs' must be in [0, 18446744073709551615]"},
    {"layouts: [circular]\nlocalization:\n  ransac: {max_pairs: 18446744073709551615}\n", 3, "1844",
     "'localization.ransac.max_pairs' must be in [1, 1000000000], got 18446744073709551615"},
    // YAML structure
    {"layouts: [circular\n", 2, nullptr, "YAML syntax error: end of sequence flow not found"},
    {"layouts: [circular]\nseed: 1\nseed: 2\n", 3, nullptr, "duplicate key 'seed' (first given at line 2, column 1)"},
    {"layouts: [circular]\nrobot:\n  radius: 1\n  orf: {rays: 3, rays: 4}\n", 4, "rays: 4",
     "duplicate key 'robot.orf.rays' (first given at line 4, column 9)"},
    {"layouts: [circular]\n? [a]\n: 1\n", 2, "[a]", "a key in the scenario must be a plain name, got a list"},
    {"layouts: [circular]\n\"seed\": 3\n", 2, "\"seed\"",
     "a key in the scenario must be a plain name, got string 'seed'"},
    {"layouts: [circular]\nrobot: {'radius': 1}\n", 2, "'radius'",
     "a key in 'robot' must be a plain name, got string 'radius'"},
    {"layouts: [circular]\n---\nseed: 2\n", 2, nullptr, "expected a single YAML document, found another one here"},
};

TEST(ScenarioErrors, TableOfBadScenarios) {
  for (const BadCase& c : kBadCases) {
    SCOPED_TRACE(c.text);
    const std::string msg = error_of(c.text);
    const int col = column_of(c.text, c.line, c.at);
    ASSERT_GT(col, 0) << "bad test case: marker not on its line";
    const std::string where = "t.yaml:" + std::to_string(c.line) + ":" + std::to_string(col) + ": ";
    EXPECT_EQ(msg.rfind(where, 0), 0u) << "expected location " << where << " in: " << msg;
    EXPECT_NE(msg.find(c.message), std::string::npos) << "expected '" << c.message << "' in: " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}

TEST(ScenarioErrors, TooManyActions) {
  std::string steps;
  for (int i = 1; i <= 50; ++i) steps += (i > 1 ? ", " : "") + std::to_string(i);
  const std::string msg = error_of("layouts: [circular]\nactions:\n  translation_steps: [" + steps +
                                   "]\n  rotations_deg: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]\n");
  EXPECT_EQ(msg, "t.yaml:4:18: the action set would have 102000 actions; the limit is 100000");
}

TEST(ScenarioErrors, DeepNestingIsRejectedBeforeItRecursesFar) {
  const std::string deep = "layouts: " + std::string(100000, '[') + std::string(100000, ']') + "\n";
  const std::string msg = error_of(deep);
  EXPECT_NE(msg.find("t.yaml:1:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("YAML nesting is deeper than 64 levels"), std::string::npos) << msg;
  std::string block = "layouts:\n";
  for (int i = 0; i < 200; ++i) block += std::string(static_cast<std::size_t>(i) + 1, ' ') + "- \n";
  EXPECT_NE(error_of(block).find("deeper than 64"), std::string::npos);
}

TEST(ScenarioErrors, AliasBombIsRejected) {
  // "Billion laughs": each level is a list of ten aliases of the previous one.
  std::ostringstream bomb;
  bomb << "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i < 9; ++i) {
    bomb << 'a' << i << ": &a" << i << " [*a" << i - 1;
    for (int k = 1; k < 10; ++k) bomb << ", *a" << i - 1;
    bomb << "]\n";
  }
  const std::string text = bomb.str();
  EXPECT_NE(error_of(text).find("too many YAML nodes"), std::string::npos) << error_of(text);
}

TEST(ScenarioErrors, HugeInputIsRejected) {
  const std::string text = "layouts: [circular]\n" + std::string(2 << 20, '#') + "\n";
  EXPECT_NE(error_of(text).find("larger than 1048576 bytes"), std::string::npos);
}

TEST(ScenarioErrors, UnreadableScenarioFile) {
  EXPECT_EQ(file_error_of("/nonexistent-amm/x.yaml"),
            "/nonexistent-amm/x.yaml: cannot read: No such file or directory");
  TempDir dir;
  EXPECT_EQ(file_error_of(dir.path().string()), dir.path().string() + ": cannot read: Is a directory");
}

TEST(ScenarioErrors, ErrorsInAFileNameTheFile) {
  TempDir dir;
  const fs::path p = dir.write("bad.yaml", "layouts: [circular]\nepisode:\n  steps: many\n");
  EXPECT_EQ(file_error_of(p.string()), p.string() + ":3:10: expected an integer for 'episode.steps', got 'many'");
}
