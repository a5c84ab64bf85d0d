// to_yaml(): the resolved scenario loads back equal.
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
// to_yaml round trip.

TEST(ScenarioToYaml, RoundTripsTheShippedScenarios) {
  expect_round_trip(builtin_scenario());
  for (const auto& f : scenario_files()) {
    SCOPED_TRACE(f.string());
    expect_round_trip(load_scenario_file(f.string()));
  }
}

TEST(ScenarioToYaml, RoundTripsOverriddenAndAwkwardValues) {
  const Scenario s = load_scenario_text(
      "layouts: [circular, road, rectangular]\n", "t.yaml",
      {"seed=18446744073709551615", "layouts.0.radius=12.345678901234567", "layouts.1.spacing=0.1",
       "layouts.2.min=[-0.30000000000000004, 1e-300]", "robot.orf.range_noise=0.3333333333333333",
       "robot.odometry.translation_noise=5e-324", "domain_shift.train_change_fraction=0.7",
       "actions.rotations_deg=[-359.99999999999994, 0, 45.5]", "output.dir=\"we\\\"ird \\\\ path\\t#: x: 'y' ü\"",
       "name=a-b.c_d", "ics.refine_axis=false", "nnql.fast_index=false", "vpr.engine=faiss", "vpr.init=random",
       "descriptor.seed=18446744073709551615", "nnql.q0=-0.1", "localization.ransac.score_slack=0",
       "methods=[lmd_rrt_none, random, lmd_code]"});
  EXPECT_FALSE(s.nnql.fast_index);
  EXPECT_EQ(s.vpr.engine, PlaceEngine::Faiss);
  EXPECT_EQ(s.output.dir, "we\"ird \\ path\t#: x: 'y' ü");
  EXPECT_EQ(s.layouts[2].rect_min.x, -0.30000000000000004);
  expect_round_trip(s);
}

TEST(ScenarioToYaml, RoundTripsValuesSetInCode) {
  Scenario s;
  LayoutDef d;
  d.radius = std::nextafter(40.0, 41.0);
  d.center = {1.0 / 3, -2.0 / 7};
  d.name = "true";  // a name that is a YAML boolean when unquoted
  s.layouts.push_back(d);
  LayoutDef n;
  n.name = "null";
  n.type = LayoutType::Road;
  n.road_end_x = 1e5;
  n.spacing = 0.5;
  s.layouts.push_back(n);
  s.robot.orf.resolution_deg = 0.1;
  s.robot.orf.rays = 3600;
  s.output.episodes = 0;
  s.domain_shift.test_change_fraction = -0.0;
  expect_round_trip(s);
}

// hashed_yaml(): to_yaml() without the keys added after the pins while at their default
// (ics.axis_rule), so the stage and model hashes of existing scenarios stayed as they were.
TEST(ScenarioToYaml, HashedTextLeavesOutNewKeysAtTheirDefault) {
  const Scenario s = load_scenario_text("layouts: [road]\n", "t.yaml");
  const std::string full = to_yaml(s), hashed = hashed_yaml(s);
  EXPECT_NE(full.find("\n  axis_rule: entropy\n"), std::string::npos);
  EXPECT_EQ(hashed.find("axis_rule"), std::string::npos);
  std::string without = full;
  for (const std::string line : {"  axis_rule: entropy\n", "  reward: detected\n", "  localization_weight: 1\n",
                                 "  ground: none\n", "  ground_range: 20\n", "  n_steps: 1\n"}) {
    ASSERT_NE(full.find(line), std::string::npos) << line;
    without.erase(without.find(line), line.size());
  }
  EXPECT_EQ(hashed, without);  // nothing else left out
  const Scenario r = load_scenario_text("layouts: [road]\n", "t.yaml", {"ics.axis_rule=robust"});
  EXPECT_EQ(r.perception.ics.axis_rule, IcsAxisRule::Robust);
  EXPECT_NE(hashed_yaml(r).find("\n  axis_rule: robust\n"), std::string::npos);
  EXPECT_EQ(load_scenario_text(to_yaml(r), "back.yaml").perception.ics.axis_rule, IcsAxisRule::Robust);
  expect_round_trip(r);
}

TEST(ScenarioToYaml, WritesEveryKey) {
  const std::string y = to_yaml(load_scenario_text("layouts: [road]\n", "t.yaml"));
  // Every key of every section, each at the start of its line (after indentation).
  const std::string keys =
      "name seed layouts type start end_x spacing pole_radius domain_shift train_environments test_environments "
      "train_change_fraction test_change_fraction appearance_probability robot radius orf rays resolution_deg "
      "max_range range_noise dropout odometry translation_noise rotation_noise_deg episode steps start_attempts "
      "start_min_poles "
      "actions translation_steps rotations_deg local_map merge_radius cluster_gap free_resolution ics axis_step_deg "
      "bin_size origin_snap entropy_tolerance bin_phases refine_axis axis_rule descriptor grid cell projection_rows "
      "fold vpr "
      "classes iterations engine init max_descriptors rrf top nnql alpha gamma rho rho_insert q0 epsilon_slope "
      "epsilon_offset epochs reward localization_weight ground ground_range n_steps fast_index localization "
      "success_radius "
      "ransac inlier_radius "
      "max_pair_length "
      "min_pair_length pair_tolerance max_pairs max_iterations stop_score confidence score_slack "
      "refine_iterations max_hypotheses min_score relative_score merge_distance merge_angle_deg methods output dir "
      "episodes";
  std::istringstream in(keys);
  std::string key;
  int n = 0;
  while (in >> key) {
    ++n;
    const bool found = y.find("\n" + key + ":") != std::string::npos || y.find(" " + key + ":") != std::string::npos;
    EXPECT_TRUE(found) << key << " missing in\n" << y;
  }
  EXPECT_EQ(n, 94);
  // Only the layout type's own keys.
  EXPECT_EQ(y.find("center:"), std::string::npos) << y;
  EXPECT_EQ(y.find("count:"), std::string::npos) << y;
}
