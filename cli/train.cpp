// `amm train`: one learned method's model on one layout.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "app/cli_env.h"
#include "cli/command.h"
#include "config/method.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "experiment/experiment.h"

namespace amm::cli {

namespace {

namespace fs = std::filesystem;

struct TrainArgs {
  std::string scenario, method, out, layout;
};

int cmd_train(const std::string& scenario, const std::string& method, const std::string& out, const std::string& layout,
              const Common& c) {
  const Scenario s = load(scenario, c);
  const LayoutDef& l = pick_layout(s, layout);
  const MethodSpec* spec = find_method_spec(method);
  if (!spec || !spec->learned) {
    throw UsageError("--method: '" + method + "' is not a learned method (" + name_list(learned_method_names(), ", ") +
                     ")");
  }
  check_output_path(out, true);  // before training, not after
  const TrainedModelInfo info = train_and_save(s, l, method, out, RunOptions{c.threads, "", ""});
  if (!c.quiet) {
    std::fprintf(stderr, "wrote %s: %zu memory items, %zu bytes in memory, %ld training steps in %.2f s\n", out.c_str(),
                 info.items, info.bytes, info.steps, info.seconds);
  }
  return 0;
}

}  // namespace

Command add_train(CLI::App& app, Common& c) {
  auto a = std::make_shared<TrainArgs>();
  Command cmd;
  cmd.app = app.add_subcommand("train", "Train one method's model on one layout and write the model file");
  cmd.app->add_option("scenario", a->scenario, "Scenario file")->required();
  cmd.app->add_option("--method", a->method, "Method: " + name_list(learned_method_names(), " or "))->required();
  cmd.app->add_option("--out", a->out, "Model file to write")->required();
  cmd.app->add_option("--layout", a->layout, "Layout name (default: the scenario's first)");
  add_common(cmd.app, c);
  cmd.run = [a, &c](Executor&) { return cmd_train(a->scenario, a->method, a->out, a->layout, c); };
  return cmd;
}

}  // namespace amm::cli
