#include "apps/bbq/commands.h"

namespace bbq::app {

std::vector<Verb>& Verbs() {
  static std::vector<Verb> verbs;
  return verbs;
}

void RegisterCommands(CLI::App& app) {
  RegisterConfig(app);
  RegisterPlan(app);
  RegisterBench(app);
  RegisterSim(app);
  RegisterBatch(app);
  RegisterCases(app);
  RegisterMerge(app);
  RegisterReport(app);
  RegisterCompare(app);
}

int Run(CLI::App& app) {
  for (const Verb& v : Verbs())
    if (v.command->parsed()) return v.run();
  (void)app;
  return 2;
}

}  // namespace bbq::app
