// `amm bench`: the simulator against its baselines, or the step localizer's tracking
// against the full search (bench/bench.h).
#include "bench/bench.h"

#include <memory>

#include "cli/command.h"

namespace amm::cli {

Command add_bench(CLI::App& app, Common& c) {
  auto options = std::make_shared<BenchOptions>();
  Command cmd;
  cmd.app = app.add_subcommand("bench", "Measure the simulator against its baselines (same run)");
  cmd.app->add_option("--scans", options->scans, "Scans per layout and implementation")->check(CLI::Range(1, 10000000));
  cmd.app->add_option("--episodes", options->episodes, "Random-policy episodes")->check(CLI::Range(1, 1000000));
  cmd.app->add_option("--poles-csv", options->pole_csv, "Also measure a real pole map (x,y CSV)");
  cmd.app->add_flag("--localization", options->localization,
                    "Instead: the step localizer's tracking against the full search on --episodes road test episodes");
  cmd.app
      ->add_option("--noisy-episodes", options->noisy_episodes,
                   "--localization: also this many episodes with odometry noise")
      ->check(CLI::Range(0, 1000000));
  cmd.run = [options, &c](Executor&) {
    options->threads = c.threads;
    return options->localization ? run_localization_bench(*options) : run_bench(*options);
  };
  return cmd;
}

}  // namespace amm::cli
