// The includes between the module folders held against docs/DESIGN.md (issue #27, item 4):
// they follow its "Modules" table (kAllowed below is that table as data, checked against
// the doc), its explicit names are real includes, the include graph has no cycle, and the
// layering lines of docs/DESIGN.md and README.md (the same lines) imply every include.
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

#include "docs/markdown.h"
#include "support/scenario_support.h"

namespace amm::test {
namespace {

using Set = std::set<std::string>;
using Graph = std::map<std::string, Set>;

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
    for (const std::string& chain : code_spans(*it)) {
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

// ================================================================ the real documents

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
