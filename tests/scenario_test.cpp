// The strict scenario loader (eval/scenario.h, docs/SCENARIOS.md).
#include "eval/scenario.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace amm;
namespace fs = std::filesystem;

namespace {

const fs::path kSource = AMM_SOURCE_DIR;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The message of the ScenarioError the text raises, or "(no error)".
std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {},
                     const std::string& origin = "t.yaml") {
  try {
    load_scenario_text(text, origin, overrides);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string file_error_of(const std::string& path) {
  try {
    load_scenario_file(path);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "(no error)";
}

void expect_same_layout(const LayoutDef& a, const LayoutDef& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.type, b.type);
  EXPECT_EQ(a.center, b.center);
  EXPECT_EQ(a.radius, b.radius);
  EXPECT_EQ(a.count, b.count);
  EXPECT_EQ(a.road_start, b.road_start);
  EXPECT_EQ(a.road_end_x, b.road_end_x);
  EXPECT_EQ(a.rect_min, b.rect_min);
  EXPECT_EQ(a.rect_max, b.rect_max);
  EXPECT_EQ(a.spacing, b.spacing);
  EXPECT_EQ(a.file, b.file);
  EXPECT_EQ(a.pole_radius, b.pole_radius);
}

// Field by field, doubles compared exactly.
void expect_same(const Scenario& a, const Scenario& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.seed, b.seed);
  ASSERT_EQ(a.layouts.size(), b.layouts.size());
  for (std::size_t i = 0; i < a.layouts.size(); ++i) {
    SCOPED_TRACE("layout " + std::to_string(i));
    expect_same_layout(a.layouts[i], b.layouts[i]);
  }
  EXPECT_EQ(a.domain_shift.train_environments, b.domain_shift.train_environments);
  EXPECT_EQ(a.domain_shift.test_environments, b.domain_shift.test_environments);
  EXPECT_EQ(a.domain_shift.train_change_fraction, b.domain_shift.train_change_fraction);
  EXPECT_EQ(a.domain_shift.test_change_fraction, b.domain_shift.test_change_fraction);
  EXPECT_EQ(a.domain_shift.appearance_probability, b.domain_shift.appearance_probability);
  EXPECT_EQ(a.robot.radius, b.robot.radius);
  EXPECT_EQ(a.robot.orf.rays, b.robot.orf.rays);
  EXPECT_EQ(a.robot.orf.resolution_deg, b.robot.orf.resolution_deg);
  EXPECT_EQ(a.robot.orf.max_range, b.robot.orf.max_range);
  EXPECT_EQ(a.robot.orf.range_noise, b.robot.orf.range_noise);
  EXPECT_EQ(a.robot.orf.dropout, b.robot.orf.dropout);
  EXPECT_EQ(a.robot.odometry.translation_noise, b.robot.odometry.translation_noise);
  EXPECT_EQ(a.robot.odometry.rotation_noise_deg, b.robot.odometry.rotation_noise_deg);
  EXPECT_EQ(a.episode.steps, b.episode.steps);
  EXPECT_EQ(a.episode.start_attempts, b.episode.start_attempts);
  EXPECT_EQ(a.actions.translation_steps, b.actions.translation_steps);
  EXPECT_EQ(a.actions.rotations_deg, b.actions.rotations_deg);
  const PerceptionDef &pa = a.perception, &pb = b.perception;
  EXPECT_EQ(pa.local_map.merge_radius, pb.local_map.merge_radius);
  EXPECT_EQ(pa.local_map.cluster_gap, pb.local_map.cluster_gap);
  EXPECT_EQ(pa.local_map.free_resolution, pb.local_map.free_resolution);
  EXPECT_EQ(pa.local_map.pole_radius, pb.local_map.pole_radius);
  EXPECT_EQ(pa.ics.mode, pb.ics.mode);
  EXPECT_EQ(pa.ics.axis_step_deg, pb.ics.axis_step_deg);
  EXPECT_EQ(pa.ics.bin_size, pb.ics.bin_size);
  EXPECT_EQ(pa.ics.origin_snap, pb.ics.origin_snap);
  EXPECT_EQ(pa.ics.range, pb.ics.range);
  EXPECT_EQ(pa.ics.entropy_tolerance, pb.ics.entropy_tolerance);
  EXPECT_EQ(pa.ics.bin_phases, pb.ics.bin_phases);
  EXPECT_EQ(pa.ics.refine_axis, pb.ics.refine_axis);
  EXPECT_EQ(pa.descriptor.grid, pb.descriptor.grid);
  EXPECT_EQ(pa.descriptor.cell, pb.descriptor.cell);
  EXPECT_EQ(pa.descriptor.projection_rows, pb.descriptor.projection_rows);
  EXPECT_EQ(pa.descriptor.fold, pb.descriptor.fold);
  EXPECT_EQ(pa.descriptor.seed, pb.descriptor.seed);
  EXPECT_EQ(a.vpr.classes, b.vpr.classes);
  EXPECT_EQ(a.vpr.iterations, b.vpr.iterations);
  EXPECT_EQ(a.vpr.engine, b.vpr.engine);
  EXPECT_EQ(a.vpr.init, b.vpr.init);
  EXPECT_EQ(a.vpr.max_descriptors, b.vpr.max_descriptors);
  EXPECT_EQ(a.rrf.top, b.rrf.top);
  EXPECT_EQ(a.nnql.alpha, b.nnql.alpha);
  EXPECT_EQ(a.nnql.gamma, b.nnql.gamma);
  EXPECT_EQ(a.nnql.rho, b.nnql.rho);
  EXPECT_EQ(a.nnql.rho_insert, b.nnql.rho_insert);
  EXPECT_EQ(a.nnql.q0, b.nnql.q0);
  EXPECT_EQ(a.nnql.epsilon_slope, b.nnql.epsilon_slope);
  EXPECT_EQ(a.nnql.epsilon_offset, b.nnql.epsilon_offset);
  EXPECT_EQ(a.nnql.epochs, b.nnql.epochs);
  EXPECT_EQ(a.nnql.fast_index, b.nnql.fast_index);
  const RansacDef &ra = a.localization.ransac, &rb = b.localization.ransac;
  EXPECT_EQ(a.localization.success_radius, b.localization.success_radius);
  EXPECT_EQ(a.localization.tracking, b.localization.tracking);
  EXPECT_EQ(ra.inlier_radius, rb.inlier_radius);
  EXPECT_EQ(ra.max_pair_length, rb.max_pair_length);
  EXPECT_EQ(ra.min_pair_length, rb.min_pair_length);
  EXPECT_EQ(ra.pair_tolerance, rb.pair_tolerance);
  EXPECT_EQ(ra.max_pairs, rb.max_pairs);
  EXPECT_EQ(ra.max_iterations, rb.max_iterations);
  EXPECT_EQ(ra.stop_score, rb.stop_score);
  EXPECT_EQ(ra.confidence, rb.confidence);
  EXPECT_EQ(ra.score_slack, rb.score_slack);
  EXPECT_EQ(ra.refine_iterations, rb.refine_iterations);
  EXPECT_EQ(ra.max_hypotheses, rb.max_hypotheses);
  EXPECT_EQ(ra.min_score, rb.min_score);
  EXPECT_EQ(ra.relative_score, rb.relative_score);
  EXPECT_EQ(ra.merge_distance, rb.merge_distance);
  EXPECT_EQ(ra.merge_angle_deg, rb.merge_angle_deg);
  EXPECT_EQ(a.methods, b.methods);
  EXPECT_EQ(a.output.dir, b.output.dir);
  EXPECT_EQ(a.output.episodes, b.output.episodes);
}

void expect_round_trip(const Scenario& s) {
  const std::string y = to_yaml(s);
  SCOPED_TRACE(y);
  const Scenario back = load_scenario_text(y, "roundtrip.yaml");
  expect_same(s, back);
  EXPECT_EQ(to_yaml(back), y);
}

std::vector<fs::path> scenario_files() {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(kSource / "scenarios"))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

// A fresh temporary folder, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("amm_scenario_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = path_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

}  // namespace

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
  for (LayoutType t : {LayoutType::Circular, LayoutType::Road, LayoutType::Rectangular}) {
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
  expect_same(load_scenario_file((kSource / "scenarios" / "fig5.yaml").string()), working);
  for (const char* one : {"fig5_circular", "fig5_road", "fig5_rectangular"}) {
    const Scenario single = load_scenario_file((kSource / "scenarios" / (std::string(one) + ".yaml")).string());
    ASSERT_EQ(single.layouts.size(), 1u);
    EXPECT_EQ(single.methods, expected.methods);
    EXPECT_EQ(single.vpr.classes, 50);
    EXPECT_EQ(single.nnql.unseen, NnqlUnseen::ActionMean);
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
TEST(Scenario, ConfigStructsAreAllCovered) {
  const char* hint = " changed: update eval/scenario/schema.cpp (its field table), docs/SCENARIOS.md and this size";
  EXPECT_EQ(sizeof(Scenario), 680u) << "Scenario" << hint;
  EXPECT_EQ(sizeof(LayoutDef), 176u) << "LayoutDef" << hint;
  EXPECT_EQ(sizeof(DomainShiftDef), 32u) << "DomainShiftDef" << hint;
  EXPECT_EQ(sizeof(RobotDef), 64u) << "RobotDef" << hint;
  EXPECT_EQ(sizeof(RangeFinderDef), 40u) << "RangeFinderDef" << hint;
  EXPECT_EQ(sizeof(OdometryDef), 16u) << "OdometryDef" << hint;
  EXPECT_EQ(sizeof(EpisodeDef), 8u) << "EpisodeDef" << hint;
  EXPECT_EQ(sizeof(ActionSetDef), 48u) << "ActionSetDef" << hint;
  EXPECT_EQ(sizeof(PerceptionDef), 120u) << "PerceptionDef" << hint;
  EXPECT_EQ(sizeof(LocalMapDef), 32u) << "LocalMapDef" << hint;
  EXPECT_EQ(sizeof(IcsDef), 56u) << "IcsDef" << hint;
  EXPECT_EQ(sizeof(DescriptorDef), 32u) << "DescriptorDef" << hint;
  EXPECT_EQ(sizeof(PlaceClassesDef), 20u) << "PlaceClassesDef" << hint;
  EXPECT_EQ(sizeof(RrfDef), 4u) << "RrfDef" << hint;
  EXPECT_EQ(sizeof(NnqlDef), 72u) << "NnqlDef" << hint;
  EXPECT_EQ(sizeof(LocalizationDef), 144u) << "LocalizationDef" << hint;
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

  const EpisodeSetup setup = s.episode_setup(s.layouts[0]);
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
  EXPECT_EQ(s.episode_setup(s.layouts[1]).pole_radius, 0.1);
  EXPECT_EQ(s.episode_setup(s.layouts[1]).perception.local_map.pole_radius, 0.1);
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
    {"layouts: [circular]\n\"seed\": 3\n", 2, "\"seed\"", "a key in the scenario must be a plain name, got string 'seed'"},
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

// ---------------------------------------------------------------------------------
// File layouts.

TEST(ScenarioFileLayout, PathIsResolvedAgainstTheScenarioFolder) {
  TempDir dir;
  fs::create_directories(dir.path() / "maps");
  dir.write("maps/poles.csv", "x,y\n1,2\n3,4\n");
  const fs::path p = dir.write("s.yaml", "layouts:\n  - {type: file, path: maps/poles.csv, name: mine}\n");
  const Scenario s = load_scenario_file(p.string());
  ASSERT_EQ(s.layouts.size(), 1u);
  EXPECT_EQ(s.layouts[0].type, LayoutType::File);
  EXPECT_EQ(s.layouts[0].name, "mine");
  EXPECT_EQ(fs::path(s.layouts[0].file), fs::absolute(dir.path() / "maps" / "poles.csv").lexically_normal());
  EXPECT_TRUE(fs::path(s.layouts[0].file).is_absolute());
  expect_round_trip(s);

  // Text input: relative to the origin's folder.
  const Scenario t =
      load_scenario_text("layouts:\n  - {type: file, path: poles.csv}\n", (dir.path() / "maps" / "x.yaml").string());
  EXPECT_EQ(fs::path(t.layouts[0].file), fs::absolute(dir.path() / "maps" / "poles.csv").lexically_normal());
  EXPECT_EQ(t.layouts[0].name, "file");
}

TEST(ScenarioFileLayout, MissingOrDirectoryPathIsAnErrorAtThePath) {
  TempDir dir;
  fs::create_directories(dir.path() / "adir");
  const fs::path p = dir.write("s.yaml", "layouts:\n  - type: file\n    path: nope.csv\n");
  EXPECT_EQ(file_error_of(p.string()), p.string() + ":3:11: cannot read layout file '" +
                                           (dir.path() / "nope.csv").string() + "': No such file or directory");
  const fs::path q = dir.write("q.yaml", "layouts:\n  - type: file\n    path: adir\n");
  EXPECT_EQ(file_error_of(q.string()),
            q.string() + ":3:11: cannot read layout file '" + (dir.path() / "adir").string() + "': Is a directory");
}

TEST(ScenarioFileLayout, NcltMap) {
  const fs::path csv = fs::path(AMM_SHARED_DATA_DIR) / "nclt_poles.csv";
  if (!fs::exists(csv)) GTEST_SKIP() << csv << " not found";
  const Scenario s =
      load_scenario_text("layouts:\n  - {type: file, name: nclt, path: \"" + csv.string() + "\"}\n", "t.yaml");
  EXPECT_EQ(fs::path(s.layouts[0].file), fs::absolute(csv).lexically_normal());
}

// ---------------------------------------------------------------------------------
// Overrides.

TEST(ScenarioOverrides, ChangeAValue) {
  const Scenario s = load_scenario_text("layouts: [circular]\nseed: 3\n", "t.yaml", {"seed=7"});
  EXPECT_EQ(s.seed, 7u);
  const Scenario later = load_scenario_text("layouts: [circular]\n", "t.yaml", {"seed=7", "seed=9"});
  EXPECT_EQ(later.seed, 9u);
}

TEST(ScenarioOverrides, CreateMissingSections) {
  const Scenario s = load_scenario_text("layouts: [circular]\n", "t.yaml",
                                        {"robot.orf.max_range=12", "output.dir=\"a b\"", "robot.radius=0.5"});
  EXPECT_EQ(s.robot.orf.max_range, 12);
  EXPECT_EQ(s.robot.radius, 0.5);
  EXPECT_EQ(s.robot.orf.rays, 360);  // the rest keeps its default
  EXPECT_EQ(s.output.dir, "a b");
  // A section given as null is replaced too.
  EXPECT_EQ(load_scenario_text("layouts: [circular]\nrobot:\n", "t.yaml", {"robot.radius=0.5"}).robot.radius, 0.5);
}

TEST(ScenarioOverrides, ListIndexAndFlowValues) {
  const std::string text = "layouts:\n  - circular\n  - {type: road, start: [0, 500], end_x: 300}\n";
  const Scenario s = load_scenario_text(text, "t.yaml",
                                        {"layouts.0.radius=30", "layouts.1.end_x=50", "layouts.1.start.0=-5",
                                         "actions.translation_steps=[5, 10]", "methods=[random]"});
  EXPECT_EQ(s.layouts[0].type, LayoutType::Circular);  // a type name became its map form
  EXPECT_EQ(s.layouts[0].name, "circular");
  EXPECT_EQ(s.layouts[0].radius, 30);
  EXPECT_EQ(s.layouts[1].road_end_x, 50);
  EXPECT_EQ(s.layouts[1].road_start, (Vec2{-5, 500}));
  EXPECT_EQ(s.actions.translation_steps, (std::vector<double>{5, 10}));
  // Missing intermediates are created as maps, so an absent point cannot be set by index.
  EXPECT_EQ(error_of("layouts: [road]\n", {"layouts.0.start.0=1"}),
            "--set layouts.0.start.0=1: expected a point [x, y] for 'layouts.0.start', got a map");
  const Scenario r = load_scenario_text(text, "t.yaml", {"layouts=[{type: rectangular, spacing: 2}]"});
  ASSERT_EQ(r.layouts.size(), 1u);
  EXPECT_EQ(r.layouts[0].type, LayoutType::Rectangular);
  EXPECT_EQ(r.layouts[0].spacing, 2);
}

TEST(ScenarioOverrides, BadValueNamesTheOverride) {
  const std::string text = "layouts: [circular]\n";
  EXPECT_EQ(error_of(text, {"robot.orf.max_range=abc"}),
            "--set robot.orf.max_range=abc: expected a number for 'robot.orf.max_range', got 'abc'");
  EXPECT_EQ(error_of(text, {"episode.steps=0"}),
            "--set episode.steps=0: 'episode.steps' must be in [1, 100000], got 0");
  EXPECT_EQ(error_of(text, {"robot.orf.rangee=3"}),
            "--set robot.orf.rangee=3: unknown key 'robot.orf.rangee'; valid keys: rays, resolution_deg, max_range, "
            "range_noise, dropout");
  EXPECT_EQ(error_of(text, {"layouts.0.radius=3", "layouts.0.count=1.5"}),
            "--set layouts.0.count=1.5: expected an integer for 'layouts.0.count', got '1.5'");
  EXPECT_EQ(error_of(text, {"seed=[1,"}).rfind("--set seed=[1,: invalid YAML value: ", 0), 0u)
      << error_of(text, {"seed=[1,"});
  EXPECT_EQ(error_of(text, {"robot={radius: 1, radius: 2}"}),
            "--set robot={radius: 1, radius: 2}: duplicate key 'robot.radius'");
  // The error is in the file, not in an unrelated override.
  EXPECT_EQ(error_of("layouts: [circular]\nseed: x\n", {"robot.radius=1"}),
            "t.yaml:2:7: expected a non-negative integer for 'seed', got 'x'");
}

TEST(ScenarioOverrides, CrossFieldErrorsBlameTheOverride) {
  const std::string text = "layouts: [circular]\nrobot:\n  orf:\n    resolution_deg: 2\n";
  EXPECT_EQ(error_of(text, {"robot.orf.rays=360"}).rfind("--set robot.orf.rays=360: rays * resolution_deg", 0), 0u);
  const std::string text2 = "layouts: [circular]\nrobot:\n  orf:\n    rays: 360\n";
  EXPECT_EQ(error_of(text2, {"robot.orf.resolution_deg=2"}).rfind("--set robot.orf.resolution_deg=2: rays", 0), 0u);
  EXPECT_EQ(error_of("layouts: [road]\n", {"layouts.0.end_x=-5"})
                .rfind("--set layouts.0.end_x=-5: 'layouts.0.end_x' (-5) must be greater than start.x (0)", 0),
            0u);
}

TEST(ScenarioOverrides, MalformedOverrides) {
  const std::string text = "layouts: [circular]\n";
  EXPECT_EQ(error_of(text, {"robot.orf.max_range"}), "--set robot.orf.max_range: expected KEY.PATH=VALUE (no '=')");
  EXPECT_EQ(error_of(text, {"=3"}), "--set =3: empty key path before '='");
  EXPECT_EQ(error_of(text, {"a..b=3"}), "--set a..b=3: empty segment in key path 'a..b'");
  EXPECT_EQ(error_of(text, {"layouts.5.radius=3"}),
            "--set layouts.5.radius=3: index 5 is out of range for 'layouts' (it has 1 item)");
  EXPECT_EQ(error_of(text, {"layouts.x=3"}), "--set layouts.x=3: 'layouts' is a list; expected an item index, got 'x'");
  EXPECT_EQ(error_of("layouts: [circular]\nseed: 1\n", {"seed.x=3"}),
            "--set seed.x=3: cannot set 'seed.x': 'seed' is '1', not a map or a list");
}

TEST(ScenarioOverrides, ApplyToFilesAndTheBuiltin) {
  const Scenario s = builtin_scenario({"episode.steps=7", "name=quick2"});
  EXPECT_EQ(s.episode.steps, 7);
  EXPECT_EQ(s.name, "quick2");
  TempDir dir;
  const fs::path p = dir.write("f.yaml", "layouts: [road]\n");
  EXPECT_EQ(load_scenario_file(p.string(), {"layouts.0.spacing=2"}).layouts[0].spacing, 2);
  // An override can supply the required section of an empty file.
  EXPECT_EQ(load_scenario_text("", "t.yaml", {"layouts=[road]"}).layouts[0].type, LayoutType::Road);
}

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

TEST(ScenarioToYaml, WritesEveryKey) {
  const std::string y = to_yaml(load_scenario_text("layouts: [road]\n", "t.yaml"));
  // Every key of every section, each at the start of its line (after indentation).
  const std::string keys =
      "name seed layouts type start end_x spacing pole_radius domain_shift train_environments test_environments "
      "train_change_fraction test_change_fraction appearance_probability robot radius orf rays resolution_deg "
      "max_range range_noise dropout odometry translation_noise rotation_noise_deg episode steps start_attempts "
      "actions translation_steps rotations_deg local_map merge_radius cluster_gap free_resolution ics axis_step_deg "
      "bin_size origin_snap entropy_tolerance bin_phases refine_axis descriptor grid cell projection_rows fold vpr "
      "classes iterations engine init max_descriptors rrf top nnql alpha gamma rho rho_insert q0 epsilon_slope "
      "epsilon_offset epochs fast_index localization success_radius ransac inlier_radius max_pair_length "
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
  EXPECT_EQ(n, 87);
  // Only the layout type's own keys.
  EXPECT_EQ(y.find("center:"), std::string::npos) << y;
  EXPECT_EQ(y.find("count:"), std::string::npos) << y;
}
