// bbq::app::Main: the whole command line (DESIGN.md §7) as a function, so tests can feed it
// argument lists in-process (tests/cli/). Each verb lives in its own file of apps/bbq/.
// Exit codes (README "Exit codes", io/errors.h): 0 done and every plan / episode succeeded,
// 1 ran but some plan or episode failed, 2 usage (flag, config, case file, request),
// 3 I/O (a file that cannot be read or written), 4 internal error.
#include <CLI/CLI.hpp>
#include <exception>
#include <filesystem>
#include <iostream>

#include "apps/bbq/commands.h"
#include "bbq/io/errors.h"
#include "bbq/system/config.h"

namespace bbq::app {

int Main(int argc, char** argv, const std::string& version) {
  CLI::App app{"bbq: a quadruped that jumps and bumps a falling ball to a chosen landing point"};
  app.set_version_flag("--version", version);
  app.require_subcommand(1);
  Verbs().clear();  // a fresh set of verbs for this app (Main may run many times)
  RobotFlag().clear();
  RegisterCommands(app);
  try {
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      // --help and --version are "errors" with status 0; any other parse error is a usage error.
      return app.exit(e) == 0 ? bbq::kExitOk : bbq::kExitUsage;
    }
    return Run(app);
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

}  // namespace bbq::app
