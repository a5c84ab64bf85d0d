// Scenario layouts of type file: the path, resolved and checked.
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
  const fs::path csv = fs::path(AMM_POLE_MAPS_DIR) / "nclt.csv";  // shipped (data/README.md)
  const Scenario s =
      load_scenario_text("layouts:\n  - {type: file, name: nclt, path: \"" + csv.string() + "\"}\n", "t.yaml");
  EXPECT_EQ(fs::path(s.layouts[0].file), fs::absolute(csv).lexically_normal());
}
