// --set overrides (config/overrides.h).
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
