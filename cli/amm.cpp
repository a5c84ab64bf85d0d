// The `amm` program: parses the command line, runs the one subcommand given (one file per
// subcommand, cli/command.h) and turns its errors into exit codes (core/error.h).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "app/cli_env.h"
#include "cli/command.h"
#include "cluster/executor.h"
#include "cluster/work_split.h"
#include "core/cancel.h"
#include "core/error.h"
#include "core/progress.h"
#include "core/text.h"
#include "render/canvas.h"

using namespace amm;
using namespace amm::cli;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  // OpenCV's and GStreamer's own messages are not ours to print (a user's setting wins).
  ::setenv("OPENCV_LOG_LEVEL", "ERROR", 0);
  ::setenv("OPENCV_VIDEOIO_PRIORITY_GSTREAMER", "0", 0);
  ::setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);
  install_interrupt_handler();  // first thing: Ctrl-C is 130 from here on
  CLI::App app{"amm: active map-matching simulator and learning engine"};
  app.set_version_flag("--version", std::string("amm ") + AMM_VERSION);
  app.require_subcommand(1);
  app.fallthrough();  // --threads and --quiet may also follow the subcommand
  Common common;
  app.add_option("--threads", common.threads, "Worker threads (0 = all cores); results do not depend on it")
      ->check(CLI::Range(0, 1024));
  app.add_flag("--quiet,-q", common.quiet, "No progress output");

  const std::vector<Command> commands = {add_validate(app, common), add_poles(app, common),    add_scan(app, common),
                                         add_describe(app, common), add_run(app, common),      add_render(app, common),
                                         add_train(app, common),    add_localize(app, common), add_sweep(app, common),
                                         add_bench(app, common)};

  // An unknown subcommand is named (CLI11 would only say that one is required).
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--threads") {
      ++i;
      continue;
    }
    if (arg.empty() || arg[0] == '-') continue;
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
      names.push_back(sub->get_name());
    if (std::find(names.begin(), names.end(), arg) != names.end()) break;
    if (launcher_rank() == 0) {
      const auto near = closest_match(arg, names);
      std::cerr << "amm: unknown subcommand '" << one_line(arg, 200) << "'"
                << (near ? "; did you mean '" + *near + "'?" : "; subcommands: " + name_list(names, ", "))
                << " (see amm --help)\n";
    }
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    if (launcher_rank() == 0) std::cerr << "amm: " << one_line(e.what()) << " (see amm --help)\n";
    return 2;
  }
  // The subcommand given (CLI11 made sure there is exactly one).
  const auto chosen = std::find_if(commands.begin(), commands.end(), [](const Command& c) { return bool(*c.app); });
  if (chosen == commands.end()) return 2;
  const Command& command = *chosen;
  // Arguments only the command checks (--seeds N is --set seeds=N, but its errors name
  // --seeds), before any rank starts; rank 0 alone says what is wrong.
  try {
    command.prepare();
  } catch (const UsageError& e) {
    if (launcher_rank() == 0) std::cerr << "amm: " << e.what() << "\n";  // one line already
    return 2;
  }

  // Under mpirun or srun only run and sweep split their work; every other command runs
  // on rank 0 alone (the others would print the same output again, or write one file
  // together), and the other ranks exit 0 at once.
  if (!command.splits_work && launcher_rank() > 0) return 0;

  // Commands that print their result only when it is complete stop at the first Ctrl-C.
  set_interrupt_exits(command.prints_when_complete);
  if (common.quiet) set_progress_mode(ProgressMode::Off);
  // Under mpirun or srun the run and sweep commands split their work over the ranks.
  std::unique_ptr<Cluster> cluster =
      command.splits_work ? make_cluster(argc, argv) : std::unique_ptr<Cluster>(std::make_unique<LocalCluster>());
  if (!cluster->root()) set_progress_mode(ProgressMode::Off);  // rank 0 speaks for the run
  // What run and sweep hand their phases to (cluster/executor.h).
  const std::unique_ptr<Executor> executor = make_executor(*cluster);
  // An error's kind is its exit status (core/error.h): bad usage or input 2 with the
  // message alone, anything else (our failure) 1 with "error: ". The message is one
  // line, escaped and cut (docs/RELIABILITY.md). A rank other than 0 that fails alone
  // (not a failure the ranks settled together) ends them all.
  const auto fail = [&](const std::exception& e, int status, bool ours) {
    if (!cluster->root()) {
      std::cerr << "amm: rank " << cluster->rank() << ": " << one_line(e.what()) << "\n";
      cluster->abort(status);
    }
    std::cerr << "amm: " << (ours ? "error: " : "") << one_line(e.what()) << "\n";
    return status;
  };
  try {
    return command.run(*executor);
  } catch (const Cancelled&) {
    if (cluster->root()) std::cerr << "amm: interrupted; finished outputs were kept, nothing partial was written\n";
    return 130;
  } catch (const RankFailed& e) {
    // Every rank stops together; rank 0 prints the failing rank's message.
    if (cluster->root()) std::cerr << "amm: " << (e.input ? "" : "error: ") << e.what() << "\n";
    return e.input ? 2 : 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "amm: error: out of memory\n";
    return 1;
  } catch (const InputError& e) {
    return fail(e, 2, false);
  } catch (const fs::filesystem_error& e) {  // a path the user gave
    return fail(e, 2, false);
  } catch (const RenderError& e) {  // says what could not be drawn or encoded
    return fail(e, 1, false);
  } catch (const std::exception& e) {
    return fail(e, 1, true);
  }
  return 2;
}
