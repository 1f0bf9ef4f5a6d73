// The whole configuration of bbq: plain structs (see each section's header) loaded from YAML.
//
// Loading is strict: an unknown key, a value of the wrong type, out of its range or not one of
// its enumerated words, a key or section given twice, a key with no value (`key:`, `key: ~`)
// and a second YAML document each throw ConfigError with one line naming the file:line, the
// key, the value and what is allowed (numbers go through io/validate.h). Missing keys keep
// their in-class defaults, so a scenario file only lists what it changes; an empty file
// changes nothing.
//
// The visit() members declare each field once, with what it may hold:
//   v(name, number_or_array, lo, hi, unit)   double, int or std::array<double, N> in [lo, hi]
//   v(name, flag)                            bool
//   v(name, word, {"a", "b"})                std::string, one of the listed words
//   v(name, text)                            std::string, free text (e.g. a path)
#pragma once

#include <stdexcept>
#include <string>

#include "bbq/control/params.h"
#include "bbq/estimate/params.h"
#include "bbq/io/errors.h"
#include "bbq/io/validate.h"
#include "bbq/model/params.h"
#include "bbq/plan/params.h"
#include "bbq/sim/randomize.h"
#include "bbq/sim/release_params.h"
#include "bbq/sim/sensor_params.h"
#include "bbq/sim/sim_params.h"

namespace bbq {

struct Config {
  RobotParams robot;
  BallParams ball;
  CollisionParams collision;
  WorldParams world;
  PlannerParams planner;
  ControlParams control;
  SimParams sim;
  RandomizeParams randomize;  // sim/randomize.h: randomised episodes (off by default)
  AirParams air;              // model/params.h: drag on the ball (off: vacuum)
  SensorParams sensors;       // sim/sensor_params.h: the ball sensors of ball.sensor
  ReleaseParams releases;     // sim/release_params.h: the ball releases of ball.release
  EstimatorParams estimator;  // estimate/params.h: the ball estimator (ball.sensor != perfect)

  template <class V>
  void visit(V& v) {
    v.section("robot", robot);
    v.section("ball", ball);
    v.section("collision", collision);
    v.section("world", world);
    v.section("planner", planner);
    v.section("control", control);
    v.section("sim", sim);
    v.section("randomize", randomize);
    v.section("air", air);
    v.section("sensors", sensors);
    v.section("releases", releases);
    v.section("estimator", estimator);
  }
};

// A config file or value the user must fix (exit code 2, io/errors.h).
class ConfigError : public UsageError {
 public:
  using UsageError::UsageError;
};

// The shipped default file: <source>/config/default.yaml.
std::string DefaultConfigPath();

// Loads `path` on top of the in-class defaults. Throws ConfigError, or IoError if the file
// cannot be read.
Config LoadConfig(const std::string& path);
// Loads YAML text (for tests); `name` is used in error messages.
Config LoadConfigFromString(const std::string& yaml, const std::string& name = "<string>");
// The configuration of every verb: default.yaml; the robot's description
// models/<name>/robot.yaml and its own choices models/<name>/tuning.yaml; then `path` on top if
// non-empty. The robot is `robot` if non-empty (--robot; one of robot.name's words), else the
// robot.name of `path`, else default.yaml's. Throws ConfigError (also for a robot file that
// leaves a robot figure unset) or IoError.
Config LoadConfigOrDefault(const std::string& path, const std::string& robot = "");
// Throws ConfigError naming `file` and the first figure of `robot` that is not given (NaN,
// RobotParams::kUnset; e.g. "robot.bodies.FR_calf.mass"): LoadConfigOrDefault's check of the
// robot file.
void CheckRobotLoaded(RobotParams robot, const std::string& file);
// The folder of the robot `name` (models/<name> of the source tree).
std::string RobotFolder(const std::string& name);
// The MJCF scene the simulation loads: sim.scene, or the robot's models/<robot>/scene.xml if
// that is empty; relative to the source tree unless absolute.
std::string SceneOf(const Config& config);

// The effective configuration as YAML, each number commented with its unit and range, each
// enumerated word with the words allowed.
std::string DumpConfig(const Config& config);

// The declared range of the numeric key `key` (dotted: "sim.latency_ms"); integer for int
// fields. Throws std::logic_error if there is no such numeric key (a bug, not a user error).
NumberRange ConfigRange(const std::string& key);

// Sets the scalar key `key` from the text of a command-line flag, checked exactly as the same
// key in a YAML file (its declared range or words); a refusal names `source` (e.g.
// "bbq sim: --latency-ms"). Throws UsageError, or std::logic_error for a key that does not
// exist or is not a scalar.
void SetConfigValue(Config& config, const std::string& key, const std::string& text,
                    const std::string& source);

}  // namespace bbq
