// bbq: the command line (DESIGN.md §7); bbq::app::Main (apps/bbq/cli.cc) is all of it.
// Exit codes (README "Exit codes", io/errors.h): 0 done and every plan / episode succeeded,
// 1 ran but some plan or episode failed, 2 usage (flag, config, case file, request),
// 3 I/O (a file that cannot be read or written), 4 internal error.
#include <string>

#include "apps/bbq/commands.h"

#ifndef BBQ_VERSION
#define BBQ_VERSION "unknown"
#endif
#ifndef BBQ_GIT_COMMIT
#define BBQ_GIT_COMMIT "unknown"
#endif

int main(int argc, char** argv) {
  return bbq::app::Main(argc, argv,
                        std::string("bbq ") + BBQ_VERSION + " (" + BBQ_GIT_COMMIT + ")");
}
