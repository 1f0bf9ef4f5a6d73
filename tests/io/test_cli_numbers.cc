// The command line refuses every bad number or word it is given, with one line naming the
// flag, the value and the allowed range, before any work starts; nothing falls back to a
// default. Runs the built `bbq` (argument vector, no shell) and reads its stderr.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace bbq {
namespace {

namespace fs = std::filesystem;

struct Result {
  int exit_code = -1;
  std::string out, err;
};

std::string Slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

fs::path Scratch() {
  const fs::path dir =
      fs::temp_directory_path() / ("bbq_test_cli_numbers_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

// Removes this process's scratch folder when the tests end.
struct ScratchCleanup {
  ~ScratchCleanup() {
    std::error_code ec;
    fs::remove_all(Scratch(), ec);
  }
} scratch_cleanup;

// Runs `bbq args...` with stdout and stderr to files; waits for it.
Result RunBbq(const std::vector<std::string>& args) {
  const std::string bin = std::string(BBQ_BIN_DIR) + "/bbq";
  EXPECT_TRUE(fs::exists(bin)) << bin << " is not built";
  const fs::path dir = Scratch();
  const std::string out = (dir / "stdout").string(), err = (dir / "stderr").string();
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> argv_s = {bin};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  Result r;
  if (posix_spawn(&pid, bin.c_str(), &actions, nullptr, argv.data(), environ) == 0) {
    int status = 0;
    waitpid(pid, &status, 0);
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  posix_spawn_file_actions_destroy(&actions);
  r.out = Slurp(out);
  r.err = Slurp(err);
  return r;
}

// `bbq args...` is refused: non-zero exit and stderr holds `message`, on one line.
void ExpectRefused(const std::vector<std::string>& args, const std::string& message) {
  std::string cmd;
  for (const auto& a : args) cmd += " '" + a + "'";
  const Result r = RunBbq(args);
  EXPECT_NE(r.exit_code, 0) << "bbq" << cmd;
  EXPECT_NE(r.err.find(message), std::string::npos)
      << "bbq" << cmd << "\nexpected: " << message << "\nstderr: " << r.err;
  EXPECT_EQ(r.err.find("terminate"), std::string::npos) << r.err;
}

TEST(CliNumbers, SimRefusesBadLatencySeedAndDuration) {
  const std::vector<std::string> base = {
      "sim", "--ball", "0,1.56", "--target", "1", "--out", (Scratch() / "sim").string()};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  ExpectRefused(with({"--latency-ms", "-5"}),
                "bbq sim: --latency-ms '-5' is invalid; allowed: [0, 20] ms");
  ExpectRefused(with({"--latency-ms", "nan"}),
                "bbq sim: --latency-ms 'nan' is invalid; allowed: [0, 20] ms");
  ExpectRefused(with({"--latency-ms", ""}),
                "bbq sim: --latency-ms '' is invalid; allowed: [0, 20] ms");
  ExpectRefused(with({"--latency-ms=21"}),
                "bbq sim: --latency-ms '21' is invalid; allowed: [0, 20] ms");
  ExpectRefused(with({"--duration", "-1"}),
                "bbq sim: --duration '-1' is invalid; allowed: [0.01, 600] s");
  ExpectRefused(with({"--seed", "1e20"}),
                "bbq sim: --seed '1e20' is invalid; allowed: an integer in [0, 1000000000]");
  ExpectRefused(with({"--seed", "3.5"}),
                "bbq sim: --seed '3.5' is invalid; allowed: an integer in [0, 1000000000]");
  // Nothing was simulated.
  EXPECT_FALSE(fs::exists(Scratch() / "sim" / "log.csv"));
}

TEST(CliNumbers, BallAndTargetListsGoThroughTheLayer) {
  ExpectRefused({"plan", "--ball", "0,abc", "--target", "1"},
                "bbq plan: --ball: Z = 'abc' is invalid; allowed: a finite number (m)");
  ExpectRefused({"plan", "--ball", "0,1.56,nan,0", "--target", "1"},
                "bbq plan: --ball: VX = 'nan' is invalid; allowed: a finite number (m/s)");
  ExpectRefused({"plan", "--ball", "0,1.56,", "--target", "1"},
                "bbq plan: --ball '0,1.56,' is invalid; allowed: X,Z or X,Z,VX,VZ (m, m/s)");
  ExpectRefused({"plan", "--ball", "0,1.56", "--target", "1,0,0,0"},
                "bbq plan: --target '1,0,0,0' is invalid; allowed: X, X,Z or X,Z,Y (m)");
  ExpectRefused({"plan", "--ball", "0,1.56", "--target", "1,0,inf"},
                "bbq plan: --target: Y = 'inf' is invalid; allowed: a finite number (m)");
  ExpectRefused({"plan", "--ball", "0,1.56", "--ball-y", "0.01,0,0", "--target", "1"},
                "bbq plan: --ball-y '0.01,0,0' is invalid; allowed: Y or Y,VY (m, m/s)");
  ExpectRefused({"plan", "--ball", "0,1.56", "--ball-y", "0.01,x", "--target", "1"},
                "bbq plan: --ball-y: VY = 'x' is invalid; allowed: a finite number (m/s)");
  // A ball beyond the trunk top: planned as infeasible with the reason (exit 1).
  const Result side = RunBbq({"plan", "--ball", "0,1.56", "--ball-y", "-0.4", "--target", "1"});
  EXPECT_EQ(side.exit_code, 1) << side.err;
  EXPECT_NE(side.out.find("the ball is 40.0 cm to the side; the trunk top reaches 24.1 cm"),
            std::string::npos)
      << side.out;
  ExpectRefused(
      {"sim", "--ball", "1e400,1.56", "--target", "1", "--out", (Scratch() / "sim2").string()},
      "bbq sim: --ball: X = '1e400' is invalid; allowed: a finite number (m)");
}

TEST(CliNumbers, PlanSolverFlagIsCheckedAndTheConfigsValueNamesTheConfig) {
  ExpectRefused({"plan", "--ball", "0,1.56", "--target", "1", "--solver", "foo"},
                "bbq plan: --solver 'foo' is invalid; allowed: one of: fast, ipopt");
  const fs::path yaml = Scratch() / "solver.yaml";
  std::ofstream(yaml) << "planner:\n  solver: foo\n";
  const Result r = RunBbq({"plan", "--ball", "0,1.56", "--target", "1", "--config", yaml.string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find(yaml.string() + ":2: planner.solver = 'foo' is invalid; allowed: one of: "
                                       "fast, ipopt"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("--solver"), std::string::npos) << r.err;  // the user passed no flag
}

TEST(CliNumbers, BatchJobsAndBenchFlagsAreChecked) {
  const std::string out = (Scratch() / "batch").string();
  ExpectRefused({"batch", "--cases", "x.csv", "--out", out, "--jobs", "0"},
                "bbq batch: --jobs '0' is invalid; allowed: an integer in [1, 64]");
  ExpectRefused({"batch", "--cases", "x.csv", "--out", out, "--jobs", "2.5"},
                "bbq batch: --jobs '2.5' is invalid; allowed: an integer in [1, 64]");
  ExpectRefused({"bench", "mpc", "--qps", "1e3"},
                "bbq bench mpc: --qps '1e3' is invalid; allowed: an integer in [1, 100000]");
  ExpectRefused({"bench", "mpc", "--horizon", "41"},
                "bbq bench mpc: --horizon '41' is invalid; allowed: an integer in [1, 40] knots");
  ExpectRefused({"bench", "mpc", "--seed", "-1"},
                "bbq bench mpc: --seed '-1' is invalid; allowed: an integer in [0, 4294967295]");
  ExpectRefused({"bench", "mpc", "--rate", "inf"},
                "bbq bench mpc: --rate 'inf' is invalid; allowed: [10, 10000] Hz");
  ExpectRefused({"bench", "mpc", "--repeats", ""},
                "bbq bench mpc: --repeats '' is invalid; allowed: an integer in [1, 1000]");
  ExpectRefused({"bench", "planner", "--per-axis", "31"},
                "bbq bench planner: --per-axis '31' is invalid; allowed: an integer in [1, 30]");
  ExpectRefused({"bench", "planner", "--solver", "foo"},
                "bbq bench planner: --solver 'foo' is invalid; allowed: one of: fast, ipopt, both");
  ExpectRefused({"bench", "planner", "--grid", "big"},
                "bbq bench planner: --grid 'big' is invalid; allowed: one of: paper");
  EXPECT_FALSE(fs::exists(out));  // refused before any output
}

TEST(CliNumbers, ConfigVerbListsEnumValuesAndRefusesStructuralErrors) {
  const Result ok = RunBbq({"config"});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_NE(ok.out.find("solver: \"fast\""), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("# one of: fast, ipopt"), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("# one of: modelled, measured, fixed"), std::string::npos) << ok.out;
  const fs::path yaml = Scratch() / "dup.yaml";
  std::ofstream(yaml) << "sim:\n  seed: 2\nsim:\n  seed: 3\n";
  ExpectRefused({"config", "--config", yaml.string()},
                yaml.string() + ":3: repeated section 'sim' (first at line 1)");
}

TEST(CliNumbers, ValidValuesStillRun) {
  const Result r =
      RunBbq({"plan", "--ball", "0,1.56", "--target", "1", "--solver", "fast", "--quiet"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"status\""), std::string::npos) << r.out;
}

}  // namespace
}  // namespace bbq
