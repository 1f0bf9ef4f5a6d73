// Generated case sets (system/case_sets.h): the paper grid, the random draw, and their CSV text
// read back by the case-file reader.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <tuple>

#include "bbq/system/case_sets.h"

namespace bbq {
namespace {

bool InBox(const JumpRequest& r) {
  return r.ball_x >= 0 && r.ball_x <= 0.5 && r.ball_z >= 1.5 && r.ball_z <= 2.0 &&
         r.target_x >= 0.5 && r.target_x <= 1.5 && r.target_z >= 0 && r.target_z <= 0.5 &&
         r.ball_vx == 0 && r.ball_vz == 0;
}

TEST(CaseSets, PaperGridCoversTheBoxOnceAsASnake) {
  const auto g = PaperGrid(10);
  ASSERT_EQ(g.size(), 10000u);
  std::set<std::tuple<long, long, long, long>> seen;
  for (size_t i = 0; i < g.size(); ++i) {
    EXPECT_TRUE(InBox(g[i])) << i;
    seen.insert({std::lround(g[i].ball_x * 18), std::lround(g[i].ball_z * 18),
                 std::lround(g[i].target_x * 18), std::lround(g[i].target_z * 18)});
    if (i == 0) continue;
    // One grid step: exactly one coordinate changes, by one step (1/18 m or 1/9 m).
    int changed = 0;
    changed += std::abs(g[i].ball_x - g[i - 1].ball_x) > 1e-12;
    changed += std::abs(g[i].ball_z - g[i - 1].ball_z) > 1e-12;
    changed += std::abs(g[i].target_x - g[i - 1].target_x) > 1e-12;
    changed += std::abs(g[i].target_z - g[i - 1].target_z) > 1e-12;
    EXPECT_EQ(changed, 1) << i;
  }
  EXPECT_EQ(seen.size(), 10000u);
  EXPECT_EQ(PaperGrid(1).size(), 1u);
  EXPECT_THROW(PaperGrid(0), std::invalid_argument);
}

TEST(CaseSets, RandomDrawIsDeterministicInsideTheBoxAndSpread) {
  const auto a = RandomInPaperBox(2000, 7), b = RandomInPaperBox(2000, 7),
             c = RandomInPaperBox(2000, 8);
  ASSERT_EQ(a.size(), 2000u);
  double mean_tx = 0, min_bz = 9, max_bz = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(InBox(a[i])) << i;
    EXPECT_EQ(a[i].ball_x, b[i].ball_x);
    EXPECT_EQ(a[i].target_z, b[i].target_z);
    mean_tx += a[i].target_x / a.size();
    min_bz = std::min(min_bz, a[i].ball_z);
    max_bz = std::max(max_bz, a[i].ball_z);
  }
  EXPECT_NE(a[0].ball_x, c[0].ball_x);
  EXPECT_NEAR(mean_tx, 1.0, 0.03);  // uniform on [0.5, 1.5]: sd of the mean 0.0065
  EXPECT_LT(min_bz, 1.51);
  EXPECT_GT(max_bz, 1.99);
}

TEST(CaseSets, FormattedCasesReadBackExactly) {
  const auto requests = RandomInPaperBox(25, 3);
  const auto cases = MakeCases(requests, "r", 8.0, 41);
  EXPECT_EQ(cases.front().id, "r00");
  EXPECT_EQ(cases.back().id, "r24");
  const CaseFile f = ParseCases(FormatCases(cases, {"made by a test", "second line"}), "mem");
  ASSERT_TRUE(f.errors.empty()) << f.errors[0].message;
  ASSERT_EQ(f.cases.size(), cases.size());
  for (size_t i = 0; i < cases.size(); ++i) {
    EXPECT_EQ(f.cases[i].id, cases[i].id);
    EXPECT_EQ(f.cases[i].request.ball_x, requests[i].ball_x);  // bit-exact
    EXPECT_EQ(f.cases[i].request.ball_z, requests[i].ball_z);
    EXPECT_EQ(f.cases[i].request.target_x, requests[i].target_x);
    EXPECT_EQ(f.cases[i].request.target_z, requests[i].target_z);
    EXPECT_EQ(f.cases[i].latency_ms, 8.0);
    EXPECT_EQ(f.cases[i].seed, 41 + static_cast<int>(i));
  }
  // Without latency and seed columns the reader leaves them unset.
  const CaseFile g = ParseCases(FormatCases(MakeCases(requests, "x", -1, -1), {}), "mem");
  ASSERT_EQ(g.cases.size(), 25u);
  EXPECT_LT(g.cases[0].latency_ms, 0);
  EXPECT_LT(g.cases[0].seed, 0);
}

}  // namespace
}  // namespace bbq
