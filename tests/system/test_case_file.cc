// The case CSV (system/cases.h): numbers through the validation layer with line and column,
// per-row overrides in the config's ranges, BOM and CRLF, header errors, the shipped files.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "bbq/io/errors.h"
#include "bbq/system/cases.h"

namespace bbq {
namespace {

std::string HeaderError(const std::string& text) {
  try {
    ParseCases(text, "cases.csv");
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

TEST(CaseFile, ByteOrderMarkAndCrlfAreAccepted) {
  const std::string text =
      "\xEF\xBB\xBF"
      "ball_x,ball_z,target_x,id,seed\r\n"
      "0,1.56,1.0,a,3\r\n"
      "\r\n"
      "# a comment\r\n"
      "0.25,1.6,1.5,b,\r\n";
  const CaseFile f = ParseCases(text, "cases.csv");
  EXPECT_TRUE(f.errors.empty()) << f.errors[0].message;
  ASSERT_EQ(f.cases.size(), 2u);
  EXPECT_EQ(f.cases[0].id, "a");  // not "a\r"
  EXPECT_EQ(f.cases[0].seed, 3);
  EXPECT_EQ(f.cases[0].request.ball_z, 1.56);
  EXPECT_EQ(f.cases[1].id, "b");
  EXPECT_EQ(f.cases[1].seed, -1);  // empty: not given
  EXPECT_EQ(f.cases[1].line, 5);
}

TEST(CaseFile, DuplicatedHeaderColumnIsOneErrorAboutTheHeader) {
  const std::string e = HeaderError("ball_x,ball_z,target_x,ball_z\n0,1.5,1,1.5\n0,1.5,1,1.5\n");
  EXPECT_EQ(e.find("cases.csv:1: header column 4: 'ball_z' repeats column 2"), 0u) << e;
  // Also after a BOM and comments: the line is the header's.
  const std::string b =
      HeaderError("\xEF\xBB\xBF# c\nball_x,ball_z,target_x,seed,seed\n0,1,1,1,1\n");
  EXPECT_EQ(b.find("cases.csv:2: header column 5: 'seed' repeats column 4"), 0u) << b;
}

TEST(CaseFile, EmptyOrUnknownHeaderCellIsAnErrorAboutTheHeader) {
  EXPECT_EQ(HeaderError("ball_x,,ball_z,target_x\n0,,1,1\n")
                .find("cases.csv:1: header column 2 is "
                      "empty"),
            0u);
  EXPECT_EQ(HeaderError("ball_x,ball_z,target_x,\n0,1,1,\n").find("cases.csv:1: header column 4"),
            0u);
  EXPECT_NE(HeaderError("ball_x,ball_z,target_x,colour\n").find("unknown column 'colour'"),
            std::string::npos);
  EXPECT_NE(HeaderError("ball_x,ball_z\n").find("header lacks column 'target_x'"),
            std::string::npos);
  EXPECT_NE(HeaderError("").find("no header row"), std::string::npos);
}

TEST(CaseFile, OverridesAreCheckedAtParseTimeInTheConfigsRanges) {
  const std::string text =
      "ball_x,ball_z,target_x,latency_ms,seed,id\n"
      "0,1.56,1.0,5,7,ok\n"               // line 2
      "0,1.56,1.0,25,7,late\n"            // 3: latency above 20 ms
      "0,1.56,1.0,-1,7,early\n"           // 4: negative latency
      "0,1.56,1.0,nan,7,nan\n"            // 5
      "0,1.56,1.0,5,1e20,big\n"           // 6: seed not an integer
      "0,1.56,1.0,5,3.5,half\n"           // 7
      "0,1.56,1.0,5,-1,neg\n"             // 8
      "0,1.56,1.0,5,1000000001,over\n"    // 9
      "0,1.56,1.0,20,1000000000,edge\n";  // 10: both at their upper ends
  const CaseFile f = ParseCases(text, "cases.csv");
  ASSERT_EQ(f.cases.size(), 2u);
  EXPECT_EQ(f.cases[0].latency_ms, 5.0);
  EXPECT_EQ(f.cases[0].seed, 7);
  EXPECT_EQ(f.cases[1].latency_ms, 20.0);
  EXPECT_EQ(f.cases[1].seed, 1000000000);
  ASSERT_EQ(f.errors.size(), 7u);
  EXPECT_EQ(f.errors[0].line, 3);
  EXPECT_EQ(f.errors[0].message, "column 4 (latency_ms) = '25' is invalid; allowed: [0, 20] ms");
  EXPECT_EQ(f.errors[1].message, "column 4 (latency_ms) = '-1' is invalid; allowed: [0, 20] ms");
  EXPECT_EQ(f.errors[2].message, "column 4 (latency_ms) = 'nan' is invalid; allowed: [0, 20] ms");
  EXPECT_EQ(f.errors[3].line, 6);
  EXPECT_EQ(f.errors[3].message,
            "column 5 (seed) = '1e20' is invalid; allowed: an integer in [0, 1000000000]");
  for (int i = 4; i < 7; ++i) {
    EXPECT_EQ(f.errors[i].line, i + 3);
    EXPECT_NE(f.errors[i].message.find("column 5 (seed)"), std::string::npos)
        << f.errors[i].message;
  }
}

TEST(CaseFile, RequestNumbersMustBeFiniteDecimals) {
  const std::string text =
      "ball_x,ball_z,ball_vx,target_x\n"
      "0,inf,0,1\n"
      "0,1.5,0x1,1\n"
      "0,1.5,,1e400\n"
      "0,1.5,-2.5,1\n";
  const CaseFile f = ParseCases(text, "cases.csv");
  ASSERT_EQ(f.cases.size(), 1u);
  EXPECT_EQ(f.cases[0].request.ball_vx, -2.5);
  ASSERT_EQ(f.errors.size(), 3u);
  EXPECT_EQ(f.errors[0].message,
            "column 2 (ball_z) = 'inf' is invalid; allowed: a finite number (m)");
  EXPECT_EQ(f.errors[1].message,
            "column 3 (ball_vx) = '0x1' is invalid; allowed: a finite number (m/s)");
  EXPECT_NE(f.errors[2].message.find("column 4 (target_x) = '1e400'"), std::string::npos);
}

TEST(CaseFile, UnreadableFileIsAnIoError) {
  EXPECT_THROW(ReadCases("/nonexistent/cases.csv"), IoError);
  EXPECT_THROW(ReadCases(BBQ_SOURCE_DIR), IoError);  // a directory
}

TEST(CaseFile, EveryShippedCaseFileParsesWithoutErrors) {
  int files = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(BBQ_SOURCE_DIR) + "/config/cases")) {
    if (entry.path().extension() != ".csv") continue;
    ++files;
    const CaseFile f = ReadCases(entry.path().string());
    EXPECT_FALSE(f.cases.empty()) << entry.path();
    for (const CaseError& e : f.errors)
      ADD_FAILURE() << entry.path() << ":" << e.line << ": " << e.message;
  }
  EXPECT_GE(files, 3);
}

TEST(CaseFile, LateralColumnsAreOptionalZeroByDefaultAndChecked) {
  const CaseFile f = ParseCases(
      "ball_x,ball_z,target_x,ball_y,ball_vy,target_y\n"
      "0,1.56,1.0,0.03,-0.01,0.05\n"
      "0,1.56,1.0,,,\n",
      "cases.csv");
  ASSERT_TRUE(f.errors.empty()) << f.errors[0].message;
  ASSERT_EQ(f.cases.size(), 2u);
  EXPECT_EQ(f.cases[0].request.ball_y, 0.03);
  EXPECT_EQ(f.cases[0].request.ball_vy, -0.01);
  EXPECT_EQ(f.cases[0].request.target_y, 0.05);
  EXPECT_EQ(f.cases[1].request.ball_y, 0.0);  // empty: in the sagittal plane
  EXPECT_EQ(f.cases[1].request.target_y, 0.0);
  const CaseFile planar = ParseCases("ball_x,ball_z,target_x\n0,1.56,1\n", "cases.csv");
  ASSERT_EQ(planar.cases.size(), 1u);
  EXPECT_EQ(planar.cases[0].request.ball_vy, 0.0);
  // A bad lateral cell is a row error naming its column.
  const CaseFile bad = ParseCases("ball_x,ball_z,target_x,target_y\n0,1.56,1,nan\n", "cases.csv");
  ASSERT_EQ(bad.errors.size(), 1u);
  EXPECT_NE(bad.errors[0].message.find("column 4 (target_y) = 'nan' is invalid"), std::string::npos)
      << bad.errors[0].message;
}

}  // namespace
}  // namespace bbq
