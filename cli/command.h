// One subcommand of the `amm` program: the options it registers on the CLI11 app and
// what it does once the command line is parsed. Each subcommand lives in its own file
// (cli/<name>.cpp) and is made by its add_<name>(); cli/amm.cpp parses, picks the one
// given, and turns its errors into exit codes (core/error.h).
//
// Promise: a Command's `prepare` runs right after parsing, before any MPI rank starts, and
// throws UsageError for arguments only the command checks (its message is printed by rank
// 0 alone, exit 2); `run` does the work and returns the exit status. Only commands with
// `splits_work` run on every rank under a launcher; the others run on rank 0 alone.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "cluster/executor.h"
#include "config/scenario.h"

namespace amm::cli {

// What every subcommand shares: --set overrides, --threads and --quiet.
struct Common {
  std::vector<std::string> sets;
  int threads = 0;
  bool quiet = false;
};

// What the query commands (poles, scan, describe) read: a scenario, an environment, a
// pose, a layout and (describe) an ICS mode.
struct EnvArgs {
  std::string scenario, env = "prototype", pose, layout, ics = "axis+origin";
};

struct Command {
  CLI::App* app = nullptr;                // the parsed subcommand (*app is true when given)
  std::function<void()> prepare = [] {};  // argument checks after parsing (UsageError)
  std::function<int(Executor&)> run;      // the work; the executor splits it when splits_work
  bool splits_work = false;               // run, sweep: every rank of an MPI launch takes part
  bool prints_when_complete = false;      // its output is complete or absent: the first Ctrl-C ends it
};

// --set KEY.PATH=VALUE on `cmd`.
void add_common(CLI::App* cmd, Common& c);
// The scenario file `path` (the built-in quick scenario when empty) with the --set overrides.
Scenario load(const std::string& path, const Common& c);
// "a, b, c" with `last` before the last name (", " or " or ").
std::string name_list(const std::vector<std::string>& names, const char* last);
// --models: an existing folder (a file or a missing folder is an error, not ignored).
void check_models_dir(const std::string& dir);
// Output folders are checked before any work: an existing folder we may write into, or
// a new path whose nearest existing ancestor is one.
void check_out_dir(const std::string& dir, const std::string& flag);
// `--reuse DIR` (run, sweep): each DIR must be a folder (UsageError otherwise); returns
// the folders whose stages a run may adopt (RunOptions::stage_sources): each DIR, then
// its sweep points DIR/point0, DIR/point1, ... as far as they exist, in that order.
std::vector<std::string> reuse_sources(const std::vector<std::string>& dirs);
// --seeds N of run and sweep as "N" (it is --set seeds=N, but its errors name --seeds).
std::string checked_seeds(const std::string& text);

Command add_validate(CLI::App& app, Common& c);
Command add_poles(CLI::App& app, Common& c);
Command add_scan(CLI::App& app, Common& c);
Command add_describe(CLI::App& app, Common& c);
Command add_run(CLI::App& app, Common& c);
Command add_render(CLI::App& app, Common& c);
Command add_train(CLI::App& app, Common& c);
Command add_localize(CLI::App& app, Common& c);
Command add_sweep(CLI::App& app, Common& c);
Command add_bench(CLI::App& app, Common& c);

}  // namespace amm::cli
