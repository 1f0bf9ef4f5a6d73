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

}  // namespace
}  // namespace bbq
