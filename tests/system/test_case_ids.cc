// Case ids name a batch's case folders (system/cases.h): a bad or repeated id is a per-row error.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "bbq/system/cases.h"

namespace bbq {
namespace {

TEST(CaseIds, TheAllowedSet) {
  for (const std::string& ok :
       std::vector<std::string>{"a", "x0.00_t0.50_lat0", "A-b_c.9", std::string(64, 'k')})
    EXPECT_EQ(CaseIdProblem(ok), "") << ok;
  for (const std::string& bad :
       std::vector<std::string>{"", "../x", ".", "..", ".hidden", "a/b", "a\\b", "$(x)", "a b",
                                "`x`", "a;b", "x'y", "batch.csv", "Batch.CSV", "summary.json",
                                std::string(65, 'k'), std::string("a\nb"), std::string("\xc3\xa9")})
    EXPECT_NE(CaseIdProblem(bad), "") << bad;
}

TEST(CaseIds, BadAndRepeatedIdsAreRowErrorsAndTheRestIsRead) {
  const std::string text =
      "id,ball_x,ball_z,target_x\n"
      "good,0,1.56,1\n"         // 2
      "../x,0,1.56,1\n"         // 3
      ".,0,1.56,1\n"            // 4
      "batch.csv,0,1.56,1\n"    // 5
      "GOOD,0,1.56,1\n"         // 6: repeats line 2 (ignoring case)
      "a/b,0,1.56,1\n"          // 7
      + std::string(65, 'k') +  //
      ",0,1.56,1\n"             // 8
      "$(x),0,1.56,1\n"         // 9
      ",0,1.56,1\n"             // 10: no id: the line number
      "10,0,1.56,1\n"           // 11: repeats line 10's id
      "other,0,1.56,1\n";       // 12
  const CaseFile f = ParseCases(text, "cases.csv");
  ASSERT_EQ(f.cases.size(), 3u);
  EXPECT_EQ(f.cases[0].id, "good");
  EXPECT_EQ(f.cases[1].id, "10");
  EXPECT_EQ(f.cases[2].id, "other");
  ASSERT_EQ(f.errors.size(), 8u);
  const int lines[] = {3, 4, 5, 6, 7, 8, 9, 11};
  for (size_t i = 0; i < 8; ++i) {
    EXPECT_EQ(f.errors[i].line, lines[i]);
    EXPECT_NE(f.errors[i].message.find("id"), std::string::npos) << f.errors[i].message;
  }
  EXPECT_EQ(f.errors[0].id, "../x");
  EXPECT_NE(f.errors[3].message.find("line 2"), std::string::npos) << f.errors[3].message;
  EXPECT_NE(f.errors[7].message.find("line 10"), std::string::npos) << f.errors[7].message;
}

}  // namespace
}  // namespace bbq
