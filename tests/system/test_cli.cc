// The command line's exit codes (README "Exit codes") and `bbq --version`, through the built
// binary started with an argument vector (tests/bbq_cli.h).
#include <gtest/gtest.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>

#include "../bbq_cli.h"
#include "bbq/io/errors.h"
#include "bbq/io/text_file.h"
#include "bbq/system/batch_results.h"

namespace bbq {
namespace {

namespace fs = std::filesystem;
using testing::FreshDir;
using testing::Names;
using testing::ReadAll;
using testing::RunBbq;

TEST(Cli, VersionPrintsTheVersionAndTheCommit) {
  const fs::path scratch = FreshDir("bbq_test_cli_version");
  const auto r = RunBbq({"--version"}, scratch);
  EXPECT_EQ(r.status, kExitOk);
  EXPECT_EQ(r.out, std::string("bbq ") + BBQ_VERSION + " (" + BBQ_GIT_COMMIT + ")\n");
  const std::string commit = BBQ_GIT_COMMIT;
  EXPECT_TRUE(std::regex_match(commit, std::regex("[0-9a-f]{4,40}|unknown"))) << commit;
  // Built from a git checkout, the commit is known.
  if (fs::exists(fs::path(BBQ_SOURCE_DIR) / ".git")) {
    EXPECT_NE(commit, "unknown");
  }
  EXPECT_EQ(RunBbq({"--help"}, scratch).status, kExitOk);
}

TEST(Cli, PlanExitsZeroWhenSolvedAndOneWhenNot) {
  const fs::path scratch = FreshDir("bbq_test_cli_plan");
  const auto ok = RunBbq({"plan", "--ball", "0,1.56", "--target", "1.0", "--quiet"}, scratch);
  EXPECT_EQ(ok.status, kExitOk) << ok.err;
  EXPECT_NE(ok.out.find("\"solved\""), std::string::npos);
  // 10 m is beyond any jump of the robot: the plan is not solved, the run is not an error.
  const auto far = RunBbq({"plan", "--ball", "0,1.56", "--target", "10", "--quiet"}, scratch);
  EXPECT_EQ(far.status, kExitFailed) << far.err;
  EXPECT_EQ(far.out.find("\"status\": \"solved\""), std::string::npos) << far.out;
}

TEST(Cli, UsageErrorsExitTwo) {
  const fs::path scratch = FreshDir("bbq_test_cli_usage");
  EXPECT_EQ(RunBbq({"plan", "--no-such-flag"}, scratch).status, kExitUsage);
  EXPECT_EQ(RunBbq({"no-such-verb"}, scratch).status, kExitUsage);
  EXPECT_EQ(RunBbq({}, scratch).status, kExitUsage);
  EXPECT_EQ(RunBbq({"sim", "--target", "1"}, scratch).status, kExitUsage);  // no --ball
  const auto bad = RunBbq({"plan", "--ball", "zero,1.56", "--target", "1"}, scratch);
  EXPECT_EQ(bad.status, kExitUsage);
  EXPECT_NE(bad.err.find("--ball"), std::string::npos) << bad.err;
  const auto missing = RunBbq({"plan", "--ball", "0,1.56", "--target", "1", "--config",
                               (scratch / "missing.yaml").string()},
                              scratch);
  EXPECT_EQ(missing.status, kExitIo) << missing.err;  // a file that cannot be read
}

TEST(Cli, UnwritableOutputsExitThreeAndInputsAreNeverOverwritten) {
  const fs::path dir = FreshDir("bbq_test_cli_out");
  const fs::path scratch = FreshDir("bbq_test_cli_out_scratch");
  const fs::path cases = dir / "cases.csv";
  const std::string text = "id,ball_x,ball_z,target_x\nshow,0,1.56,1.0\n";
  { std::ofstream(cases) << text; }
  auto plan_to = [&](const std::string& out) {
    return RunBbq({"plan", "--cases", cases.string(), "--out", out}, scratch);
  };
  const auto full = plan_to("/dev/full");
  EXPECT_EQ(full.status, kExitIo) << full.err;
  EXPECT_NE(full.err.find("/dev/full"), std::string::npos) << full.err;
  EXPECT_NE(full.err.find(std::strerror(ENOSPC)), std::string::npos) << full.err;
  EXPECT_EQ(full.err.find("results in"), std::string::npos) << full.err;  // no "wrote"
  fs::create_directories(dir / "taken.jsonl");
  const auto folder = plan_to((dir / "taken.jsonl").string());
  EXPECT_EQ(folder.status, kExitIo) << folder.err;
  EXPECT_NE(folder.err.find("taken.jsonl"), std::string::npos) << folder.err;
  const auto under_file = plan_to((cases / "r.jsonl").string());
  EXPECT_EQ(under_file.status, kExitIo) << under_file.err;
  // The output is the cases file itself: refused, the input unchanged.
  const auto same = plan_to(cases.string());
  EXPECT_EQ(same.status, kExitUsage) << same.err;
  EXPECT_EQ(ReadAll(cases), text);
  // A good run writes the results and nothing else.
  const auto good = plan_to((dir / "r.jsonl").string());
  EXPECT_EQ(good.status, kExitOk) << good.err;
  EXPECT_NE(ReadAll(dir / "r.jsonl").find("\"id\":\"show\""), std::string::npos);
  EXPECT_EQ(Names(dir), (std::set<std::string>{"cases.csv", "r.jsonl", "taken.jsonl"}));
}

// bbq compare: the fractions within 5 and 10 cm are of ALL cases (a case that did not land is
// not within), the quantiles over the landed ones; labels are checked (they enter a script).
TEST(Cli, CompareCountsEveryCaseAndRefusesUnsafeLabels) {
  const fs::path dir = FreshDir("bbq_test_cli_compare");
  const fs::path scratch = FreshDir("bbq_test_cli_compare_scratch");
  auto write_batch = [&](const std::string& name, const std::vector<double>& errors) {
    std::vector<ResultRow> rows;
    for (size_t i = 0; i < errors.size(); ++i) {
      ResultRow r{{"id", "c" + std::to_string(i)},
                  {"line", std::to_string(i + 2)},
                  {"target_x", "1"},
                  {"failure_cause", "none"},
                  {"upright_at_end", i == 0 ? "0" : "1"}};
      if (errors[i] >= 0) {
        r["landing_error_m"] = std::to_string(errors[i]);
        r["landing_x"] = std::to_string(1.0 + errors[i]);
        r["landing_y"] = "0";
      } else {
        r["failure_cause"] = "missed_hit";
      }
      rows.push_back(r);
    }
    fs::create_directories(dir / name);
    std::ofstream(dir / name / "results.csv") << ResultsCsv(rows);
  };
  write_batch("a", {0.01, 0.02, 0.04, 0.06, 0.2});  // 3 of 5 within 5 cm, 4 within 10
  write_batch("b", {0.01, -1.0, 0.03, 0.08});       // one missed: 2 of 4 within 5, 3 within 10
  const fs::path out = dir / "cmp";
  const auto r = RunBbq({"compare", "--out", out.string(), "replan on=" + (dir / "a").string(),
                         "replan off=" + (dir / "b").string()},
                        scratch);
  ASSERT_EQ(r.status, kExitOk) << r.err;
  const nlohmann::json j = nlohmann::json::parse(ReadAll(out / "compare.json"));
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0]["label"], "replan on");
  EXPECT_DOUBLE_EQ(j[0]["within_5cm"].get<double>(), 0.6);
  EXPECT_DOUBLE_EQ(j[0]["within_10cm"].get<double>(), 0.8);
  EXPECT_NEAR(j[0]["landing_error_m"]["median"].get<double>(), 0.04, 1e-12);
  EXPECT_EQ(j[0]["upright"], 4);
  EXPECT_EQ(j[1]["cases"], 4);
  EXPECT_EQ(j[1]["landed"], 3);
  EXPECT_DOUBLE_EQ(j[1]["within_5cm"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(j[1]["within_10cm"].get<double>(), 0.75);
  EXPECT_EQ(j[1]["failure_causes"]["missed_hit"], 1);
  EXPECT_GT(fs::file_size(out / "landings.png"), 1000u);
  EXPECT_GT(fs::file_size(out / "landing_errors.png"), 1000u);
  for (const std::string& bad :
       std::vector<std::string>{"x'; system(\"ls\")", "=" + (dir / "a").string(), "nolabel"}) {
    const auto refused = RunBbq({"compare", "--out", out.string(), bad}, scratch);
    EXPECT_EQ(refused.status, kExitUsage) << bad << ": " << refused.err;
  }
}

}  // namespace
}  // namespace bbq
