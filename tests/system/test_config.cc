// Strict configuration loading: defaults, overrides, and one-line errors naming file and key.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "bbq/io/errors.h"
#include "bbq/system/cases.h"
#include "bbq/system/config.h"
#include "config_error.h"

namespace bbq {
namespace {

using testing::ConfigErrorOf;

TEST(Config, ShippedDefaultLoadsAndRoundTrips) {
  const Config c = LoadConfigOrDefault("");
  const Config again = LoadConfigFromString(DumpConfig(c));
  EXPECT_EQ(DumpConfig(c), DumpConfig(again));
  EXPECT_EQ(c.robot.name, "aliengo");
  EXPECT_NEAR(c.robot.mass, 24.937, 1e-9);  // models/aliengo/robot.yaml
  // default.yaml alone names the robot but holds none of its figures; its dump leaves them out.
  const Config bare = LoadConfig(DefaultConfigPath());
  EXPECT_TRUE(std::isnan(bare.robot.mass));
  EXPECT_EQ(DumpConfig(LoadConfigFromString(DumpConfig(bare))), DumpConfig(bare));
  EXPECT_EQ(DumpConfig(bare).find("robot:\n  name: \"aliengo\""), 0u);
}

TEST(Config, TheRobotComesFromTheFlagOrTheScenarioAndIsLoadedBeforeTheScenario) {
  const Config go2 = LoadConfigOrDefault("", "go2");
  EXPECT_EQ(go2.robot.name, "go2");
  EXPECT_NEAR(go2.robot.mass, 16.087, 1e-9);  // models/go2/robot.yaml
  EXPECT_NEAR(go2.robot.thigh_length, 0.213, 1e-12);
  EXPECT_EQ(SceneOf(go2), "models/go2/scene.xml");
  const std::string dir = ::testing::TempDir();
  const std::string scenario = dir + "/robot_scenario.yaml";
  {
    std::ofstream f(scenario);
    f << "robot:\n  name: go2\n  mass: 17\n";  // a scenario may change a figure of its robot
  }
  const Config from_file = LoadConfigOrDefault(scenario);
  EXPECT_EQ(from_file.robot.name, "go2");
  EXPECT_EQ(from_file.robot.mass, 17.0);
  EXPECT_NEAR(from_file.robot.hip_x, 0.1934, 1e-12);
  // --robot wins over the file's robot.name; the file's other keys still apply.
  const Config flag = LoadConfigOrDefault(scenario, "aliengo");
  EXPECT_EQ(flag.robot.name, "aliengo");
  EXPECT_EQ(flag.robot.mass, 17.0);
  EXPECT_NEAR(flag.robot.hip_x, 0.2407, 1e-12);
  // An unknown robot is refused before any file of it is read (no path from the word).
  EXPECT_THROW(LoadConfigOrDefault("", "../aliengo"), UsageError);
  EXPECT_THROW(LoadConfigOrDefault("", "hound"), UsageError);
}

// The loader refuses a robot file that leaves a figure out, the rigid-body tree's too.
TEST(Config, ARobotFileMissingAFigureIsRefused) {
  std::ifstream in(RobotFolder("aliengo") + "/robot.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  EXPECT_NO_THROW(CheckRobotLoaded(LoadConfigFromString(text).robot, "robot.yaml"));
  // Without FR_calf's mass (the first `mass:` after `FR_calf:`).
  const size_t body = text.find("    FR_calf:\n");
  ASSERT_NE(body, std::string::npos);
  const size_t line = text.find("      mass:", body);
  ASSERT_NE(line, std::string::npos);
  std::string cut = text;
  cut.erase(line, text.find('\n', line) + 1 - line);
  try {
    CheckRobotLoaded(LoadConfigFromString(cut).robot, "robot.yaml");
    ADD_FAILURE() << "not refused";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "robot.yaml: robot.bodies.FR_calf.mass is not given (regenerate the file: "
              "models/gen_robot.py aliengo)");
  }
}

TEST(Config, OverridesOnlyWhatIsGiven) {
  const Config c = LoadConfigFromString("planner:\n  knots: 30\n");
  EXPECT_EQ(c.planner.knots, 30);
  EXPECT_EQ(c.planner.t_jump, PlannerParams{}.t_jump);
}

TEST(Config, UnknownKeyNamesFileAndKey) {
  const std::string e = ConfigErrorOf("planner:\n  knotz: 3\n");
  EXPECT_NE(e.find("test.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("planner.knotz"), std::string::npos) << e;
}

TEST(Config, OutOfRangeNamesValueAndRange) {
  const std::string e = ConfigErrorOf("planner:\n  knots: 3\n");
  EXPECT_EQ(e, "test.yaml:2: planner.knots = '3' is invalid; allowed: an integer in [5, 200]");
  const std::string l = ConfigErrorOf("sim:\n  latency_ms: -5\n");
  EXPECT_EQ(l, "test.yaml:2: sim.latency_ms = '-5' is invalid; allowed: [0, 20] ms");
  const std::string a = ConfigErrorOf("control:\n  stand:\n    kp: [40, 100, 2000]\n");
  EXPECT_NE(a.find("test.yaml:3: control.stand.kp[2] = '2000'"), std::string::npos) << a;
  EXPECT_NE(a.find("[0, 1000] N m/rad"), std::string::npos) << a;
}

TEST(Config, NumbersAreCheckedByTheValidationLayer) {
  // Integers written as integers; reals plain decimal and finite; nothing else.
  for (const char* bad : {"20.5", "1e1", "0x14", "20.0", "\"\"", "[20]"})
    EXPECT_NE(ConfigErrorOf(std::string("planner:\n  knots: ") + bad + "\n").find("planner.knots"),
              std::string::npos)
        << bad;
  for (const char* bad : {".inf", "-.inf", ".nan", "0x10", "1e400", "fast"})
    EXPECT_NE(
        ConfigErrorOf(std::string("planner:\n  t_jump: ") + bad + "\n")
            .find("planner.t_jump = '" + std::string(bad) + "' is invalid; allowed: [0, 5] s"),
        std::string::npos)
        << bad << ": " << ConfigErrorOf(std::string("planner:\n  t_jump: ") + bad + "\n");
  EXPECT_EQ(LoadConfigFromString("planner:\n  t_jump: 1e-1\n").planner.t_jump, 0.1);
}

TEST(Config, DuplicateKeyIsRefusedWithTheLineOfTheSecond) {
  const std::string e = ConfigErrorOf("planner:\n  knots: 30\n  t_jump: 0.1\n  knots: 40\n");
  EXPECT_EQ(e, "test.yaml:4: duplicate key 'planner.knots' (first at line 2)");
  const std::string deep = ConfigErrorOf(
      "control:\n  stand:\n    kp: [1, 2, 3]\n    kd: [1, 2, 3]\n    kp: [4, 5, 6]\n");
  EXPECT_NE(deep.find("test.yaml:5: duplicate key 'control.stand.kp' (first at line 3)"),
            std::string::npos)
      << deep;
  // Flow mappings too.
  EXPECT_NE(
      ConfigErrorOf("planner: {knots: 30, knots: 40}\n").find("duplicate key 'planner.knots'"),
      std::string::npos);
  // The same key in two different sections is not a duplicate.
  EXPECT_EQ(ConfigErrorOf("world:\n  friction: 0.5\ncontrol:\n  jump_mpc:\n    friction: 0.5\n"),
            "");
}

TEST(Config, RepeatedSectionIsRefused) {
  const std::string e = ConfigErrorOf("sim:\n  seed: 2\nplanner:\n  knots: 30\nsim:\n  seed: 3\n");
  EXPECT_EQ(e, "test.yaml:5: repeated section 'sim' (first at line 1)");
}

TEST(Config, SecondDocumentIsRefused) {
  const std::string e = ConfigErrorOf("planner:\n  knots: 30\n---\nplanner:\n  knots: 40\n");
  EXPECT_NE(e.find("test.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("a second YAML document"), std::string::npos) << e;
  // One document with explicit markers is fine.
  EXPECT_EQ(ConfigErrorOf("---\nplanner:\n  knots: 30\n...\n"), "");
}

TEST(Config, KeyWithoutValueIsRefused) {
  for (const char* yaml : {"planner:\n  knots:\n", "planner:\n  knots: ~\n",
                           "planner:\n  knots: null\n", "planner:\n  solver:\n"}) {
    const std::string e = ConfigErrorOf(yaml);
    EXPECT_NE(e.find("test.yaml:2: planner."), std::string::npos) << yaml << ": " << e;
    EXPECT_NE(e.find("has no value"), std::string::npos) << yaml << ": " << e;
  }
  EXPECT_NE(ConfigErrorOf("sim:\n").find("test.yaml:1: sim has no value"), std::string::npos);
  EXPECT_NE(ConfigErrorOf("control:\n  stand:\n    kp: [1, ~, 3]\n").find("control.stand.kp[1]"),
            std::string::npos);
  // An empty file (or comments only) changes nothing.
  EXPECT_EQ(DumpConfig(LoadConfigFromString("")), DumpConfig(Config{}));
  EXPECT_EQ(DumpConfig(LoadConfigFromString("# nothing\n")), DumpConfig(Config{}));
}

TEST(Config, EnumeratedKeysListTheAllowedWords) {
  EXPECT_EQ(ConfigErrorOf("planner:\n  solver: foo\n"),
            "test.yaml:2: planner.solver = 'foo' is invalid; allowed: one of: fast, ipopt");
  EXPECT_EQ(ConfigErrorOf("control:\n  phases:\n    planning_latency: measure\n"),
            "test.yaml:3: control.phases.planning_latency = 'measure' is invalid; allowed: one of: "
            "modelled, measured, fixed");
  EXPECT_NE(ConfigErrorOf("planner:\n  solver: [fast]\n").find("one of: fast, ipopt"),
            std::string::npos);
  EXPECT_EQ(LoadConfigFromString("planner:\n  solver: ipopt\n").planner.solver, "ipopt");
  EXPECT_EQ(LoadConfigFromString("control:\n  phases:\n    planning_latency: fixed\n")
                .control.phases.planning_latency,
            "fixed");
  // A free-text key (a path) is not enumerated.
  EXPECT_EQ(LoadConfigFromString("sim:\n  scene: other/scene.xml\n").sim.scene, "other/scene.xml");
}

TEST(Config, DumpShowsTheAllowedWordsOfEnumeratedKeys) {
  const std::string dump = DumpConfig(LoadConfigOrDefault(""));
  EXPECT_NE(dump.find("  solver: \"fast\"                            # one of: fast, ipopt\n"),
            std::string::npos)
      << dump;
  EXPECT_NE(
      dump.find("planning_latency: \"modelled\"            # one of: modelled, measured, fixed\n"),
      std::string::npos)
      << dump;
  EXPECT_NE(dump.find("scene: \"\"\n"), std::string::npos);  // free text: no list
  // The shipped file carries the same comments as the dump for these keys.
  std::ifstream f(DefaultConfigPath());
  std::stringstream shipped;
  shipped << f.rdbuf();
  EXPECT_NE(
      shipped.str().find("  solver: \"fast\"                            # one of: fast, ipopt\n"),
      std::string::npos);
  EXPECT_NE(shipped.str().find(
                "planning_latency: \"modelled\"            # one of: modelled, measured, fixed\n"),
            std::string::npos);
}

TEST(Config, DumpQuotesFreeTextSoItLoadsBack) {
  Config c;
  c.sim.scene = "a \"quoted\" \\ path.xml";
  EXPECT_EQ(LoadConfigFromString(DumpConfig(c)).sim.scene, c.sim.scene);
}

TEST(Config, FlagsSetConfigKeysWithTheKeysOwnRange) {
  Config c;
  SetConfigValue(c, "sim.latency_ms", "5", "bbq sim: --latency-ms");
  EXPECT_EQ(c.sim.latency_ms, 5.0);
  SetConfigValue(c, "sim.seed", "42", "bbq sim: --seed");
  EXPECT_EQ(c.sim.seed, 42);
  SetConfigValue(c, "planner.solver", "ipopt", "bbq plan: --solver");
  EXPECT_EQ(c.planner.solver, "ipopt");
  auto refusal = [&](const char* key, const char* text, const char* source) {
    try {
      SetConfigValue(c, key, text, source);
    } catch (const UsageError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(refusal("sim.latency_ms", "-5", "bbq sim: --latency-ms"),
            "bbq sim: --latency-ms '-5' is invalid; allowed: [0, 20] ms");
  EXPECT_EQ(refusal("sim.latency_ms", "nan", "bbq sim: --latency-ms"),
            "bbq sim: --latency-ms 'nan' is invalid; allowed: [0, 20] ms");
  EXPECT_EQ(refusal("sim.latency_ms", "", "bbq sim: --latency-ms"),
            "bbq sim: --latency-ms '' is invalid; allowed: [0, 20] ms");
  EXPECT_EQ(refusal("sim.duration", "-1", "bbq sim: --duration"),
            "bbq sim: --duration '-1' is invalid; allowed: [0.01, 600] s");
  EXPECT_EQ(refusal("sim.seed", "1e20", "bbq sim: --seed"),
            "bbq sim: --seed '1e20' is invalid; allowed: an integer in [0, 1000000000]");
  EXPECT_EQ(refusal("planner.solver", "foo", "bbq plan: --solver"),
            "bbq plan: --solver 'foo' is invalid; allowed: one of: fast, ipopt");
  EXPECT_EQ(c.sim.latency_ms, 5.0);  // a refused value changes nothing
  EXPECT_EQ(c.planner.solver, "ipopt");
  EXPECT_THROW(SetConfigValue(c, "sim.no_such_key", "1", "x"), std::logic_error);
  EXPECT_THROW(SetConfigValue(c, "control.stand.kp", "1", "x"), std::logic_error);  // a list
}

TEST(Config, RangesComeFromTheDeclarations) {
  const NumberRange latency = ConfigRange("sim.latency_ms");
  EXPECT_EQ(latency.lo, 0.0);
  EXPECT_EQ(latency.hi, 20.0);
  EXPECT_EQ(latency.unit, "ms");
  EXPECT_FALSE(latency.integer);
  const NumberRange seed = ConfigRange("sim.seed");
  EXPECT_TRUE(seed.integer);
  EXPECT_EQ(seed.hi, 1e9);
  EXPECT_EQ(ConfigRange("control.jump_mpc.horizon").Describe(), "an integer in [1, 16] knots");
  EXPECT_THROW(ConfigRange("planner.solver"), std::logic_error);
}

TEST(Config, UnreadableFileIsAnIoErrorAndBadFileAUsageError) {
  EXPECT_THROW(LoadConfig("/nonexistent/bbq.yaml"), IoError);
  EXPECT_THROW(LoadConfig(BBQ_SOURCE_DIR), IoError);                    // a directory
  EXPECT_THROW(LoadConfigFromString("planner: [1, 2\n"), ConfigError);  // YAML syntax
  EXPECT_THROW(LoadConfigFromString("planner:\n  knots: 3\n"), UsageError);
}

TEST(Config, WrongTypeIsRejected) {
  EXPECT_NE(ConfigErrorOf("planner:\n  knots: many\n").find("an integer"), std::string::npos);
  EXPECT_NE(ConfigErrorOf("robot:\n  mass: [1, 2]\n").find("robot.mass"), std::string::npos);
  EXPECT_NE(ConfigErrorOf("robot: 3\n").find("robot"), std::string::npos);
  EXPECT_NE(ConfigErrorOf("planner:\n  t_jump: .nan\n").find("planner.t_jump"), std::string::npos);
}

TEST(Cases, BrokenRowsAreReportedByLineAndTheRestRead) {
  const std::string text =
      "ball_x,ball_z,ball_vx,ball_vz,target_x,target_z,id\n"
      "0,1.56,,,1.0,,a\n"
      "0,abc,0,0,1.0,0,b\n"
      "0.25,1.56,0,0,1.5\n"
      "0.4,1.56,0,0,2.0,0,c\n";
  const CaseFile f = ParseCases(text, "cases.csv");
  ASSERT_EQ(f.cases.size(), 2u);
  EXPECT_EQ(f.cases[0].id, "a");
  EXPECT_EQ(f.cases[0].request.ball_vz, 0.0);
  EXPECT_EQ(f.cases[1].request.target_x, 2.0);
  ASSERT_EQ(f.errors.size(), 2u);
  EXPECT_EQ(f.errors[0].line, 3);
  EXPECT_NE(f.errors[0].message.find("ball_z"), std::string::npos);
  EXPECT_EQ(f.errors[1].line, 4);
}

TEST(Cases, HeaderMustNameTheRequiredColumns) {
  EXPECT_THROW(ParseCases("ball_x,target_x\n0,1\n", "c.csv"), UsageError);
  EXPECT_THROW(ParseCases("ball_x,ball_z,target_x,colour\n0,1,1,red\n", "c.csv"), UsageError);
}

}  // namespace
}  // namespace bbq
