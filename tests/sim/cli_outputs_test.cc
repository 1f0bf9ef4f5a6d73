// Outputs stay where the user put them (README "Command line"): `bbq sim` and `bbq batch`
// through the built binary (tests/bbq_cli.h: an argument vector, no shell).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "../bbq_cli.h"
#include "bbq/io/errors.h"
#include "bbq/system/batch_results.h"

namespace bbq {
namespace {

namespace fs = std::filesystem;
using testing::FreshDir;
using testing::Names;
using testing::ReadAll;
using testing::RunBbq;

bool IsPng(const fs::path& p) {
  const std::string s = ReadAll(p);
  return s.size() > 1000 && s.compare(1, 3, "PNG") == 0;
}

// A short episode (no release within 0.3 s: the plots show the stand only).
std::vector<std::string> ShortSim(const std::string& out) {
  return {"sim", "--ball", "0,1.56", "--target", "1.0", "--duration", "0.3", "--out", out};
}

const std::set<std::string> kEpisodeFiles = {"log.csv",        "summary.json", "trajectory.gp",
                                             "trajectory.png", "grf.gp",       "grf.png",
                                             "plot_log.dat"};

// Quotes, ';', $(), backticks, spaces and a newline in the output folder: the plots still run
// (gnuplot starts in that folder with an argument vector) and nothing else appears anywhere.
TEST(CliOutputs, HostileFolderNameGetsExactlyTheEpisodeFiles) {
  const fs::path parent = FreshDir("bbq_test_hostile_out");
  const fs::path scratch = FreshDir("bbq_test_hostile_scratch");
  const std::string name = "q'uo\"te; $(touch X) `touch Y` ;touch Z; sp ace\nnew line";
  const auto r = RunBbq(ShortSim(name), scratch, parent);
  EXPECT_EQ(r.status, kExitFailed) << r.err;  // ran; no ball within 0.3 s: not a success
  EXPECT_EQ(Names(parent), std::set<std::string>{name});
  EXPECT_EQ(Names(parent / name), kEpisodeFiles) << r.err;
  EXPECT_TRUE(IsPng(parent / name / "trajectory.png"));
  EXPECT_TRUE(IsPng(parent / name / "grf.png"));
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("wrote"), std::string::npos);
}

// A re-run replaces the earlier run's files completely: no stale video.mp4 or strip.png stays
// beside the new log; a file bbq does not write stays.
TEST(CliOutputs, RerunRemovesTheEarlierRunsFiles) {
  const fs::path dir = FreshDir("bbq_test_rerun");
  const fs::path scratch = FreshDir("bbq_test_rerun_scratch");
  for (const char* f : {"video.mp4", "strip.png", "plan_traj.dat", "trajectory.gp.log",
                        "summary.json", "notes.txt"})
    std::ofstream(dir / f) << "from before";
  const auto r = RunBbq(ShortSim(dir.string()), scratch);
  EXPECT_EQ(r.status, kExitFailed) << r.err;
  std::set<std::string> expected = kEpisodeFiles;
  expected.insert("notes.txt");
  EXPECT_EQ(Names(dir), expected);
  EXPECT_NE(ReadAll(dir / "summary.json"), "from before");
  EXPECT_EQ(ReadAll(dir / "notes.txt"), "from before");
}

TEST(CliOutputs, SimIntoAFileOrDevFullIsAnIoError) {
  const fs::path dir = FreshDir("bbq_test_sim_bad_out");
  const fs::path scratch = FreshDir("bbq_test_sim_bad_out_scratch");
  std::ofstream(dir / "file") << "x";
  for (const fs::path& out : {fs::path("/dev/full"), dir / "file", dir / "file" / "sub"}) {
    const auto r = RunBbq(ShortSim(out.string()), scratch);
    EXPECT_EQ(r.status, kExitIo) << out << ": " << r.err;
    EXPECT_NE(r.err.find(out.string()), std::string::npos) << r.err;
    EXPECT_EQ(r.out.find("wrote"), std::string::npos) << r.out;
  }
  EXPECT_EQ(Names(dir), std::set<std::string>{"file"});
}

// Bad, repeated and out-of-range rows are skipped rows of results.csv and error rows of
// summary.json; the good row runs (with --plots: every episode file); nothing is written
// outside --out; no worker aborts the process.
TEST(CliOutputs, BatchRecordsBadRowsAndWritesOnlyInsideItsFolder) {
  const fs::path parent = FreshDir("bbq_test_batch_ids");
  const fs::path inputs = FreshDir("bbq_test_batch_ids_inputs");
  const fs::path scratch = FreshDir("bbq_test_batch_ids_scratch");
  std::ofstream(inputs / "short.yaml") << "sim:\n  duration: 0.3\n";
  std::ofstream(inputs / "cases.csv")
      << "id,ball_x,ball_z,target_x,latency_ms\n"
      << "ok,0,1.56,1.0,0\n../x,0,1.56,1.0,0\n.,0,1.56,1.0,0\nresults.csv,0,1.56,1.0,0\n"
      << "ok,0,1.56,1.0,0\na/b,0,1.56,1.0,0\n"
      << std::string(65, 'k') << ",0,1.56,1.0,0\n$(x),0,1.56,1.0,0\nlat,0,1.56,1.0,25\n";
  const auto r = RunBbq({"batch", "--cases", (inputs / "cases.csv").string(), "--config",
                         (inputs / "short.yaml").string(), "--out", "b", "--jobs", "2", "--plots"},
                        scratch, parent);
  EXPECT_EQ(r.status, kExitFailed) << r.err;  // ran; rows failed
  EXPECT_EQ(Names(parent), std::set<std::string>{"b"});
  EXPECT_EQ(Names(parent / "b"), (std::set<std::string>{"results.csv", "summary.json",
                                                        "throughput.json", "manifest.json", "ok"}));
  EXPECT_EQ(Names(parent / "b" / "ok"), kEpisodeFiles);
  // results.csv: one row per case file row; the error column is empty for the good one only.
  const std::string csv = ReadAll(parent / "b" / "results.csv");
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_EQ(header.substr(0, 8), "id,line,");
  // No rand_ columns: the fixed ones end with error, then the lateral ones.
  EXPECT_TRUE(header.ends_with(",error,ball_y,ball_vy,target_y")) << header;
  int rows = 0, errors = 0;
  for (const ResultRow& row : ParseResultsCsv(csv, "results.csv")) {
    ++rows;
    errors += row.count("error") > 0;
  }
  EXPECT_EQ(rows, 9);
  EXPECT_EQ(errors, 8);
  const auto summary = nlohmann::json::parse(ReadAll(parent / "b" / "summary.json"));
  EXPECT_EQ(summary["cases"].get<int>() + summary["skipped_rows"].get<int>(), 9);
  EXPECT_EQ(summary["cases"], 1);
  EXPECT_EQ(summary["errors"].size(), 8u);
}

}  // namespace
}  // namespace bbq
