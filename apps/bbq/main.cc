// bbq: the command line (DESIGN.md §7). Each verb lives in its own file of apps/bbq/.
#include <CLI/CLI.hpp>

#include <exception>
#include <iostream>

#include "apps/bbq/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"bbq: a quadruped that jumps and bumps a falling ball to a chosen landing point"};
  app.require_subcommand(1);
  bbq::app::RegisterCommands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return bbq::app::Run(app);
  } catch (const std::exception& e) {
    std::cerr << "bbq: error: " << e.what() << "\n";
    return 1;
  }
}
