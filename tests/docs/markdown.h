// Helpers of the documentation tests (tests/docs/): a document's text, and its lines,
// table cells, code spans and sections.
#pragma once

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include "support/scenario_support.h"

namespace amm::test {

// A document of the repository (a path from its root), as text.
inline std::string doc(const char* name) { return slurp(kSource / name); }

// The lines of `v`, one per line (a test's message).
inline std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += x + "\n";
  return s;
}

inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

inline std::string trim(std::string s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

// The cells of a table row `| a | b |` (a `\|` stays in its cell); empty if not a row.
inline std::vector<std::string> cells_of(const std::string& line) {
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

inline bool is_separator(const std::vector<std::string>& cells) {
  return !cells.empty() && std::all_of(cells.begin(), cells.end(), [](const std::string& c) {
    return !c.empty() && c.find_first_not_of("-: ") == std::string::npos;
  });
}

// Every `code span` of a text.
inline std::vector<std::string> code_spans(const std::string& s) {
  std::vector<std::string> out;
  for (std::size_t b = s.find('`'); b != std::string::npos; b = s.find('`', b)) {
    const std::size_t e = s.find('`', b + 1);
    if (e == std::string::npos) break;
    out.push_back(s.substr(b + 1, e - b - 1));
    b = e + 1;
  }
  return out;
}

inline std::vector<std::string> split(const std::string& s, const std::string& sep) {
  std::vector<std::string> out;
  std::size_t b = 0;
  for (std::size_t e; (e = s.find(sep, b)) != std::string::npos; b = e + sep.size())
    out.push_back(trim(s.substr(b, e - b)));
  out.push_back(trim(s.substr(b)));
  return out;
}

// The lines of section `## title` (up to the next `## `).
inline std::vector<std::string> section_lines(const std::string& md, const std::string& title) {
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

}  // namespace amm::test
