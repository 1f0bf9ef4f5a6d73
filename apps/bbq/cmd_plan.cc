#include "apps/bbq/commands.h"

namespace bbq::app {

void RegisterPlan(CLI::App& app) { (void)app; }

}  // namespace bbq::app
