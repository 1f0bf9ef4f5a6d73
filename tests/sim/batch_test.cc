// `bbq batch` at scale (README "Batch") through the built binary: shards merged into the bytes
// of one run, an interrupted batch resumed to the same results, a crashed and a hung episode
// recorded while the batch goes on, and the re-run rules (another config, a changed row).
// Episodes are planned with a fixed planning latency (tests/sim/episode_test_config.h), so a
// case gives the same result in every run.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../bbq_cli.h"
#include "bbq/io/errors.h"
#include "bbq/io/process.h"
#include "bbq/system/batch_results.h"
#include "bbq/system/config.h"
#include "episode_test_config.h"

namespace bbq {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::FreshDir;
using testing::Names;
using testing::ReadAll;
using testing::RunBbq;

// A bound on waiting for a file or a process (a hang detector, not a speed target).
constexpr double kWaitBound = 120.0;

// Four Table-I-like cases and a broken row between them (shards hold skipped rows too).
constexpr const char* kCases =
    "id,ball_x,ball_z,target_x,target_z,latency_ms\n"
    "t050,0.0,1.56,0.5,0,0\n"
    "t100,0.0,1.56,1.0,0,8\n"
    "broken,0.0,nan,1.0,0,0\n"
    "t075,0.25,1.56,0.75,0,0\n"
    "t125,0.25,1.56,1.25,0,8\n";

void WriteConfig(const fs::path& path, const std::string& extra = "") {
  std::ofstream(path) << DumpConfig(testing::EpisodeTestConfig()) << extra;
}

std::vector<std::string> Batch(const fs::path& cases, const fs::path& config, const fs::path& out) {
  return {"batch", "--cases", cases.string(), "--config", config.string(), "--out", out.string()};
}

// The case summaries present in a batch folder: id -> bytes.
std::map<std::string, std::string> CaseSummaries(const fs::path& dir) {
  std::map<std::string, std::string> s;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory() && fs::exists(e.path() / "summary.json"))
      s[e.path().filename().string()] = ReadAll(e.path() / "summary.json");
  return s;
}

// Waits until `done()` or the bound; false if the bound passed.
template <class F>
bool WaitUntil(F done) {
  const auto t0 = std::chrono::steady_clock::now();
  while (!done()) {
    if (std::chrono::steady_clock::now() - t0 > std::chrono::duration<double>(kWaitBound))
      return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

// The child processes of `parent` (from /proc/<pid>/stat), and whether any process runs a
// batch worker into `out`.
std::vector<pid_t> Children(pid_t parent) {
  std::vector<pid_t> kids;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream f(e.path() / "stat");
    std::string stat;
    std::getline(f, stat);
    const size_t close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(stat.substr(close + 2));
    char state;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (ppid == parent && state != 'Z') kids.push_back(std::stoi(name));
  }
  return kids;
}

bool WorkerRunsInto(const fs::path& out) {
  for (const auto& e : fs::directory_iterator("/proc")) {
    std::ifstream f(e.path() / "cmdline", std::ios::binary);
    std::stringstream s;
    s << f.rdbuf();
    const std::string cmd = s.str();
    if (cmd.find("batch-worker") != std::string::npos &&
        cmd.find(out.string()) != std::string::npos)
      return true;
  }
  return false;
}

// bbq <args> started in the background (stderr to `err`).
std::unique_ptr<Process> Start(const std::vector<std::string>& args, const fs::path& err) {
  std::vector<std::string> argv = {std::string(BBQ_BIN_DIR) + "/bbq"};
  argv.insert(argv.end(), args.begin(), args.end());
  ProcessOptions o;
  o.err = Redirect::File(err.string());
  return std::make_unique<Process>(argv, o);
}

class BatchAtScale : public ::testing::Test {
 protected:
  // One uninterrupted, unsharded run of kCases: the reference every other run must equal.
  static void SetUpTestSuite() {
    root_ = FreshDir("bbq_test_batch_scale");
    std::ofstream(root_ / "cases.csv") << kCases;
    WriteConfig(root_ / "episode.yaml");
    const auto r = RunBbq(Batch(root_ / "cases.csv", root_ / "episode.yaml", root_ / "whole"),
                          root_ / "scratch_whole");
    status_ = r.status;
    err_ = r.err;
  }
  static fs::path root_;
  static int status_;
  static std::string err_;
};
fs::path BatchAtScale::root_;
int BatchAtScale::status_ = -1;
std::string BatchAtScale::err_;

TEST_F(BatchAtScale, OneRunWritesResultsSummaryAndThroughputAndOnlySummariesPerCase) {
  ASSERT_EQ(status_, kExitFailed) << err_;  // the broken row: not every row succeeded
  const fs::path whole = root_ / "whole";
  EXPECT_EQ(Names(whole), (std::set<std::string>{"results.csv", "summary.json", "throughput.json",
                                                 "manifest.json", "t050", "t100", "t075", "t125"}));
  for (const char* id : {"t050", "t100", "t075", "t125"})  // Monte-Carlo mode
    EXPECT_EQ(Names(whole / id), std::set<std::string>{"summary.json"}) << id;
  const auto rows = ParseResultsCsv(ReadAll(whole / "results.csv"), "results.csv");
  ASSERT_EQ(rows.size(), 5u);
  const char* ids[] = {"t050", "t100", "broken", "t075", "t125"};  // case-file order
  for (int k = 0; k < 5; ++k) EXPECT_EQ(rows[k].at("id"), ids[k]);
  EXPECT_EQ(rows[2].count("failure_cause"), 0u);  // a skipped row
  EXPECT_EQ(rows[1].at("latency_ms"), "8");
  for (int k : {0, 1, 3, 4}) {
    EXPECT_EQ(rows[k].at("plan_status"), "solved") << ids[k];
    EXPECT_EQ(rows[k].at("hit"), "1") << ids[k];
    EXPECT_EQ(rows[k].at("success"), "1") << ids[k] << ": " << rows[k].at("landing_error_m");
  }
  const json s = json::parse(ReadAll(whole / "summary.json"));
  EXPECT_EQ(s["cases"], 4);
  EXPECT_EQ(s["skipped_rows"], 1);
  EXPECT_EQ(s["success"], 4);
  EXPECT_EQ(s["landing_error_m"]["landed"], 4);
  EXPECT_LT(s["landing_error_m"]["max"].get<double>(), 0.1);
  EXPECT_LT(s["success_rate"]["ci95"][0].get<double>(), 1.0);
  const json t = json::parse(ReadAll(whole / "throughput.json"));
  EXPECT_EQ(t["episodes"], 4);
  EXPECT_EQ(t["workers_started"], 1);
  EXPECT_GT(t["episode_cpu_s"].get<double>(), 0.0);
  EXPECT_GT(t["cpu_per_simulated_s"].get<double>(), 0.0);
  EXPECT_NE(err_.find("cases.csv:4: skipped"), std::string::npos) << err_;  // reported
}

TEST_F(BatchAtScale, ThreeShardsMergeToTheBytesOfOneRun) {
  ASSERT_EQ(status_, kExitFailed) << err_;
  std::vector<std::string> merge = {"merge", "--out", (root_ / "merged").string()};
  for (int k = 1; k <= 3; ++k) {
    const fs::path dir = root_ / ("shard" + std::to_string(k));
    auto args = Batch(root_ / "cases.csv", root_ / "episode.yaml", dir);
    args.insert(args.end(), {"--shard", std::to_string(k) + "/3"});
    const auto r = RunBbq(args, root_ / "scratch_shard");
    EXPECT_TRUE(r.status == kExitOk || r.status == kExitFailed) << r.err;
    merge.push_back(dir.string());
  }
  // Shard 1 holds rows 0 and 3, shard 2 rows 1 and 4, shard 3 row 2 (the broken row).
  EXPECT_EQ(CaseSummaries(root_ / "shard1").size(), 2u);
  EXPECT_EQ(CaseSummaries(root_ / "shard2").size(), 2u);
  EXPECT_EQ(CaseSummaries(root_ / "shard3").size(), 0u);
  const auto r = RunBbq(merge, root_ / "scratch_merge");
  ASSERT_EQ(r.status, kExitFailed) << r.err;  // as the whole run: the broken row
  EXPECT_EQ(ReadAll(root_ / "merged" / "results.csv"), ReadAll(root_ / "whole" / "results.csv"));
  EXPECT_EQ(ReadAll(root_ / "merged" / "summary.json"), ReadAll(root_ / "whole" / "summary.json"));
  EXPECT_FALSE(ReadAll(root_ / "merged" / "summary.json").empty());

  // Refused: a missing shard, a shard given twice, a shard of another config, the output in a
  // shard's folder. Nothing is written by a refused merge.
  const fs::path refused = root_ / "refused";
  auto merge_of = [&](const std::vector<std::string>& dirs) {
    std::vector<std::string> a = {"merge", "--out", refused.string()};
    for (const auto& d : dirs) a.push_back((root_ / d).string());
    return RunBbq(a, root_ / "scratch_refused");
  };
  auto m = merge_of({"shard1", "shard2"});
  EXPECT_EQ(m.status, kExitUsage);
  EXPECT_NE(m.err.find("missing shard(s) 3/3"), std::string::npos) << m.err;
  m = merge_of({"shard1", "shard2", "shard3", "shard2"});
  EXPECT_EQ(m.status, kExitUsage);
  EXPECT_NE(m.err.find("both shard 2/3"), std::string::npos) << m.err;
  {
    // Another config: a shorter episode (cheap), shard 3 of 3.
    std::ofstream(root_ / "short.yaml") << "sim:\n  duration: 0.2\n";
    auto args = Batch(root_ / "cases.csv", root_ / "short.yaml", root_ / "other3");
    args.insert(args.end(), {"--shard", "3/3"});
    RunBbq(args, root_ / "scratch_other");
  }
  m = merge_of({"shard1", "shard2", "other3"});
  EXPECT_EQ(m.status, kExitUsage);
  EXPECT_NE(m.err.find("another config"), std::string::npos) << m.err;
  EXPECT_FALSE(fs::exists(refused / "results.csv"));
  m = RunBbq({"merge", "--out", (root_ / "shard1").string(), (root_ / "shard1").string(),
              (root_ / "shard2").string(), (root_ / "shard3").string()},
             root_ / "scratch_refused");
  EXPECT_EQ(m.status, kExitUsage);
  EXPECT_NE(m.err.find("shard folder"), std::string::npos) << m.err;
}

// SIGTERM stops the batch (exit 143, no results.csv); kill -9 takes its worker with it; the
// re-run runs only the cases not finished and ends with the bytes of the uninterrupted run.
TEST_F(BatchAtScale, AnInterruptedBatchResumesToTheSameResults) {
  ASSERT_EQ(status_, kExitFailed) << err_;
  const fs::path dir = root_ / "interrupted";
  const auto args = Batch(root_ / "cases.csv", root_ / "episode.yaml", dir);
  auto p = Start(args, root_ / "err1");
  ASSERT_TRUE(WaitUntil([&] { return fs::exists(dir) && CaseSummaries(dir).size() >= 1; }));
  kill(p->pid(), SIGTERM);
  EXPECT_EQ(p->Wait(), 128 + SIGTERM);
  EXPECT_NE(ReadAll(root_ / "err1").find("interrupted by signal 15"), std::string::npos)
      << ReadAll(root_ / "err1");
  EXPECT_FALSE(fs::exists(dir / "results.csv"));
  const auto first = CaseSummaries(dir);
  ASSERT_GE(first.size(), 1u);
  ASSERT_LT(first.size(), 4u) << "the batch ended before it was interrupted";

  p = Start(args, root_ / "err2");
  ASSERT_TRUE(WaitUntil([&] { return CaseSummaries(dir).size() > first.size(); }));
  kill(p->pid(), SIGKILL);
  EXPECT_EQ(p->Wait(), 128 + SIGKILL);
  EXPECT_TRUE(WaitUntil([&] { return !WorkerRunsInto(dir); })) << "a worker outlived kill -9";
  const auto second = CaseSummaries(dir);
  EXPECT_NE(ReadAll(root_ / "err2").find(std::to_string(first.size()) + " of 4 cases already"),
            std::string::npos)
      << ReadAll(root_ / "err2");

  const auto r = RunBbq(args, root_ / "scratch_resume");
  EXPECT_EQ(r.status, kExitFailed) << r.err;
  EXPECT_NE(r.err.find(std::to_string(second.size()) + " of 4 cases already done"),
            std::string::npos)
      << r.err;
  // The finished cases were not run again: their summaries (with their wall times) are the
  // same bytes.
  const auto last = CaseSummaries(dir);
  for (const auto& [id, bytes] : second) EXPECT_EQ(last.at(id), bytes) << id;
  EXPECT_EQ(last.size(), 4u);
  const json t = json::parse(ReadAll(dir / "throughput.json"));
  EXPECT_EQ(t["episodes"].get<size_t>(), 4 - second.size());
  EXPECT_EQ(t["episodes_resumed"].get<size_t>(), second.size());
  EXPECT_EQ(ReadAll(dir / "results.csv"), ReadAll(root_ / "whole" / "results.csv"));
  EXPECT_EQ(ReadAll(dir / "summary.json"), ReadAll(root_ / "whole" / "summary.json"));
  for (const auto& e : fs::recursive_directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

// A worker killed by SIGABRT (an abort: a crash) during its case: "crashed" with the signal; a case
// that runs past
// --case-timeout: "timed_out". The batch records both, starts a new worker and ends.
TEST(BatchIsolation, ACrashedAndAHungEpisodeAreRecordedAndTheBatchGoesOn) {
  const fs::path root = FreshDir("bbq_test_batch_crash");
  // Long episodes: the ball falls five minutes after the start (the standing robot simulates
  // at ~25x real time in a Release build: a minute of it took less than the 3-s limit).
  {
    Config c = testing::EpisodeTestConfig();
    c.sim.release_time = 300.0;
    c.sim.duration = 320.0;
    std::ofstream(root / "long.yaml") << DumpConfig(c);
  }
  std::ofstream(root / "cases.csv") << "id,ball_x,ball_z,target_x\nc1,0,1.56,1.0\nc2,0,1.56,0.8\n";
  const fs::path dir = root / "out";
  auto args = Batch(root / "cases.csv", root / "long.yaml", dir);
  args.insert(args.end(), {"--case-timeout", "3"});
  auto p = Start(args, root / "err");
  // The first case runs once its folder exists: end its worker with an abort.
  ASSERT_TRUE(WaitUntil([&] { return fs::exists(dir / "c1"); }));
  std::vector<pid_t> kids;
  ASSERT_TRUE(WaitUntil([&] { return !(kids = Children(p->pid())).empty(); }));
  ASSERT_EQ(kids.size(), 1u);
  kill(kids[0], SIGABRT);  // not SIGSEGV: ASan catches that one and exits 1
  const int status = p->Wait();
  const std::string err = ReadAll(root / "err");
  EXPECT_EQ(status, kExitFailed) << err;
  const auto rows = ParseResultsCsv(ReadAll(dir / "results.csv"), "results.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].at("failure_cause"), "crashed");
  EXPECT_NE(rows[0].at("error").find("signal 6"), std::string::npos) << rows[0].at("error");
  EXPECT_EQ(rows[1].at("failure_cause"), "timed_out");
  EXPECT_NE(rows[1].at("error").find("--case-timeout 3 s"), std::string::npos);
  const json c1 = json::parse(ReadAll(dir / "c1" / "summary.json"));
  EXPECT_EQ(c1["signal"], SIGABRT);
  const json s = json::parse(ReadAll(dir / "summary.json"));
  EXPECT_EQ(s["failure_causes"]["crashed"], 1);
  EXPECT_EQ(s["failure_causes"]["timed_out"], 1);
  EXPECT_EQ(json::parse(ReadAll(dir / "throughput.json"))["workers_started"], 2);
  EXPECT_NE(err.find("case c1 (line 2): crashed"), std::string::npos) << err;
  for (const char* id : {"c1", "c2"})
    EXPECT_EQ(Names(dir / id), std::set<std::string>{"summary.json"}) << id;
  EXPECT_FALSE(WorkerRunsInto(dir));
  fs::remove_all(root);
}

// A re-run with another config is refused unless --fresh; a changed row runs again, the rest
// are kept.
TEST(BatchResume, AnotherConfigIsRefusedAndAChangedRowRunsAgain) {
  const fs::path root = FreshDir("bbq_test_batch_rerun");
  std::ofstream(root / "a.yaml") << "sim:\n  duration: 0.2\n";
  std::ofstream(root / "b.yaml") << "sim:\n  duration: 0.25\n";
  std::ofstream(root / "cases.csv") << "id,ball_x,ball_z,target_x\nc1,0,1.56,1.0\nc2,0,1.56,0.8\n";
  const fs::path dir = root / "out";
  auto r = RunBbq(Batch(root / "cases.csv", root / "a.yaml", dir), root / "s");
  ASSERT_EQ(r.status, kExitFailed) << r.err;  // no ball within 0.2 s: no success
  const std::string results = ReadAll(dir / "results.csv");
  r = RunBbq(Batch(root / "cases.csv", root / "b.yaml", dir), root / "s");
  EXPECT_EQ(r.status, kExitUsage);
  EXPECT_NE(r.err.find("another config"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--fresh"), std::string::npos) << r.err;
  EXPECT_EQ(ReadAll(dir / "results.csv"), results);  // untouched
  auto fresh = Batch(root / "cases.csv", root / "b.yaml", dir);
  fresh.push_back("--fresh");
  r = RunBbq(fresh, root / "s");
  EXPECT_EQ(r.status, kExitFailed) << r.err;
  EXPECT_EQ(r.err.find("already done"), std::string::npos) << r.err;
  // The same config, the second row changed: only that one runs.
  const std::string c1 = ReadAll(dir / "c1" / "summary.json");
  std::ofstream(root / "cases.csv") << "id,ball_x,ball_z,target_x\nc1,0,1.56,1.0\nc2,0,1.56,0.9\n";
  r = RunBbq(Batch(root / "cases.csv", root / "b.yaml", dir), root / "s");
  EXPECT_EQ(r.status, kExitFailed) << r.err;
  EXPECT_NE(r.err.find("1 of 2 cases already done"), std::string::npos) << r.err;
  EXPECT_EQ(ReadAll(dir / "c1" / "summary.json"), c1);
  EXPECT_NE(ReadAll(dir / "results.csv").find("c2,3,0,1.56,0,0,0.9,"), std::string::npos);
  // --logs asks for another output mode: refused without --fresh, log.csv with it.
  auto logs = Batch(root / "cases.csv", root / "b.yaml", dir);
  logs.push_back("--logs");
  r = RunBbq(logs, root / "s");
  EXPECT_EQ(r.status, kExitUsage) << r.err;
  logs.push_back("--fresh");
  r = RunBbq(logs, root / "s");
  EXPECT_EQ(r.status, kExitFailed) << r.err;
  EXPECT_EQ(Names(dir / "c1"), (std::set<std::string>{"log.csv", "summary.json"}));
  fs::remove_all(root);
}

// With randomize on, rows without a seed each get their own (sim.seed + line): two rows must
// not share one truth, and the seed used is recorded so --from-result re-runs the row.
TEST(BatchRandomize, RowsWithoutASeedGetTheirOwnTruth) {
  const fs::path root = FreshDir("bbq_test_batch_randomize");
  Config c = testing::EpisodeTestConfig();
  c.randomize.enabled = true;
  std::ofstream(root / "r.yaml") << DumpConfig(c);
  std::ofstream(root / "cases.csv") << "id,ball_x,ball_z,target_x\nc1,0,1.56,1.0\nc2,0,1.56,1.0\n";
  const auto r = RunBbq(Batch(root / "cases.csv", root / "r.yaml", root / "out"), root / "s");
  ASSERT_TRUE(r.status == kExitOk || r.status == kExitFailed) << r.err;
  const auto rows = ParseResultsCsv(ReadAll(root / "out" / "results.csv"), "results.csv");
  ASSERT_EQ(rows.size(), 2u);
  const int seed = testing::EpisodeTestConfig().sim.seed;
  EXPECT_EQ(rows[0].at("seed"), std::to_string(seed + 2));  // line 2
  EXPECT_EQ(rows[1].at("seed"), std::to_string(seed + 3));
  ASSERT_TRUE(rows[0].count("rand_mass_scale") && rows[1].count("rand_mass_scale"));
  EXPECT_NE(rows[0].at("rand_mass_scale"), rows[1].at("rand_mass_scale"));
  EXPECT_NE(rows[0].at("rand_latency_ms"), rows[1].at("rand_latency_ms"));
  // A row inserted above: c1 moves to line 3 and its seed with it, so the re-run must run it
  // again (its key holds the seed) and draw the truth c2 had on line 3.
  std::ofstream(root / "cases.csv")
      << "id,ball_x,ball_z,target_x\nc0,0,1.56,1.0\nc1,0,1.56,1.0\nc2,0,1.56,1.0\n";
  const auto again = RunBbq(Batch(root / "cases.csv", root / "r.yaml", root / "out"), root / "s");
  ASSERT_TRUE(again.status == kExitOk || again.status == kExitFailed) << again.err;
  const auto moved = ParseResultsCsv(ReadAll(root / "out" / "results.csv"), "results.csv");
  ASSERT_EQ(moved.size(), 3u);
  EXPECT_EQ(moved[1].at("id"), "c1");
  EXPECT_EQ(moved[1].at("seed"), std::to_string(seed + 3));
  EXPECT_EQ(moved[1].at("rand_mass_scale"), rows[1].at("rand_mass_scale"));
  fs::remove_all(root);
}

}  // namespace
}  // namespace bbq
