// The helpers every subcommand shares (cli/command.h).
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "app/cli_env.h"
#include "cli/command.h"
#include "config/limits.h"
#include "core/error.h"
#include "core/text.h"

namespace amm::cli {

namespace fs = std::filesystem;

void add_common(CLI::App* cmd, Common& c) {
  cmd->add_option("--set", c.sets, "Override one scenario value, KEY.PATH=VALUE (repeatable)");
}

Scenario load(const std::string& path, const Common& c) {
  return path.empty() ? builtin_scenario(c.sets) : load_scenario_file(path, c.sets);
}

std::string name_list(const std::vector<std::string>& names, const char* last) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i == 0 ? "" : i + 1 == names.size() ? last : ", ") + names[i];
  return out;
}

void check_models_dir(const std::string& dir) {
  if (dir.empty()) return;
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw UsageError("--models " + dir + ": no such folder");
  if (!fs::is_directory(dir, ec)) throw UsageError("--models " + dir + ": not a folder");
}

std::vector<std::string> reuse_sources(const std::vector<std::string>& dirs) {
  std::vector<std::string> sources;
  std::error_code ec;
  for (const std::string& dir : dirs) {
    if (!fs::exists(dir, ec)) throw UsageError("--reuse " + dir + ": no such folder");
    if (!fs::is_directory(dir, ec)) throw UsageError("--reuse " + dir + ": not a folder");
    sources.push_back(dir);
    for (std::size_t k = 0; fs::is_directory(dir + "/point" + std::to_string(k), ec); ++k)
      sources.push_back(dir + "/point" + std::to_string(k));
  }
  return sources;
}

void check_out_dir(const std::string& dir, const std::string& flag) {
  std::error_code ec;
  const fs::path p = fs::absolute(fs::path(dir), ec);
  if (ec) throw UsageError(flag + " " + dir + ": " + ec.message());
  fs::path a = p;
  while (!a.empty() && !fs::exists(a, ec)) {
    if (a == a.parent_path()) break;
    a = a.parent_path();
  }
  if (!fs::is_directory(a, ec)) throw UsageError(flag + " " + dir + ": " + a.string() + " is not a folder");
  if (::access(a.c_str(), W_OK | X_OK) != 0)
    throw UsageError(flag + " " + dir + ": cannot write in " + a.string() + ": " + std::strerror(errno));
}

std::string checked_seeds(const std::string& text) {
  const auto n = parse_int(text);
  if (!n || *n < 1 || *n > scenario_detail::kMaxSeeds) {
    throw UsageError("--seeds: expected a whole number of replicates in [1, " +
                     std::to_string(scenario_detail::kMaxSeeds) + "], got '" + one_line(text, 200) + "'");
  }
  return std::to_string(*n);
}

}  // namespace amm::cli
