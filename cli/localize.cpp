// `amm localize`: 2-point RANSAC map matching of two CSV files (app/localizer_cli.h).
#include <iostream>
#include <memory>
#include <string>

#include "app/localizer_cli.h"
#include "cli/command.h"

namespace amm::cli {

Command add_localize(CLI::App& app, Common&) {
  struct Args {
    std::string map_csv, local_csv;
    int top_k = 10;
  };
  auto a = std::make_shared<Args>();
  Command cmd;
  cmd.app = app.add_subcommand("localize", "Match local landmarks against a map: ranked pose hypotheses as CSV");
  cmd.app->add_option("--map", a->map_csv, "Map CSV (x,y per line; a header names the columns: x,y or pole,x,y)")
      ->required();
  cmd.app->add_option("--local", a->local_csv, "Local landmarks CSV (as --map)")->required();
  cmd.app->add_option("--top", a->top_k, "Hypotheses to print")->check(CLI::Range(1, 1000))->capture_default_str();
  cmd.run = [a](Executor&) { return run_localize(a->map_csv, a->local_csv, a->top_k, std::cout); };
  cmd.prints_when_complete = true;
  return cmd;
}

}  // namespace amm::cli
