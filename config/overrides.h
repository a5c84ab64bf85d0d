// --set overrides: "KEY.PATH=VALUE" spliced into the scenario's YAML tree.
//
// Promise: the value is parsed as YAML like the file (every node located at the
// override), so it is then checked exactly like the file; a path through a missing map
// creates it, a list is addressed by item index, a layout given by its type name by key.
#pragma once

#include <string>

#include "config/source.h"
#include "config/yaml_tree.h"

namespace amm::scenario_detail {

void apply_override(Node& root, const std::string& text, int index, const Source& src);

}  // namespace amm::scenario_detail
