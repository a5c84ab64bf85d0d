// The scenario from its YAML tree: every section read through its field table, and the
// cross-field rules (sizes, work budgets, methods, baselines) checked at the node to blame.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "config/reader.h"
#include "config/scenario.h"

namespace amm::scenario_detail {

Scenario parse_scenario(const Node& root, const Reader& r, const std::string& default_name);
// Parses `text`, applies the overrides and reads the scenario.
Scenario load(const std::string& text, const std::string& origin, const std::vector<std::string>& overrides,
              const std::string& default_name, const std::filesystem::path& base_dir);
// Default scenario name from a file name: its stem, made a valid name.
std::string name_from_path(const std::string& path);

}  // namespace amm::scenario_detail
