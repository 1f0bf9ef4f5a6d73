// For the configuration tests: the message LoadConfigFromString refuses a YAML text with.
#pragma once

#include <string>

#include "bbq/system/config.h"

namespace bbq::testing {

// The ConfigError message for `yaml` (read as "test.yaml"), or "" if it loads.
inline std::string ConfigErrorOf(const std::string& yaml) {
  try {
    LoadConfigFromString(yaml, "test.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace bbq::testing
