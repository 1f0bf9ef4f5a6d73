// The whole configuration of bbq: plain structs (see each section's header) loaded from YAML.
//
// Loading is strict: an unknown key, a value of the wrong type or out of its range throws
// ConfigError with one line naming the file, the key, the value and the allowed range.
// Missing keys keep their in-class defaults, so a scenario file only lists what it changes.
#pragma once

#include <stdexcept>
#include <string>

#include "bbq/control/params.h"
#include "bbq/model/params.h"
#include "bbq/plan/params.h"
#include "bbq/sim/params.h"

namespace bbq {

struct Config {
  RobotParams robot;
  BallParams ball;
  CollisionParams collision;
  WorldParams world;
  PlannerParams planner;
  ControlParams control;
  SimParams sim;

  template <class V>
  void visit(V& v) {
    v.section("robot", robot);
    v.section("ball", ball);
    v.section("collision", collision);
    v.section("world", world);
    v.section("planner", planner);
    v.section("control", control);
    v.section("sim", sim);
  }
};

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The shipped default file: <source>/config/default.yaml.
std::string DefaultConfigPath();

// Loads `path` on top of the in-class defaults. Throws ConfigError.
Config LoadConfig(const std::string& path);
// Loads YAML text (for tests); `name` is used in error messages.
Config LoadConfigFromString(const std::string& yaml, const std::string& name = "<string>");
// Loads default.yaml, then `path` on top of it if non-empty.
Config LoadConfigOrDefault(const std::string& path);

// The effective configuration as YAML, each value commented with its unit and range.
std::string DumpConfig(const Config& config);

}  // namespace bbq
