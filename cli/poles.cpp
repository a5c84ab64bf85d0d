// `amm poles`: an environment's poles as CSV.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "app/cli_env.h"
#include "cli/command.h"
#include "core/text.h"
#include "experiment/experiment.h"

namespace amm::cli {

namespace {

namespace fs = std::filesystem;

int cmd_poles(const std::string& scenario, const std::string& env, const std::string& layout, const Common& c) {
  const Scenario s = load(scenario, c);
  const LayoutDef& l = pick_layout(s, layout);
  const EnvRef ref = parse_env_ref(env, s.domain_shift);
  const PoleMap map = resolve_env(make_environment_set(s, l), ref);
  std::string out = "pole,x,y\n";
  for (std::size_t i = 0; i < map.size(); ++i) {
    out += std::to_string(i) + "," + format_fixed(map.poles[i].x) + "," + format_fixed(map.poles[i].y) + "\n";
  }
  std::cout << out;
  return 0;
}

}  // namespace

Command add_poles(CLI::App& app, Common& c) {
  auto a = std::make_shared<EnvArgs>();
  Command cmd;
  cmd.app = app.add_subcommand("poles", "Print an environment's poles as CSV (pole,x,y)");
  cmd.app->add_option("scenario", a->scenario, "Scenario file")->required();
  cmd.app->add_option("--env", a->env, "prototype, train:K, test:K or source:K")->capture_default_str();
  cmd.app->add_option("--layout", a->layout, "Layout name (default: the scenario's first)");
  add_common(cmd.app, c);
  cmd.run = [a, &c](Executor&) { return cmd_poles(a->scenario, a->env, a->layout, c); };
  cmd.prints_when_complete = true;
  return cmd;
}

}  // namespace amm::cli
