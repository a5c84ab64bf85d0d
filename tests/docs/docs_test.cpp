// The documentation held against the code (issue #27, item 4):
//  - docs/SCENARIOS.md documents every key the loader accepts (and no key it refuses), and
//    the row of every key that takes a named value lists every name the loader accepts;
//  - docs/SCENARIOS.md and docs/DESIGN.md list every method of method_specs();
//  - the includes between the module folders follow docs/DESIGN.md's "Modules" table
//    (kAllowed below is that table as data, checked against the doc), its explicit names
//    are real includes, the include graph has no cycle, and the layering lines of
//    docs/DESIGN.md and README.md (the same lines) imply every include.
// The keys and named values come from the loader itself: a probe puts an unknown key into
// every map (or an unknown name into every value) and reads the "valid keys: ..." (or
// "valid values: ...") list of the error, so a new key or value cannot be forgotten.
// Every checker is a function of plain text, so the tests at the end feed it broken input.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "config/method.h"
#include "config/schema.h"
#include "config/text.h"
#include "support/scenario_support.h"

namespace amm::test {
namespace {

using scenario_detail::child;

using Set = std::set<std::string>;
using Graph = std::map<std::string, Set>;

// ---------------------------------------------------------------- markdown helpers

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::string trim(std::string s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

// The cells of a table row `| a | b |` (a `\|` stays in its cell); empty if not a row.
std::vector<std::string> cells_of(const std::string& line) {
  const std::string l = trim(line);
  if (l.empty() || l[0] != '|') return {};
  std::vector<std::string> cells;
  std::string cur;
  for (std::size_t i = 1; i < l.size(); ++i) {
    if (l[i] == '\\' && i + 1 < l.size() && l[i + 1] == '|') {
      cur += "\\|";
      ++i;
    } else if (l[i] == '|') {
      cells.push_back(trim(cur));
      cur.clear();
    } else {
      cur += l[i];
    }
  }
  return cells;
}

bool is_separator(const std::vector<std::string>& cells) {
  return !cells.empty() && std::all_of(cells.begin(), cells.end(), [](const std::string& c) {
    return !c.empty() && c.find_first_not_of("-: ") == std::string::npos;
  });
}

// Every `code span` of a text.
std::vector<std::string> code_spans(const std::string& s) {
  std::vector<std::string> out;
  for (std::size_t b = s.find('`'); b != std::string::npos; b = s.find('`', b)) {
    const std::size_t e = s.find('`', b + 1);
    if (e == std::string::npos) break;
    out.push_back(s.substr(b + 1, e - b - 1));
    b = e + 1;
  }
  return out;
}

std::vector<std::string> split(const std::string& s, const std::string& sep) {
  std::vector<std::string> out;
  std::size_t b = 0;
  for (std::size_t e; (e = s.find(sep, b)) != std::string::npos; b = e + sep.size())
    out.push_back(trim(s.substr(b, e - b)));
  out.push_back(trim(s.substr(b)));
  return out;
}

// The lines of section `## title` (up to the next `## `).
std::vector<std::string> section_lines(const std::string& md, const std::string& title) {
  std::vector<std::string> out;
  bool in = false;
  for (const std::string& l : lines_of(md)) {
    if (l.rfind("## ", 0) == 0) {
      in = trim(l.substr(3)) == title;
      continue;
    }
    if (in) out.push_back(l);
  }
  return out;
}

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

// ---------------------------------------------------------------- the layering

const std::vector<std::string> kModules = {"core",     "sim",    "vpr",     "perception", "episode", "learning",
                                           "matching", "config", "cluster", "experiment", "sweep",   "render",
                                           "figures",  "app",    "bench",   "cli",        "python"};

// The folders each folder may include (besides itself): docs/DESIGN.md's "Modules"
// table, with "X and below" and "everything above" written out. The test below holds
// this table and the doc to each other, and the code to both.
const Graph kAllowed = {
    {"core", {}},
    {"sim", {"core"}},
    {"vpr", {"core"}},
    {"perception", {"matching", "sim", "core"}},
    {"episode", {"perception", "sim", "core"}},
    {"learning", {"episode", "perception", "vpr", "sim", "core"}},
    {"matching", {"sim", "core"}},
    {"config", {"learning", "matching", "episode", "perception", "vpr", "sim", "core"}},
    {"cluster", {"core"}},
    {"experiment", {"config", "cluster", "learning", "matching", "episode", "perception", "vpr", "sim", "core"}},
    {"sweep",
     {"experiment", "cluster", "config", "learning", "matching", "episode", "perception", "vpr", "sim", "core"}},
    {"render", {"core"}},
    {"figures",
     {"experiment", "render", "config", "cluster", "learning", "matching", "episode", "perception", "vpr", "sim",
      "core"}},
    {"app", {"config", "matching", "sim", "core"}},
    {"bench",
     {"experiment", "render", "config", "cluster", "learning", "matching", "episode", "perception", "vpr", "sim",
      "core"}},
    {"cli",
     {"core", "sim", "vpr", "perception", "episode", "learning", "matching", "config", "cluster", "experiment", "sweep",
      "render", "figures", "app", "bench"}},
    {"python",
     {"app", "experiment", "render", "config", "cluster", "learning", "matching", "episode", "perception", "vpr", "sim",
      "core"}},
};

// One `#include "folder/file.h"` of a module's source.
struct Include {
  std::string from;   // the including file's folder
  std::string to;     // the included file's folder (its first path segment)
  std::string where;  // file:line
};

std::vector<Include> includes_of(const std::string& text, const std::string& from, const std::string& file) {
  static const std::regex inc(R"re(^\s*#\s*include\s*"([^"]+)")re");
  std::vector<Include> out;
  int n = 0;
  for (const std::string& l : lines_of(text)) {
    ++n;
    std::smatch m;
    if (!std::regex_search(l, m, inc)) continue;
    const std::string target = m[1];
    const auto slash = target.find('/');
    out.push_back({from, slash == std::string::npos ? "" : target.substr(0, slash), file + ":" + std::to_string(n)});
  }
  return out;
}

std::vector<Include> scan_includes(const fs::path& root, const std::vector<std::string>& modules) {
  std::vector<Include> out;
  for (const std::string& m : modules) {
    if (!fs::is_directory(root / m)) continue;
    for (const auto& e : fs::recursive_directory_iterator(root / m)) {
      const std::string ext = e.path().extension().string();
      if (!e.is_regular_file() || (ext != ".h" && ext != ".cpp" && ext != ".hpp" && ext != ".cc")) continue;
      const auto inc = includes_of(slurp(e.path()), m, fs::relative(e.path(), root).string());
      out.insert(out.end(), inc.begin(), inc.end());
    }
  }
  return out;
}

// The folder graph of the includes (edges between different folders only).
Graph graph_of(const std::vector<Include>& includes) {
  Graph g;
  for (const Include& i : includes)
    if (i.to != i.from) g[i.from].insert(i.to);
  return g;
}

// One message per include that `allowed` does not allow (or that names no module).
std::vector<std::string> layering_violations(const std::vector<Include>& includes, const Graph& allowed) {
  std::vector<std::string> out;
  for (const Include& i : includes) {
    if (i.to == i.from) continue;
    const auto a = allowed.find(i.from);
    if (!allowed.count(i.to))
      out.push_back(i.where + ": includes '" + i.to +
                    "/', which is not a module folder (the include root is the repository)");
    else if (a == allowed.end() || !a->second.count(i.to))
      out.push_back(i.where + ": " + i.from + "/ includes " + i.to + "/, which the layering does not allow");
  }
  return out;
}

// A cycle of the graph as "a -> b -> a", if it has one.
std::optional<std::string> find_cycle(const Graph& g) {
  std::map<std::string, int> state;  // 1 on the path, 2 done
  std::vector<std::string> path;
  std::optional<std::string> found;
  std::function<void(const std::string&)> visit = [&](const std::string& n) {
    state[n] = 1;
    path.push_back(n);
    if (const auto it = g.find(n); it != g.end())
      for (const std::string& m : it->second) {
        if (found) break;
        if (state[m] == 1) {
          std::string c;
          for (auto p = std::find(path.begin(), path.end(), m); p != path.end(); ++p) c += *p + " -> ";
          found = c + m;
        } else if (state[m] == 0) {
          visit(m);
        }
      }
    path.pop_back();
    state[n] = 2;
  };
  for (const auto& [n, _] : g)
    if (!found && state[n] == 0) visit(n);
  return found;
}

// A row of DESIGN.md's "Modules" table: the folders its 'includes' cell names, and
// what it allows with "and below" (every named folder's own allowance too) and
// "everything above" (every folder of an earlier row) written out.
struct ModuleRow {
  std::string folder;
  Set named;
  Set allowed;
};

std::vector<ModuleRow> design_module_rows(const std::string& md) {
  std::vector<ModuleRow> rows;
  std::map<std::string, Set> allowed;
  std::size_t includes_col = std::string::npos;
  for (const std::string& l : section_lines(md, "Modules")) {
    const auto cells = cells_of(l);
    if (cells.empty() || is_separator(cells)) continue;
    if (cells[0] == "folder") {
      includes_col = std::find(cells.begin(), cells.end(), "includes") - cells.begin();
      continue;
    }
    if (includes_col >= cells.size()) continue;
    const auto folder = code_spans(cells[0]);
    if (folder.size() != 1) continue;
    ModuleRow row{folder[0], {}, {}};
    std::string cell = cells[includes_col];
    if (cell == "everything above") {
      for (const ModuleRow& r : rows) row.allowed.insert(r.folder);
    } else if (cell != "—" && cell != "-" && !cell.empty()) {
      bool below = false;
      if (const std::string suffix = " and below"; cell.size() > suffix.size() && cell.ends_with(suffix)) {
        below = true;
        cell.resize(cell.size() - suffix.size());
      }
      for (std::string n : split(cell, ",")) {
        n.erase(std::remove(n.begin(), n.end(), '`'), n.end());
        row.named.insert(n);
        row.allowed.insert(n);
        if (below) row.allowed.insert(allowed[n].begin(), allowed[n].end());
      }
    }
    allowed[row.folder] = row.allowed;
    rows.push_back(row);
  }
  return rows;
}

// The layering line: the code spans of the lines after `marker`, up to a blank line;
// each is a chain `a, b → {c, d} → e` of groups, every member of a group above every
// member of the next. Returns the chains' edges.
Graph layering_line_edges(const std::string& md, const std::string& marker, std::vector<std::string>* spans = nullptr) {
  Graph g;
  const auto ls = lines_of(md);
  auto it =
      std::find_if(ls.begin(), ls.end(), [&](const std::string& l) { return l.find(marker) != std::string::npos; });
  if (it == ls.end()) return g;
  for (++it; it != ls.end() && !trim(*it).empty(); ++it)
    for (std::string chain : code_spans(*it)) {
      if (spans) spans->push_back(trim(chain));
      std::vector<Set> groups;
      for (std::string group : split(chain, "→")) {
        group.erase(std::remove_if(group.begin(), group.end(), [](char c) { return c == '{' || c == '}'; }),
                    group.end());
        Set s;
        for (const std::string& n : split(group, ",")) s.insert(n);
        groups.push_back(s);
      }
      for (std::size_t i = 0; i + 1 < groups.size(); ++i)
        for (const std::string& a : groups[i]) g[a].insert(groups[i + 1].begin(), groups[i + 1].end());
    }
  return g;
}

// One message per edge of `code` that `line` does not imply (b not reachable from a).
std::vector<std::string> unimplied_edges(const Graph& code, const Graph& line) {
  std::vector<std::string> out;
  for (const auto& [a, targets] : code) {
    Set reach;
    std::vector<std::string> todo{a};
    while (!todo.empty()) {
      const std::string n = todo.back();
      todo.pop_back();
      if (const auto it = line.find(n); it != line.end())
        for (const std::string& m : it->second)
          if (reach.insert(m).second) todo.push_back(m);
    }
    for (const std::string& b : targets)
      if (!reach.count(b)) out.push_back(a + " includes " + b + ", which the layering line does not put below it");
  }
  return out;
}

// The folders the root CMakeLists.txt builds as modules: its `foreach(module IN ITEMS ...)`
// list and its other add_subdirectory(name) calls but tests.
Set cmake_modules(const std::string& cmake) {
  Set out;
  static const std::regex items(R"(foreach\(module IN ITEMS([^)]*)\))"), sub(R"(add_subdirectory\(([A-Za-z_]+)\))");
  std::smatch m;
  if (std::regex_search(cmake, m, items)) {
    std::istringstream in(m[1].str());
    for (std::string w; in >> w;) out.insert(w);
  }
  for (auto it = std::sregex_iterator(cmake.begin(), cmake.end(), sub); it != std::sregex_iterator(); ++it)
    if ((*it)[1] != "tests") out.insert((*it)[1]);
  return out;
}

// One message per folder whose allowance differs between the doc and the table.
std::vector<std::string> graph_differences(const Graph& doc, const Graph& table) {
  std::vector<std::string> out;
  const auto list = [](const Graph& g, const std::string& f) {
    const auto it = g.find(f);
    if (it == g.end()) return std::string("(no row)");
    std::string s;
    for (const std::string& x : it->second) s += (s.empty() ? "" : ", ") + x;
    return "{" + s + "}";
  };
  Set folders;
  for (const auto& [f, _] : doc) folders.insert(f);
  for (const auto& [f, _] : table) folders.insert(f);
  for (const std::string& f : folders)
    if (list(doc, f) != list(table, f))
      out.push_back(f + ": docs/DESIGN.md allows " + list(doc, f) + ", the test's kAllowed " + list(table, f));
  return out;
}

// One message per folder a row names that the folder does not include.
std::vector<std::string> stale_names(const std::vector<ModuleRow>& rows, const Graph& code) {
  std::vector<std::string> out;
  for (const ModuleRow& r : rows)
    for (const std::string& n : r.named) {
      const auto it = code.find(r.folder);
      if (it == code.end() || !it->second.count(n))
        out.push_back("docs/DESIGN.md names " + n + " for " + r.folder + "/, which includes nothing of " + n + "/");
    }
  return out;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += x + "\n";
  return s;
}

std::string doc(const char* name) { return slurp(kSource / name); }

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

TEST(Docs, DesignModulesTableIsTheLayering) {
  Graph from_doc;
  for (const ModuleRow& r : design_module_rows(doc("docs/DESIGN.md"))) from_doc[r.folder] = r.allowed;
  const auto d = graph_differences(from_doc, kAllowed);
  EXPECT_TRUE(d.empty()) << joined(d);
}

// The module folders are the ones CMake builds and the ones README.md's layout lists.
TEST(Docs, ModuleFoldersAreTheBuiltOnes) {
  const Set modules(kModules.begin(), kModules.end());
  EXPECT_EQ(cmake_modules(doc("CMakeLists.txt")), modules);
  Set readme;
  for (const std::string& l : section_lines(doc("README.md"), "Layout of the repository")) {
    static const std::regex folder(R"(^([a-z_]+)/ .*)");
    std::smatch m;
    if (std::regex_match(l, m, folder) && m[1] != "tests") readme.insert(m[1]);
  }
  EXPECT_EQ(readme, modules);
}

TEST(Docs, IncludesFollowTheLayering) {
  const auto includes = scan_includes(kSource, kModules);
  ASSERT_GT(includes.size(), 200u);
  const auto v = layering_violations(includes, kAllowed);
  EXPECT_TRUE(v.empty()) << joined(v);
  EXPECT_EQ(find_cycle(graph_of(includes)), std::nullopt);
}

// A folder DESIGN.md names in its 'includes' cell is one it includes: the table does
// not keep a dependency the code dropped.
TEST(Docs, DesignNamesOnlyRealIncludes) {
  const auto v = stale_names(design_module_rows(doc("docs/DESIGN.md")), graph_of(scan_includes(kSource, kModules)));
  EXPECT_TRUE(v.empty()) << joined(v);
}

TEST(Docs, LayeringLinesImplyEveryInclude) {
  const Graph code = graph_of(scan_includes(kSource, kModules));
  std::vector<std::string> design_spans, readme_spans;
  const Graph design = layering_line_edges(doc("docs/DESIGN.md"), "The layering line", &design_spans);
  layering_line_edges(doc("README.md"), "Layering, each folder above the ones it includes", &readme_spans);
  ASSERT_FALSE(design_spans.empty());
  EXPECT_EQ(readme_spans, design_spans) << "README.md and docs/DESIGN.md give different layering lines";
  const auto v = unimplied_edges(code, design);
  EXPECT_TRUE(v.empty()) << joined(v);
  EXPECT_EQ(find_cycle(design), std::nullopt);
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

TEST(DocsCheckers, ForbiddenIncludesAndUnknownFoldersAreFound) {
  auto inc = includes_of("#include \"sim/world.h\"\n#include <vector>\n  # include \"core/rng.h\"\n", "perception",
                         "perception/x.cpp");
  ASSERT_EQ(inc.size(), 2u);
  EXPECT_EQ(inc[1].to, "core");
  EXPECT_EQ(inc[1].where, "perception/x.cpp:3");
  EXPECT_TRUE(layering_violations(inc, kAllowed).empty());
  const auto bad =
      includes_of("#include \"learning/nnql.h\"\n#include \"local.h\"\n#include \"sim/x.h\"\n", "core", "core/y.h");
  const auto v = layering_violations(bad, kAllowed);
  ASSERT_EQ(v.size(), 3u) << joined(v);
  EXPECT_NE(v[0].find("core/y.h:1: core/ includes learning/"), std::string::npos);
  EXPECT_NE(v[1].find("not a module folder"), std::string::npos);
}

TEST(DocsCheckers, CyclesAreFound) {
  EXPECT_EQ(find_cycle({{"a", {"b"}}, {"b", {"c"}}, {"c", {}}}), std::nullopt);
  EXPECT_EQ(find_cycle({{"a", {"b"}}, {"b", {"c"}}, {"c", {"a"}}}), "a -> b -> c -> a");
  std::vector<Include> both = includes_of("#include \"sim/a.h\"", "core", "c");
  const auto back = includes_of("#include \"core/a.h\"", "sim", "s");
  both.insert(both.end(), back.begin(), back.end());
  EXPECT_TRUE(find_cycle(graph_of(both)).has_value());
}

TEST(DocsCheckers, DesignTableIsExpanded) {
  const char* md = R"(## Modules
| folder | holds | includes |
|---|---|---|
| `core` | x | — |
| `sim` | x | core |
| `perception` | x | sim |
| `top` | x | perception and below |
| `cli` | x | everything above |
## Next
| `late` | x | core |
)";
  const auto rows = design_module_rows(md);
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[2].allowed, (Set{"sim"}));
  EXPECT_EQ(rows[3].named, (Set{"perception"}));
  EXPECT_EQ(rows[3].allowed, (Set{"perception", "sim"}));
  EXPECT_EQ(rows[4].allowed, (Set{"core", "sim", "perception", "top"}));
  // The real table without matching in perception's row differs from kAllowed.
  std::string design = doc("docs/DESIGN.md");
  const std::string cell = "| matching, sim, core |";
  const auto at = design.find(cell);
  ASSERT_NE(at, std::string::npos);
  design.replace(at, cell.size(), "| sim, core |");
  Graph g;
  for (const ModuleRow& r : design_module_rows(design)) g[r.folder] = r.allowed;
  const auto d = graph_differences(g, kAllowed);
  ASSERT_EQ(d.size(), 1u) << joined(d);
  EXPECT_EQ(d[0], "perception: docs/DESIGN.md allows {core, sim}, the test's kAllowed {core, matching, sim}");
  EXPECT_FALSE(layering_violations(scan_includes(kSource, {"perception"}), g).empty());
  // A row naming a folder its sources do not include is stale.
  EXPECT_TRUE(stale_names(rows, {{"sim", {"core"}}, {"perception", {"sim"}}, {"top", {"perception"}}}).empty());
  const auto stale = stale_names(rows, {{"sim", {"core"}}, {"top", {"perception"}}});
  ASSERT_EQ(stale.size(), 1u) << joined(stale);
  EXPECT_EQ(stale[0], "docs/DESIGN.md names sim for perception/, which includes nothing of sim/");
}

TEST(DocsCheckers, CmakeModulesAreRead) {
  EXPECT_EQ(cmake_modules("foreach(module IN ITEMS a b\n  c)\n  add_subdirectory(${module})\nendforeach()\n"
                          "add_subdirectory(cli)\nadd_subdirectory(tests)\nadd_subdirectory(tests/fuzz)\n"),
            (Set{"a", "b", "c", "cli"}));
}

TEST(DocsCheckers, LayeringLineMustImplyIncludes) {
  const char* md = "x\nLayering:\n`a, b → {c, d} → e`;\n`d → f`\n\n`g → h`\n";
  const Graph line = layering_line_edges(md, "Layering:");
  EXPECT_EQ(line, (Graph{{"a", {"c", "d"}}, {"b", {"c", "d"}}, {"c", {"e"}}, {"d", {"e", "f"}}}));
  EXPECT_TRUE(unimplied_edges({{"a", {"e", "f"}}, {"d", {"f"}}}, line).empty());
  const auto v = unimplied_edges({{"c", {"f"}}, {"e", {"a"}}}, line);
  ASSERT_EQ(v.size(), 2u) << joined(v);
  EXPECT_EQ(v[0], "c includes f, which the layering line does not put below it");
}

}  // namespace
}  // namespace amm::test
