// Strict configuration loading: defaults, overrides, and one-line errors naming file and key.
#include <gtest/gtest.h>

#include "bbq/io/cases.h"
#include "bbq/io/config.h"
#include "bbq/io/errors.h"

namespace bbq {
namespace {

std::string ErrorOf(const std::string& yaml) {
  try {
    LoadConfigFromString(yaml, "test.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, ShippedDefaultLoadsAndRoundTrips) {
  const Config c = LoadConfig(DefaultConfigPath());
  const Config again = LoadConfigFromString(DumpConfig(c));
  EXPECT_EQ(DumpConfig(c), DumpConfig(again));
  EXPECT_GT(c.robot.mass, 20.0);
}

TEST(Config, OverridesOnlyWhatIsGiven) {
  const Config c = LoadConfigFromString("planner:\n  knots: 30\n");
  EXPECT_EQ(c.planner.knots, 30);
  EXPECT_EQ(c.planner.t_jump, PlannerParams{}.t_jump);
}

TEST(Config, UnknownKeyNamesFileAndKey) {
  const std::string e = ErrorOf("planner:\n  knotz: 3\n");
  EXPECT_NE(e.find("test.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("planner.knotz"), std::string::npos) << e;
}

TEST(Config, OutOfRangeNamesValueAndRange) {
  const std::string e = ErrorOf("planner:\n  knots: 3\n");
  EXPECT_NE(e.find("planner.knots = 3"), std::string::npos) << e;
  EXPECT_NE(e.find("[5, 200]"), std::string::npos) << e;
}

TEST(Config, WrongTypeIsRejected) {
  EXPECT_NE(ErrorOf("planner:\n  knots: many\n").find("an integer"), std::string::npos);
  EXPECT_NE(ErrorOf("robot:\n  mass: [1, 2]\n").find("robot.mass"), std::string::npos);
  EXPECT_NE(ErrorOf("robot: 3\n").find("robot"), std::string::npos);
  EXPECT_NE(ErrorOf("planner:\n  t_jump: .nan\n").find("planner.t_jump"), std::string::npos);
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
