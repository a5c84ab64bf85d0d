// The strict scenario loader (config/scenario.h, docs/SCENARIOS.md): defaults, the shipped
// scenarios, values read.
#include "config/scenario.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/scenario_support.h"
#include "tests/support/scenes.h"

using namespace amm;
using namespace amm::test;
namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------
// Defaults and the shipped scenarios.

TEST(Scenario, MinimalFileGivesStructDefaults) {
  const Scenario s = load_scenario_text("layouts: [circular]\n", "t.yaml");
  Scenario expected;
  expected.layouts.push_back(LayoutDef{});
  expect_same(s, expected);
  EXPECT_EQ(s.name, "quick");  // text input without a name
  EXPECT_EQ(s.seed, 1u);
  EXPECT_EQ(s.methods, std::vector<std::string>{"random"});
  EXPECT_EQ(s.output.dir, "");
}

TEST(Scenario, LayoutTypeNamesGiveTheirDefaults) {
  const Scenario s = load_scenario_text("layouts: [circular, road, rectangular]\n", "t.yaml");
  ASSERT_EQ(s.layouts.size(), 3u);
  const LayoutType types[] = {LayoutType::Circular, LayoutType::Road, LayoutType::Rectangular};
  const char* names[] = {"circular", "road", "rectangular"};
  for (int i = 0; i < 3; ++i) {
    LayoutDef expected;
    expected.type = types[i];
    expected.name = names[i];
    expect_same_layout(s.layouts[static_cast<std::size_t>(i)], expected);
  }
}

TEST(Scenario, EmptyOrCommentOnlyTextLacksLayouts) {
  EXPECT_EQ(error_of(""), "t.yaml:1:1: missing required key 'layouts' (a list of layouts, e.g. [circular])");
  EXPECT_EQ(error_of("# nothing here\n"),
            "t.yaml:1:1: missing required key 'layouts' (a list of layouts, e.g. [circular])");
  EXPECT_EQ(error_of("{}"), "t.yaml:1:1: missing required key 'layouts' (a list of layouts, e.g. [circular])");
}

TEST(Scenario, BuiltinIsTheQuickFile) {
  EXPECT_EQ(builtin_scenario_text(), slurp(kSource / "scenarios" / "quick.yaml"));
  const Scenario s = builtin_scenario();
  EXPECT_EQ(s.name, "quick");
  EXPECT_GE(s.layouts.size(), 1u);
  expect_same(s, load_scenario_file((kSource / "scenarios" / "quick.yaml").string()));
}

TEST(Scenario, EveryShippedScenarioLoads) {
  const auto files = scenario_files();
  ASSERT_GE(files.size(), 5u);
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    Scenario s;
    ASSERT_NO_THROW(s = load_scenario_file(f.string()));
    EXPECT_EQ(s.name, f.stem().string());  // each file names itself after its file
  }
}

// fig5_literal.yaml is the paper's values as written; fig5.yaml and the single-layout
// files differ from it in exactly the two documented values (docs/EXPERIMENTS.md).
TEST(Scenario, Fig5HasThePaperValues) {
  const Scenario s = load_scenario_file((kSource / "scenarios" / "fig5_literal.yaml").string());
  Scenario expected;
  expected.name = "fig5_literal";
  for (LayoutType t : kGeneratedLayouts) {
    LayoutDef d;
    d.type = t;
    d.name = t == LayoutType::Circular ? "circular" : t == LayoutType::Road ? "road" : "rectangular";
    expected.layouts.push_back(d);
  }
  expected.methods = {"random", "lmd_rrt_none", "lmd_rrt_axis", "lmd_rrt_axis_origin", "forward", "greedy_oracle"};
  expect_same(s, expected);  // the struct defaults are the paper's values
  Scenario working = expected;
  working.name = "fig5";
  working.vpr.classes = 50;
  working.nnql.unseen = NnqlUnseen::ActionMean;
  working.perception.descriptor.cell = 5.0;
  expect_same(load_scenario_file((kSource / "scenarios" / "fig5.yaml").string()), working);
  for (const char* one : {"fig5_circular", "fig5_road", "fig5_rectangular"}) {
    const Scenario single = load_scenario_file((kSource / "scenarios" / (std::string(one) + ".yaml")).string());
    ASSERT_EQ(single.layouts.size(), 1u);
    EXPECT_EQ(single.methods, expected.methods);
    EXPECT_EQ(single.vpr.classes, 50);
    EXPECT_EQ(single.nnql.unseen, NnqlUnseen::ActionMean);
    EXPECT_EQ(single.perception.descriptor.cell, 5.0);
    EXPECT_EQ(single.localization.local_radius, 0.0);
    const LayoutDef& l = single.layouts[0];
    const auto it =
        std::find_if(s.layouts.begin(), s.layouts.end(), [&](const LayoutDef& d) { return d.type == l.type; });
    ASSERT_NE(it, s.layouts.end());
    expect_same_layout(l, *it);
  }
}

// A tripwire: a config struct that changes size has gained or lost a field, so the
// loader's field tables, to_yaml() and docs/SCENARIOS.md must follow; then update the
// size here. (Not proof: a field can hide in padding. The sizes are those of x86-64 Linux.)
// The reference policies' section: horizon 3 by default, read and written back.
TEST(Scenario, ReferenceHorizon) {
  EXPECT_EQ(builtin_scenario().reference.horizon, 3);
  const Scenario s = builtin_scenario({"reference.horizon=2"});
  EXPECT_EQ(s.reference.horizon, 2);
  EXPECT_EQ(load_scenario_text(to_yaml(s), "<yaml>").reference.horizon, 2);
  EXPECT_NE(to_yaml(s).find("reference:\n  horizon: 2\n"), std::string::npos);
}

TEST(Scenario, ConfigStructsAreAllCovered) {
  const char* hint = " changed: update config/schema.cpp (its field table), docs/SCENARIOS.md and this size";
  EXPECT_EQ(sizeof(Scenario), 800u) << "Scenario" << hint;
  EXPECT_EQ(sizeof(ReferenceDef), 4u) << "ReferenceDef" << hint;
  EXPECT_EQ(sizeof(LayoutDef), 176u) << "LayoutDef" << hint;
  EXPECT_EQ(sizeof(DomainShiftDef), 32u) << "DomainShiftDef" << hint;
  EXPECT_EQ(sizeof(RobotDef), 64u) << "RobotDef" << hint;
  EXPECT_EQ(sizeof(RangeFinderDef), 40u) << "RangeFinderDef" << hint;
  EXPECT_EQ(sizeof(OdometryDef), 16u) << "OdometryDef" << hint;
  EXPECT_EQ(sizeof(EpisodeDef), 12u) << "EpisodeDef" << hint;
  EXPECT_EQ(sizeof(ActionSetDef), 48u) << "ActionSetDef" << hint;
  EXPECT_EQ(sizeof(PerceptionDef), 160u) << "PerceptionDef" << hint;
  EXPECT_EQ(sizeof(LocalMapDef), 64u) << "LocalMapDef" << hint;
  EXPECT_EQ(sizeof(IcsDef), 64u) << "IcsDef" << hint;
  EXPECT_EQ(sizeof(DescriptorDef), 32u) << "DescriptorDef" << hint;
  EXPECT_EQ(sizeof(PlaceClassesDef), 20u) << "PlaceClassesDef" << hint;
  EXPECT_EQ(sizeof(RrfDef), 4u) << "RrfDef" << hint;
  EXPECT_EQ(sizeof(NnqlDef), 112u) << "NnqlDef" << hint;
  EXPECT_EQ(sizeof(LocalizationDef), 168u) << "LocalizationDef" << hint;
  EXPECT_EQ(sizeof(RansacDef), 112u) << "RansacDef" << hint;
  EXPECT_EQ(sizeof(OutputDef), 72u) << "OutputDef" << hint;
}

TEST(Scenario, FileNameIsTheDefaultName) {
  TempDir dir;
  const fs::path p = dir.write("my scenario.yaml", "layouts: [road]\n");
  EXPECT_EQ(load_scenario_file(p.string()).name, "my_scenario");
  const fs::path q = dir.write("named.yaml", "name: other\nlayouts: [road]\n");
  EXPECT_EQ(load_scenario_file(q.string()).name, "other");
}

TEST(Scenario, ValuesAreRead) {
  const Scenario s = load_scenario_text(R"(
name: full-1.x
seed: 18446744073709551615
layouts:
  - {type: circular, name: park, center: [1, -2.5], radius: 7, count: 12, pole_radius: 0.2}
  - type: road
    name: street
    start: [-10, 3]
    end_x: 20
    spacing: 0.5
  - {type: rectangular, min: [0, 0], max: [10, 5], spacing: 2}
domain_shift: {train_environments: 7, test_environments: 3, train_change_fraction: 0.25,
               test_change_fraction: 0, appearance_probability: 1}
robot:
  radius: 0.4
  orf: {rays: 180, resolution_deg: 2, max_range: 12.5, range_noise: 0.01, dropout: 0.5}
  odometry: {translation_noise: 0.02, rotation_noise_deg: 1.5}
episode: {steps: 30, start_attempts: 5}
actions: {translation_steps: [5], rotations_deg: [0, 90, -90]}
local_map: {merge_radius: 0.5, cluster_gap: 0.4, free_resolution: 0.125}
ics: {axis_step_deg: 2, bin_size: 0.5, origin_snap: 0, entropy_tolerance: 0.2, bin_phases: 2, refine_axis: false}
descriptor: {grid: 6, cell: 1.5, projection_rows: 48, fold: 24, seed: 18446744073709551615}
vpr: {classes: 50, iterations: 3, engine: faiss, init: random, max_descriptors: 1000}
rrf: {top: 40}
nnql: {alpha: 0.5, gamma: 0.95, rho: 1, rho_insert: 0.5, q0: -1, epsilon_slope: 0, epsilon_offset: 2, epochs: 3,
       fast_index: false}
localization:
  success_radius: 2
  ransac: {inlier_radius: 0.3, max_pair_length: 15, min_pair_length: 2, pair_tolerance: 0.1, max_pairs: 1000,
           max_iterations: 50, stop_score: 0.6, confidence: 0.9, score_slack: 3, refine_iterations: 0,
           max_hypotheses: 5, min_score: 0.1, relative_score: 0.5, merge_distance: 1, merge_angle_deg: 10}
methods: [random, lmd_rrt_axis_origin]
output: {dir: "out dir/x", episodes: 0}
)",
                                        "t.yaml");
  EXPECT_EQ(s.name, "full-1.x");
  EXPECT_EQ(s.seed, 18446744073709551615ull);
  ASSERT_EQ(s.layouts.size(), 3u);
  EXPECT_EQ(s.layouts[0].name, "park");
  EXPECT_EQ(s.layouts[0].center, (Vec2{1, -2.5}));
  EXPECT_EQ(s.layouts[0].radius, 7);
  EXPECT_EQ(s.layouts[0].count, 12);
  EXPECT_EQ(s.layouts[0].pole_radius, 0.2);
  EXPECT_EQ(s.layouts[1].type, LayoutType::Road);
  EXPECT_EQ(s.layouts[1].name, "street");
  EXPECT_EQ(s.layouts[1].road_start, (Vec2{-10, 3}));
  EXPECT_EQ(s.layouts[1].road_end_x, 20);
  EXPECT_EQ(s.layouts[1].spacing, 0.5);
  EXPECT_EQ(s.layouts[2].type, LayoutType::Rectangular);
  EXPECT_EQ(s.layouts[2].name, "rectangular");
  EXPECT_EQ(s.layouts[2].rect_min, (Vec2{0, 0}));
  EXPECT_EQ(s.layouts[2].rect_max, (Vec2{10, 5}));
  EXPECT_EQ(s.layouts[2].spacing, 2);
  EXPECT_EQ(s.domain_shift.train_environments, 7);
  EXPECT_EQ(s.domain_shift.test_environments, 3);
  EXPECT_EQ(s.domain_shift.train_change_fraction, 0.25);
  EXPECT_EQ(s.domain_shift.test_change_fraction, 0);
  EXPECT_EQ(s.domain_shift.appearance_probability, 1);
  EXPECT_EQ(s.robot.radius, 0.4);
  EXPECT_EQ(s.robot.orf.rays, 180);
  EXPECT_EQ(s.robot.orf.resolution_deg, 2);
  EXPECT_EQ(s.robot.orf.max_range, 12.5);
  EXPECT_EQ(s.robot.orf.range_noise, 0.01);
  EXPECT_EQ(s.robot.orf.dropout, 0.5);
  EXPECT_EQ(s.robot.odometry.translation_noise, 0.02);
  EXPECT_EQ(s.robot.odometry.rotation_noise_deg, 1.5);
  EXPECT_EQ(s.episode.steps, 30);
  EXPECT_EQ(s.episode.start_attempts, 5);
  EXPECT_EQ(s.actions.translation_steps, std::vector<double>{5});
  EXPECT_EQ(s.actions.rotations_deg, (std::vector<double>{0, 90, -90}));
  EXPECT_EQ(s.perception.local_map.merge_radius, 0.5);
  EXPECT_EQ(s.perception.local_map.cluster_gap, 0.4);
  EXPECT_EQ(s.perception.local_map.free_resolution, 0.125);
  EXPECT_EQ(s.perception.ics.axis_step_deg, 2);
  EXPECT_EQ(s.perception.ics.bin_size, 0.5);
  EXPECT_EQ(s.perception.ics.origin_snap, 0);
  EXPECT_EQ(s.perception.ics.entropy_tolerance, 0.2);
  EXPECT_EQ(s.perception.ics.bin_phases, 2);
  EXPECT_FALSE(s.perception.ics.refine_axis);
  EXPECT_EQ(s.perception.descriptor.grid, 6);
  EXPECT_EQ(s.perception.descriptor.cell, 1.5);
  EXPECT_EQ(s.perception.descriptor.projection_rows, 48);
  EXPECT_EQ(s.perception.descriptor.fold, 24);
  EXPECT_EQ(s.perception.descriptor.seed, 18446744073709551615ull);
  EXPECT_EQ(s.vpr.classes, 50);
  EXPECT_EQ(s.vpr.iterations, 3);
  EXPECT_EQ(s.vpr.engine, PlaceEngine::Faiss);
  EXPECT_EQ(s.vpr.init, PlaceInit::Random);
  EXPECT_EQ(s.vpr.max_descriptors, 1000);
  EXPECT_EQ(s.rrf.top, 40);
  EXPECT_EQ(s.nnql.alpha, 0.5);
  EXPECT_EQ(s.nnql.gamma, 0.95);
  EXPECT_EQ(s.nnql.rho, 1);
  EXPECT_EQ(s.nnql.rho_insert, 0.5);
  EXPECT_EQ(s.nnql.q0, -1);
  EXPECT_EQ(s.nnql.epsilon_slope, 0);
  EXPECT_EQ(s.nnql.epsilon_offset, 2);
  EXPECT_EQ(s.nnql.epochs, 3);
  EXPECT_FALSE(s.nnql.fast_index);
  const RansacDef& ransac = s.localization.ransac;
  EXPECT_EQ(s.localization.success_radius, 2);
  EXPECT_EQ(ransac.inlier_radius, 0.3);
  EXPECT_EQ(ransac.max_pair_length, 15);
  EXPECT_EQ(ransac.min_pair_length, 2);
  EXPECT_EQ(ransac.pair_tolerance, 0.1);
  EXPECT_EQ(ransac.max_pairs, 1000u);
  EXPECT_EQ(ransac.max_iterations, 50);
  EXPECT_EQ(ransac.stop_score, 0.6);
  EXPECT_EQ(ransac.confidence, 0.9);
  EXPECT_EQ(ransac.score_slack, 3);
  EXPECT_EQ(ransac.refine_iterations, 0);
  EXPECT_EQ(ransac.max_hypotheses, 5);
  EXPECT_EQ(ransac.min_score, 0.1);
  EXPECT_EQ(ransac.relative_score, 0.5);
  EXPECT_EQ(ransac.merge_distance, 1);
  EXPECT_EQ(ransac.merge_angle_deg, 10);
  EXPECT_EQ(s.methods, (std::vector<std::string>{"random", "lmd_rrt_axis_origin"}));
  EXPECT_EQ(s.output.dir, "out dir/x");
  EXPECT_EQ(s.output.episodes, 0);
  expect_round_trip(s);

  const EpisodeSetup setup = s.episode_setup(s.layouts[0], IcsMode::Axis);
  EXPECT_EQ(setup.pole_radius, 0.2);
  EXPECT_EQ(setup.robot.orf.rays, 180);
  EXPECT_EQ(setup.robot.odometry.rotation_noise_deg, 1.5);
  EXPECT_EQ(setup.actions.rotations_deg.size(), 3u);
  EXPECT_EQ(setup.episode.steps, 30);
  // The perception comes from the scenario, with the layout's pole radius and the ORF range.
  EXPECT_EQ(setup.perception.local_map.merge_radius, 0.5);
  EXPECT_EQ(setup.perception.local_map.pole_radius, 0.2);
  EXPECT_EQ(setup.perception.ics.range, 12.5);
  EXPECT_EQ(setup.perception.descriptor.grid, 6);
  EXPECT_EQ(setup.perception.ics.mode, IcsMode::Axis);
  EXPECT_EQ(s.episode_setup(s.layouts[1], IcsMode::None).pole_radius, 0.1);
  EXPECT_EQ(s.episode_setup(s.layouts[1], IcsMode::None).perception.local_map.pole_radius, 0.1);
}

TEST(Scenario, AnchorsAndAliasesAreExpanded) {
  const Scenario s = load_scenario_text(
      "layouts:\n  - &park {type: circular, radius: 9}\n  - {type: road, pole_radius: 0.3}\n"
      "actions: {translation_steps: &steps [3, 6], rotations_deg: [0]}\n",
      "t.yaml");
  EXPECT_EQ(s.layouts[0].radius, 9);
  EXPECT_EQ(s.actions.translation_steps, (std::vector<double>{3, 6}));
  // An alias is a copy, so it is validated like any other value (here: a duplicate name).
  EXPECT_NE(error_of("layouts:\n  - &a {type: circular}\n  - *a\n").find("duplicate layout name 'circular'"),
            std::string::npos);
}
