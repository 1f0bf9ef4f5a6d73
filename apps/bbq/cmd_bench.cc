#include "apps/bbq/commands.h"

namespace bbq::app {

void RegisterBench(CLI::App& app) { (void)app; }

}  // namespace bbq::app
