// The scenario loader's public API (config/scenario.h): files, text, the built-in
// scenario. How it works: the text is parsed into our own YAML tree
// (config/yaml_tree.h), the --set overrides are spliced into it
// (config/overrides.h), and the tree is read through one typed accessor layer
// (config/reader.h) that fills the module config structs, each through its field
// table (config/schema.h), which to_yaml() walks too; config/parse.cpp
// checks the cross-field rules. See docs/SCENARIOS.md for the format.
#include <filesystem>

#include "config/parse.h"
#include "config/scenario.h"
#include "config/source.h"
#include "core/def_check.h"

namespace amm {

namespace fs = std::filesystem;
using namespace scenario_detail;

EpisodeSetup Scenario::episode_setup(const LayoutDef& layout, IcsMode mode) const {
  return make_episode_setup(layout.pole_radius, robot, actions, episode, perception, mode);
}

WorldDef Scenario::world_def(const LayoutDef& layout) const { return episode_setup(layout, IcsMode::None).world(); }

void OutputDef::validate() const {
  check_closed(episodes, 0, 1000, "output.episodes");
  check_at_least(bootstrap_resamples, 1, "output.bootstrap_resamples");
  check_at_least(early_steps, 0, "output.early_steps");
}

void LocalizationDef::validate() const {
  amm::validate(ransac);
  check_positive(success_radius, "localization.success_radius");
  check_closed(dummy_maps, 0, 100, "localization.dummy_maps");
  check_at_least(local_radius, 0, "localization.local_radius");
  if (mode != LocalizationMode::Global && mode != LocalizationMode::Track)
    fail_def("localization.mode", "is not a mode");
  tracker().validate();
}

const char* localization_mode_name(LocalizationMode m) { return m == LocalizationMode::Track ? "track" : "global"; }

Scenario load_scenario_text(const std::string& text, const std::string& origin,
                            const std::vector<std::string>& overrides) {
  return load(text, origin, overrides, "quick", fs::path(origin).parent_path());
}

Scenario load_scenario_file(const std::string& path, const std::vector<std::string>& overrides) {
  const Source src(path, overrides);
  const std::string text = read_input_file(src);
  return load(text, path, overrides, name_from_path(path), fs::path(path).parent_path());
}

Scenario builtin_scenario(const std::vector<std::string>& overrides) {
  return load_scenario_text(builtin_scenario_text(), "<builtin>", overrides);
}

}  // namespace amm
