#include "apps/bbq/commands.h"

namespace bbq::app {

std::string& RobotFlag() {
  static std::string robot;
  return robot;
}

Config LoadVerbConfig(const std::string& path) {
  return LoadConfigOrDefault(path, RobotFlag());
}

std::vector<Verb>& Verbs() {
  static std::vector<Verb> verbs;
  return verbs;
}

void RegisterCommands(CLI::App& app) {
  // Before or after the verb (the verbs fall through to it): bbq --robot go2 sim ...
  app.add_option("--robot", RobotFlag(),
                 "the robot of models/<name>/ (aliengo, go2; default: the config's robot.name)");
  app.fallthrough();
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
