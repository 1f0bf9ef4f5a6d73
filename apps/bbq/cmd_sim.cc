#include "apps/bbq/commands.h"

namespace bbq::app {

void RegisterSim(CLI::App& app) { (void)app; }

}  // namespace bbq::app
