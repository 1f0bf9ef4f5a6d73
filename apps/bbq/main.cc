// bbq: the command line (DESIGN.md §7). Each verb lives in its own file of apps/bbq/.
// Exit codes (README "Exit codes", io/errors.h): 0 done and every plan / episode succeeded,
// 1 ran but some plan or episode failed, 2 usage (flag, config, case file, request),
// 3 I/O (a file that cannot be read or written), 4 internal error.
#include <CLI/CLI.hpp>
#include <exception>
#include <filesystem>
#include <iostream>

#include "apps/bbq/commands.h"
#include "bbq/io/config.h"
#include "bbq/io/errors.h"

#ifndef BBQ_VERSION
#define BBQ_VERSION "unknown"
#endif
#ifndef BBQ_GIT_COMMIT
#define BBQ_GIT_COMMIT "unknown"
#endif

int main(int argc, char** argv) {
  CLI::App app{"bbq: a quadruped that jumps and bumps a falling ball to a chosen landing point"};
  app.set_version_flag("--version",
                       std::string("bbq ") + BBQ_VERSION + " (" + BBQ_GIT_COMMIT + ")");
  app.require_subcommand(1);
  bbq::app::RegisterCommands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" with status 0; every other parse error is a usage error.
    return app.exit(e) == 0 ? bbq::kExitOk : bbq::kExitUsage;
  }
  try {
    return bbq::app::Run(app);
  } catch (const bbq::IoError& e) {
    std::cerr << "bbq: error: " << e.what() << "\n";
    return bbq::kExitIo;
  } catch (const std::filesystem::filesystem_error& e) {
    std::cerr << "bbq: error: " << e.what() << "\n";
    return bbq::kExitIo;
  } catch (const bbq::ConfigError& e) {
    std::cerr << "bbq: error: " << e.what() << "\n";
    return bbq::kExitUsage;
  } catch (const std::invalid_argument& e) {  // UsageError and the verbs' argument checks
    std::cerr << "bbq: error: " << e.what() << "\n";
    return bbq::kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "bbq: internal error: " << e.what() << "\n";
    return bbq::kExitInternal;
  } catch (...) {
    std::cerr << "bbq: internal error: unknown exception\n";
    return bbq::kExitInternal;
  }
}
