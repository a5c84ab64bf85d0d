// Locations in a scenario and the errors that name them.
//
// Promise: every node of a scenario knows where it came from (a line and column of the
// text, or the --set override); Source::fail() throws the one-line ScenarioError
// "ORIGIN:LINE:COL: msg" (or "--set KEY=VALUE: msg").
#pragma once

#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "config/scenario.h"
#include "config/text.h"

namespace amm::scenario_detail {

struct Loc {
  int line = 1, col = 1;    // 1-based, in the scenario text
  int override_index = -1;  // >= 0: the node came from that --set override
};

// Names locations in messages and throws.
class Source {
 public:
  Source(std::string origin, const std::vector<std::string>& overrides)
      : origin_(std::move(origin)), overrides_(overrides) {}
  const std::string& origin() const { return origin_; }

  std::string where(const Loc& loc) const {
    if (loc.override_index >= 0)
      return "--set " + printable(overrides_[static_cast<std::size_t>(loc.override_index)], 200);
    return printable(origin_, 400) + ":" + std::to_string(loc.line) + ":" + std::to_string(loc.col);
  }
  [[noreturn]] void fail(const Loc& loc, const std::string& msg) const {
    throw ScenarioError(printable(where(loc) + ": " + msg, 2000));
  }
  [[noreturn]] void fail_file(const std::string& msg) const {
    throw ScenarioError(printable(origin_ + ": " + msg, 2000));
  }

 private:
  std::string origin_;
  const std::vector<std::string>& overrides_;
};

// Of several nodes that together break a rule, the one to blame: the latest override

// Of several nodes that together break a rule, the one to blame: the latest override
// among them, else the last one in the file (the value that made the set inconsistent).
Loc blame(std::initializer_list<Loc> locs);

}  // namespace amm::scenario_detail
