// `amm validate`: checks scenario and sweep files.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli/command.h"
#include "core/error.h"
#include "core/text.h"
#include "sweep/sweep.h"

namespace amm::cli {

namespace {

namespace fs = std::filesystem;

int cmd_validate(const std::vector<std::string>& files, const Common& c) {
  int status = 0;
  for (const std::string& f : files) {
    try {
      if (is_sweep_file(f)) {
        const Sweep sweep = load_sweep_file(f, c.sets);  // every point's scenario loaded and checked
        std::cout << "ok " << f << " (sweep, " << sweep.points.size() << " points)\n";
        continue;
      }
      load_scenario_file(f, c.sets);
      std::cout << "ok " << f << "\n";
    } catch (const ScenarioError& e) {
      std::cerr << "amm: " << one_line(e.what()) << "\n";
      status = 2;
    }
  }
  return status;
}

}  // namespace

Command add_validate(CLI::App& app, Common& c) {
  auto files = std::make_shared<std::vector<std::string>>();
  Command cmd;
  cmd.app = app.add_subcommand("validate", "Check scenario and sweep files; prints 'ok FILE' for each valid one");
  cmd.app->add_option("files", *files, "Scenario files")->required();
  add_common(cmd.app, c);
  cmd.run = [files, &c](Executor&) { return cmd_validate(*files, c); };
  cmd.prints_when_complete = true;
  return cmd;
}

}  // namespace amm::cli
