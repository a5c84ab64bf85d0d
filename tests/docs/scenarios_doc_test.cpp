// docs/SCENARIOS.md and docs/DESIGN.md held against the loader (issue #27, item 4):
//  - docs/SCENARIOS.md documents every key the loader accepts (and no key it refuses), and
//    the row of every key that takes a named value lists every name the loader accepts;
//  - docs/SCENARIOS.md and docs/DESIGN.md list every method of method_specs().
// The keys and named values come from the loader itself: a probe puts an unknown key into
// every map (or an unknown name into every value) and reads the "valid keys: ..." (or
// "valid values: ...") list of the error, so a new key or value cannot be forgotten.
// Every checker is a function of plain text, so the tests at the end feed it broken input.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "config/method.h"
#include "config/schema.h"
#include "config/text.h"
#include "docs/markdown.h"
#include "support/scenario_support.h"

namespace amm::test {
namespace {

using scenario_detail::child;

using Set = std::set<std::string>;

// ---------------------------------------------------------------- docs/SCENARIOS.md

// A row of a key table of SCENARIOS.md "## Keys": the full key paths it documents
// (`robot.orf.rays`, `layouts.road.spacing`) and the row's text.
struct KeyRow {
  std::vector<std::string> paths;
  std::string text;
  std::string allowed;  // the 'allowed' cell, where the names a key accepts belong
};

// The key tables' rows. A `### ` heading names the section (its first code spans, none
// for "Top level"); a line that starts with a code span followed by ':' or ' (' names
// the table below it: a full path (`robot.orf`, `ics`) or one relative to the heading
// (`road` under `layouts`). A key cell's `a.b` is a full path when `a` is a heading's.
std::vector<KeyRow> scenario_key_rows(const std::string& md) {
  std::vector<KeyRow> rows;
  std::vector<std::string> heading;
  std::string prefix;
  std::size_t allowed_col = std::string::npos;
  const auto under_heading = [&](const std::string& x) {
    for (const std::string& h : heading)
      if (x == h || x.rfind(h + ".", 0) == 0) return true;
    return false;
  };
  static const std::regex label(R"(^`([A-Za-z0-9_.]+)`(:| \().*)");
  for (const std::string& l : section_lines(md, "Keys")) {
    std::smatch m;
    if (l.rfind("### ", 0) == 0) {
      heading = code_spans(l);
      prefix = heading.empty() ? "" : heading.front();
    } else if (std::regex_match(l, m, label)) {
      const std::string x = m[1];
      prefix = under_heading(x) || heading.empty() ? x : heading.front() + "." + x;
    } else if (const auto cells = cells_of(l); !cells.empty() && cells[0] == "key") {
      allowed_col = std::find(cells.begin(), cells.end(), "allowed") - cells.begin();
    } else if (!cells.empty() && !is_separator(cells)) {
      KeyRow row{{}, l, allowed_col < cells.size() ? cells[allowed_col] : ""};
      for (const std::string& k : code_spans(cells[0]))
        row.paths.push_back(k.find('.') != std::string::npos && under_heading(k) ? k
                            : prefix.empty()                                     ? k
                                                                                 : prefix + "." + k);
      rows.push_back(row);
    }
  }
  return rows;
}

const KeyRow* row_of(const std::vector<KeyRow>& rows, const std::string& path) {
  for (const KeyRow& r : rows)
    if (std::find(r.paths.begin(), r.paths.end(), path) != r.paths.end()) return &r;
  return nullptr;
}

// A key the loader accepts, where SCENARIOS.md documents it, and the names it accepts
// when it takes a named value.
struct ProbedKey {
  std::string path;                 // as SCENARIOS.md writes it: layouts.road.spacing
  std::vector<std::string> values;  // a named value's names, else empty
};

// Keys without a row, rows without a key, and names missing from a key's row: one message each.
std::vector<std::string> scenario_doc_problems(const std::vector<KeyRow>& rows, const std::vector<ProbedKey>& keys) {
  std::vector<std::string> problems;
  Set known;
  for (const ProbedKey& k : keys) {
    known.insert(k.path);
    const KeyRow* row = row_of(rows, k.path);
    if (!row) {
      problems.push_back("key '" + k.path + "' has no row in docs/SCENARIOS.md");
      continue;
    }
    for (const std::string& v : k.values)
      if (row->allowed.find("`" + v + "`") == std::string::npos)
        problems.push_back("the row of '" + k.path + "' does not list its value `" + v + "` under 'allowed'");
  }
  for (const KeyRow& r : rows)
    for (const std::string& p : r.paths)
      if (!known.count(p)) problems.push_back("docs/SCENARIOS.md documents '" + p + "', which the loader refuses");
  return problems;
}

// ---------------------------------------------------------------- the loader's keys

const std::string kJunk = "zqxjzqxjzqxjzqxj";  // far from every key and name (no "did you mean")

// The list after `marker` in `message` ("...; valid keys: a, b, c"), if the marker is there.
std::optional<std::vector<std::string>> list_after(const std::string& message, const std::string& marker) {
  const auto at = message.find(marker);
  if (at == std::string::npos) return std::nullopt;
  return split(message.substr(at + marker.size()), ",");
}

// The text of a scenario whose map at some path holds key `k` with value `v`.
using MapText = std::function<std::string(const std::string& k, const std::string& v)>;

// The keys of the map at `path` (loader path, e.g. "layouts.0.center"); `doc` is the
// prefix SCENARIOS.md writes; recurses into sub-maps.
void probe_map(const std::string& path, const std::string& doc, const MapText& text, const Set& skip,
               std::vector<ProbedKey>& out) {
  const std::string msg = error_of(text(kJunk, "1"));
  const auto keys = list_after(msg, "unknown key '" + child(path, kJunk) + "'; valid keys: ");
  ASSERT_TRUE(keys) << "no key list for '" << path << "': " << msg;
  for (const std::string& k : *keys) {
    if (skip.count(k)) continue;
    const std::string kp = child(path, k), kd = doc.empty() ? k : doc + "." + k;
    const MapText sub = [&text, k](const std::string& k2, const std::string& v2) {
      return text(k, "{" + k2 + ": " + v2 + "}");
    };
    const std::string as_map = error_of(sub(kJunk, "1"));
    out.push_back({kd, {}});
    if (as_map.find("unknown key '" + child(kp, kJunk) + "'; valid keys: ") != std::string::npos) {
      probe_map(kp, kd, sub, {}, out);
    } else if (auto names = list_after(error_of(text(k, kJunk)), "; valid values: ")) {
      out.back().values = *names;
    }
  }
}

// Every key the loader accepts, found by asking it.
std::vector<ProbedKey> probe_scenario_keys() {
  std::vector<ProbedKey> out;
  const std::string layout = "layouts: [circular]\n";
  probe_map(
      "", "", [&](const std::string& k, const std::string& v) { return layout + k + ": " + v + "\n"; }, {"layouts"},
      out);
  // layouts: a list of maps, one key set per type; the keys all types share are
  // documented once (layouts.name), the others per type (layouts.road.spacing).
  const auto types = list_after(error_of("layouts: [" + kJunk + "]\n"), "; valid types: ");
  EXPECT_TRUE(types) << "no list of layout types";
  if (!types) return out;
  out.push_back({"layouts", {}});
  out.push_back({"layouts.type", *types});
  std::map<std::string, std::vector<ProbedKey>> own;
  std::map<std::string, int> count;
  for (const std::string& t : *types) {
    const MapText text = [t](const std::string& k, const std::string& v) {
      return "layouts: [{type: " + t + ", " + k + ": " + v + "}]\n";
    };
    probe_map("layouts.0", t, text, {"type"}, own[t]);
    for (const ProbedKey& k : own[t]) ++count[k.path.substr(t.size() + 1)];
  }
  Set common_done;
  for (const std::string& t : *types)
    for (ProbedKey k : own[t]) {
      const std::string rel = k.path.substr(t.size() + 1);
      const bool common = count[rel] == static_cast<int>(types->size());
      if (common && !common_done.insert(rel).second) continue;
      k.path = "layouts." + (common ? rel : k.path);
      out.push_back(k);
    }
  return out;
}

// ================================================================ the real documents

TEST(Docs, ScenariosDocumentsEveryKeyAndValueTheLoaderAccepts) {
  const auto keys = probe_scenario_keys();
  ASSERT_GT(keys.size(), 100u);  // the probe found the schema
  const auto problems = scenario_doc_problems(scenario_key_rows(doc("docs/SCENARIOS.md")), keys);
  EXPECT_TRUE(problems.empty()) << joined(problems);
}

// The probe finds every key of the schema's field tables where the loader reads it (so
// a change in the loader's messages cannot make the probe miss keys silently).
TEST(Docs, ProbeFindsTheFieldTables) {
  using namespace scenario_detail;
  Set probed;
  for (const ProbedKey& k : probe_scenario_keys()) probed.insert(k.path);
  const std::vector<std::pair<std::string, std::vector<std::string>>> sections = {
      {"domain_shift", keys_of(domain_shift_fields())},
      {"robot", keys_of(robot_fields())},
      {"robot.orf", keys_of(orf_fields())},
      {"robot.odometry", keys_of(odometry_fields())},
      {"episode", keys_of(episode_fields())},
      {"local_map", keys_of(local_map_fields())},
      {"ics", keys_of(ics_fields())},
      {"descriptor", keys_of(descriptor_fields())},
      {"vpr", keys_of(vpr_fields())},
      {"rrf", keys_of(rrf_fields())},
      {"nnql", keys_of(nnql_fields())},
      {"localization", keys_of(localization_fields())},
      {"localization.ransac", keys_of(ransac_fields())},
      {"output", keys_of(output_fields())},
      {"", kTopKeys},
      {"layouts", keys_of(layout_common_fields())},
  };
  for (const auto& [section, keys] : sections)
    for (const std::string& k : keys)
      EXPECT_TRUE(probed.count(section.empty() ? k : section + "." + k)) << section << " " << k;
  for (const LayoutTypeInfo& t : layout_types())
    for (const auto& f : t.fields)
      EXPECT_TRUE(probed.count("layouts." + std::string(t.name) + "." + f.key)) << t.name << " " << f.key;
}

TEST(Docs, EveryMethodIsDocumented) {
  const auto rows = scenario_key_rows(doc("docs/SCENARIOS.md"));
  const KeyRow* methods = row_of(rows, "methods");
  ASSERT_NE(methods, nullptr);
  // DESIGN.md "Methods": one row per method, with its figure label.
  std::map<std::string, std::string> design;
  for (const std::string& l : section_lines(doc("docs/DESIGN.md"), "Methods (config/method.h)")) {
    const auto cells = cells_of(l);
    if (cells.size() < 2 || is_separator(cells) || cells[0] == "name") continue;
    const auto name = code_spans(cells[0]);
    if (name.size() == 1) design[name[0]] = cells.back();
  }
  for (const MethodSpec& m : method_specs()) {
    EXPECT_NE(methods->text.find("`" + m.name + "`"), std::string::npos)
        << m.name << " not in SCENARIOS.md's methods row";
    ASSERT_TRUE(design.count(m.name)) << m.name << " has no row in DESIGN.md's Methods table";
    EXPECT_EQ(design[m.name], m.display) << m.name << "'s figure label";
    EXPECT_NE(find_method_spec(m.name), nullptr);
  }
  for (const auto& [name, _] : design) EXPECT_NE(find_method_spec(name), nullptr) << "DESIGN.md lists " << name;
}

// ================================================================ the checkers can fail

const char* const kScenariosDoc = R"(# x
## Keys
### Top level
| key | type |
|---|---|
| `seed` | integer |
| `robot` | map |
### `robot`
| key | type | allowed |
|---|---|---|
| `radius` | number | |
| `orf` | map | |
`robot.orf`:
| key | type | allowed |
|---|---|---|
| `mode` | string | `a`, `b` |
## Other
| `ignored` | |
)";

TEST(DocsCheckers, ScenarioRowsGetFullPaths) {
  const auto rows = scenario_key_rows(kScenariosDoc);
  std::vector<std::string> paths;
  for (const KeyRow& r : rows) paths.insert(paths.end(), r.paths.begin(), r.paths.end());
  EXPECT_EQ(paths, (std::vector<std::string>{"seed", "robot", "robot.radius", "robot.orf", "robot.orf.mode"}));
}

TEST(DocsCheckers, ScenarioProblemsAreFound) {
  const auto rows = scenario_key_rows(kScenariosDoc);
  std::vector<ProbedKey> keys = {
      {"seed", {}}, {"robot", {}}, {"robot.radius", {}}, {"robot.orf", {}}, {"robot.orf.mode", {"a", "b"}}};
  EXPECT_TRUE(scenario_doc_problems(rows, keys).empty());
  keys.push_back({"robot.orf.rays", {}});  // a key without a row
  keys[4].values.push_back("c");           // a value missing from its row
  keys.erase(keys.begin());                // a row without a key
  const auto p = scenario_doc_problems(rows, keys);
  ASSERT_EQ(p.size(), 3u) << joined(p);
  EXPECT_NE(p[0].find("`c`"), std::string::npos);
  EXPECT_NE(p[1].find("robot.orf.rays"), std::string::npos);
  EXPECT_NE(p[2].find("'seed'"), std::string::npos);
}

TEST(DocsCheckers, TheRealScenariosDocWithoutAKeyFails) {
  std::string md = doc("docs/SCENARIOS.md");
  const std::string row = "| `track_lost_after` |";
  const auto at = md.find(row);
  ASSERT_NE(at, std::string::npos);
  md.erase(at, md.find('\n', at) - at + 1);
  std::string value = doc("docs/SCENARIOS.md");  // a name missing from 'allowed' (the meaning still has it)
  const std::string allowed = "| `none`, `scan_to_map` |";
  const auto v = value.find(allowed);
  ASSERT_NE(v, std::string::npos);
  value.replace(v, allowed.size(), "| `none` |");
  const auto keys = probe_scenario_keys();
  const auto p = scenario_doc_problems(scenario_key_rows(md), keys);
  ASSERT_EQ(p.size(), 1u) << joined(p);
  EXPECT_NE(p[0].find("localization.track_lost_after"), std::string::npos);
  const auto q = scenario_doc_problems(scenario_key_rows(value), keys);
  ASSERT_EQ(q.size(), 1u) << joined(q);
  EXPECT_NE(q[0].find("local_map.registration"), std::string::npos);
  EXPECT_NE(q[0].find("`scan_to_map`"), std::string::npos);
}

}  // namespace
}  // namespace amm::test
