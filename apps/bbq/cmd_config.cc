// bbq config [--config FILE]: print the effective configuration.
#include <iostream>
#include <memory>

#include "apps/bbq/commands.h"
#include "bbq/io/config.h"

namespace bbq::app {

void RegisterConfig(CLI::App& app) {
  auto file = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("config", "print the effective configuration (YAML)");
  cmd->add_option("--config", *file, "YAML file loaded on top of config/default.yaml");
  Verbs().push_back({cmd, [file] {
                       std::cout << DumpConfig(LoadVerbConfig(*file));
                       return 0;
                     }});
}

}  // namespace bbq::app
