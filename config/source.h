// Locations in a strict YAML file (a scenario or a sweep) and the errors that name them.
//
// Promise: every node of a document knows where it came from (a line and column of the
// text, or the --set override); Source::fail() throws the one-line ScenarioError
// "ORIGIN:LINE:COL: msg" (or "--set KEY=VALUE: msg"). read_input_file() reads the file a
// Source names, a regular file of at most kMaxInputBytes, or fails naming it.
#pragma once

#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "config/scenario.h"
#include "config/text.h"

namespace amm::scenario_detail {

struct Loc {
  int line = 1, col = 1;    // 1-based, in the text (a scenario or a sweep file)
  int override_index = -1;  // >= 0: the node came from that --set override
};

// What a text is, for the messages about its top level (config/reader.h, MapReader).
enum class Document { Scenario, Sweep };

// Names locations in messages and throws.
class Source {
 public:
  Source(std::string origin, const std::vector<std::string>& overrides, Document document = Document::Scenario)
      : origin_(std::move(origin)), overrides_(overrides), document_(document) {}
  const std::string& origin() const { return origin_; }
  Document document() const { return document_; }
  // "the scenario", "the sweep": the top level in messages.
  const char* document_name() const { return document_ == Document::Sweep ? "the sweep" : "the scenario"; }

  std::string where(const Loc& loc) const {
    if (loc.override_index >= 0)
      return "--set " + printable(overrides_[static_cast<std::size_t>(loc.override_index)], 200);
    return printable(origin_, 400) + ":" + std::to_string(loc.line) + ":" + std::to_string(loc.col);
  }
  [[noreturn]] void fail(const Loc& loc, const std::string& msg) const {
    throw ScenarioError(printable(where(loc) + ": " + msg, 2000), loc.override_index);
  }
  [[noreturn]] void fail_file(const std::string& msg) const {
    throw ScenarioError(printable(origin_ + ": " + msg, 2000));
  }

 private:
  std::string origin_;
  const std::vector<std::string>& overrides_;
  Document document_;
};

// The whole text of the file `src` names (its origin): a regular file of at most
// kMaxInputBytes (config/limits.h); else fails "ORIGIN: cannot read: ...".
std::string read_input_file(const Source& src);

// Of several nodes that together break a rule, the one to blame: the latest override
// among them, else the last one in the file (the value that made the set inconsistent).
Loc blame(std::initializer_list<Loc> locs);

}  // namespace amm::scenario_detail
