// The typed reader (config/reader.h) and the locations it fails at (config/source.h), as
// the sweep loader uses them besides the scenario loader: lists with size bounds, names,
// unknown keys at a document's top level, and the override an error names.
#include "config/reader.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "config/scenario.h"
#include "config/source.h"
#include "config/yaml_tree.h"

using namespace amm;
using namespace amm::scenario_detail;

namespace {

const std::vector<std::string> kNone;

// The message of reading `text` with `read` (a Reader of a document of `kind`).
template <class F>
std::string error_of(const std::string& text, Document kind, F read) {
  const Source src("t.yaml", kNone, kind);
  const std::filesystem::path dir;
  const Reader r{src, dir};
  try {
    const Node root = parse_yaml(text, src, -1, "");
    read(r, root);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(Reader, ListsHaveSizeBounds) {
  const auto list = [](std::size_t min, std::size_t max) {
    return [=](const Reader& r, const Node& root) { read_list(r, *root.find("a"), "a", min, max); };
  };
  EXPECT_EQ(error_of("a: [1, 2]\n", Document::Scenario, list(1, 2)), "no error");
  EXPECT_EQ(error_of("a: [1, 2]\n", Document::Scenario, list(3, 5)),
            "t.yaml:1:4: 'a' must have between 3 and 5 items, got 2");
  EXPECT_EQ(error_of("a: [1, 2]\n", Document::Scenario, list(1, 1)), "t.yaml:1:4: 'a' must have 1 items, got 2");
  EXPECT_EQ(error_of("a: yes\n", Document::Scenario, list(0, 1)),
            "t.yaml:1:4: expected a list for 'a', got boolean 'yes'");
  // The MapReader's list is the same check.
  const auto keyed = [](const Reader& r, const Node& root) {
    MapReader(r, &root, root.loc, "", {"a"}).list("a", 3, 3);
  };
  EXPECT_EQ(error_of("a: [1, 2]\n", Document::Sweep, keyed), "t.yaml:1:4: 'a' must have 3 items, got 2");
}

TEST(Reader, Names) {
  EXPECT_TRUE(is_name("a_b-1.c"));
  EXPECT_TRUE(is_name(std::string(kMaxNameLength, 'x')));
  EXPECT_FALSE(is_name(std::string(kMaxNameLength + 1, 'x')));
  EXPECT_FALSE(is_name(""));
  EXPECT_FALSE(is_name("."));
  EXPECT_FALSE(is_name(".."));
  EXPECT_FALSE(is_name("a/b"));
  EXPECT_FALSE(is_name("a b"));
}

// A scenario's top-level key is named by its path alone; a sweep's with the sweep.
TEST(Reader, UnknownTopLevelKeysNameTheDocument) {
  const auto top = [](const Reader& r, const Node& root) {
    const MapReader m(r, &root, root.loc, "", {"points", "grid"});
    m.section("grid", {"x"});
  };
  EXPECT_EQ(error_of("point: 1\n", Document::Scenario, top), "t.yaml:1:1: unknown key 'point'; did you mean 'points'?");
  EXPECT_EQ(error_of("point: 1\n", Document::Sweep, top),
            "t.yaml:1:1: unknown key 'point' in the sweep; did you mean 'points'?");
  EXPECT_EQ(error_of("zzz: 1\n", Document::Sweep, top),
            "t.yaml:1:1: unknown key 'zzz' in the sweep; valid keys: points, grid");
  // Below the top level the path says where the key is.
  EXPECT_EQ(error_of("grid: {zzz: 1}\n", Document::Sweep, top), "t.yaml:1:8: unknown key 'grid.zzz'; valid keys: x");
  const auto none = [](const Reader&, const Node&) {};
  EXPECT_EQ(error_of("\"a\": 1\n", Document::Sweep, none),
            "t.yaml:1:1: a key in the sweep must be a plain name, got string 'a'");
  EXPECT_EQ(error_of("\"a\": 1\n", Document::Scenario, none),
            "t.yaml:1:1: a key in the scenario must be a plain name, got string 'a'");
}

// The error says which override (by index) it names, so a caller can place it.
TEST(Reader, AnErrorKnowsTheOverrideItNames) {
  const std::string text = "layouts: [circular]\n";
  try {
    load_scenario_text(text, "t.yaml", {"seed=2", "seeds=0"});
    ADD_FAILURE() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()), "--set seeds=0: 'seeds' must be in [1, 1000], got 0");
    EXPECT_EQ(e.override_index, 1);
  }
  try {
    load_scenario_text(text + "seeds: 0\n", "t.yaml", {"seed=2"});
    ADD_FAILURE() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()), "t.yaml:2:8: 'seeds' must be in [1, 1000], got 0");
    EXPECT_EQ(e.override_index, -1);
  }
}
