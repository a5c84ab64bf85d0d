// The scenario loader's public API (config/scenario.h): files, text, the built-in
// scenario. How it works: the text is parsed into our own YAML tree
// (config/yaml_tree.h), the --set overrides are spliced into it
// (config/overrides.h), and the tree is read through one typed accessor layer
// (config/reader.h) that fills the module config structs, each through its field
// table (config/schema.h), which to_yaml() walks too; config/parse.cpp
// checks the cross-field rules. See docs/SCENARIOS.md for the format.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "config/limits.h"
#include "config/parse.h"
#include "config/scenario.h"
#include "config/source.h"
#include "config/yaml_tree.h"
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

namespace {

// A whole regular file of at most kMaxInputBytes.
std::string read_input_file(const std::string& path, const Source& src) {
  {
    std::error_code ec;  // a FIFO would block, a device never end: regular files only
    const fs::file_status st = fs::status(path, ec);
    if (!ec && fs::exists(st) && !fs::is_regular_file(st))
      src.fail_file(fs::is_directory(st) ? "cannot read: Is a directory" : "cannot read: not a regular file");
  }
  errno = 0;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) src.fail_file(std::string("cannot read: ") + std::strerror(errno));
  std::string text;
  char buf[1 << 16];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) {
    text.append(buf, n);
    if (text.size() > kMaxInputBytes) {
      std::fclose(f);
      src.fail_file("cannot read: larger than " + std::to_string(kMaxInputBytes) + " bytes");
    }
  }
  const int err = std::ferror(f) ? errno : 0;
  std::fclose(f);
  if (err) src.fail_file(std::string("cannot read: ") + std::strerror(err));
  return text;
}

}  // namespace

Scenario load_scenario_file(const std::string& path, const std::vector<std::string>& overrides) {
  const Source src(path, overrides);
  const std::string text = read_input_file(path, src);
  return load(text, path, overrides, name_from_path(path), fs::path(path).parent_path());
}

const std::vector<std::string> kNoOverrides;

YamlNode read_yaml_file(const std::string& path) {
  const Source src(path, kNoOverrides);
  return public_node(parse_yaml(read_input_file(path, src), src, -1, ""));
}

void fail_at(const std::string& origin, int line, int col, const std::string& msg) {
  Loc loc;
  loc.line = line;
  loc.col = col;
  Source(origin, kNoOverrides).fail(loc, msg);
}

std::string yaml_quoted(std::string_view s) { return in_quotes(s); }

Scenario builtin_scenario(const std::vector<std::string>& overrides) {
  return load_scenario_text(builtin_scenario_text(), "<builtin>", overrides);
}

}  // namespace amm
