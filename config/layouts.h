// Reading one item of `layouts`: its type, its keys, its file (resolved and checked)
// and the cross-field rules of a layout, with an upper estimate of its pole count.
#pragma once

#include <string>

#include "config/reader.h"
#include "config/scenario.h"

namespace amm::scenario_detail {

struct LayoutRead {
  LayoutDef def;
  Loc loc;                    // the item
  Loc name_loc;               // its name (or the item)
  Loc size_loc;               // the value that sets its pole count
  double expected_poles = 0;  // upper estimate of the prototype's poles
};

LayoutRead read_layout(const Reader& r, const Node& item, const std::string& path);

}  // namespace amm::scenario_detail
