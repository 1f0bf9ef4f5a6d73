// Outputs complete or not at all (io/atomic_file.h), re-runs that replace a run's files
// (io/run_folder.h), and external programs without a shell (io/process.h).
#include <gtest/gtest.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "../bbq_cli.h"
#include "bbq/io/atomic_file.h"
#include "bbq/io/errors.h"
#include "bbq/io/process.h"
#include "bbq/io/run_folder.h"

namespace bbq {
namespace {

namespace fs = std::filesystem;
using testing::FreshDir;
using testing::Names;
using testing::ReadAll;

// The what() of the IoError `f` throws ("" if it throws none).
template <class F>
std::string IoErrorOf(F f) {
  try {
    f();
  } catch (const IoError& e) {
    return e.what();
  }
  return "";
}

std::set<std::string> Temporaries(const fs::path& dir, const std::string& name) {
  std::set<std::string> t;
  for (const std::string& n : Names(dir))
    if (IsTemporaryOf(n, name)) t.insert(n);
  return t;
}

TEST(AtomicFile, CommitRenamesTheCompleteFile) {
  const fs::path dir = FreshDir("bbq_test_atomic_ok");
  { std::ofstream(dir / "out.txt") << "old"; }
  AtomicFile f(dir / "out.txt");
  f.stream() << "new " << 42 << "\n" << std::string(200000, 'x');
  // Until the commit the old file is what a reader sees, the new one is a temporary beside it.
  EXPECT_EQ(ReadAll(dir / "out.txt"), "old");
  EXPECT_EQ(Temporaries(dir, "out.txt").size(), 1u);
  f.Commit();
  EXPECT_EQ(ReadAll(dir / "out.txt"), "new 42\n" + std::string(200000, 'x'));
  EXPECT_EQ(Names(dir), std::set<std::string>{"out.txt"});
}

TEST(AtomicFile, DroppedWithoutCommitLeavesTheOldFileAndNoTemporary) {
  const fs::path dir = FreshDir("bbq_test_atomic_drop");
  { std::ofstream(dir / "out.txt") << "old"; }
  {
    AtomicFile f(dir / "out.txt");
    f.stream() << "half";
  }
  EXPECT_EQ(ReadAll(dir / "out.txt"), "old");
  EXPECT_EQ(Names(dir), std::set<std::string>{"out.txt"});
}

TEST(AtomicFile, DevFullIsAnIoErrorNamingThePathAndNothingIsLeft) {
  const auto before = Names("/dev");
  const std::string e = IoErrorOf([] { WriteFileAtomic("/dev/full", "some bytes\n"); });
  EXPECT_NE(e.find("/dev/full"), std::string::npos) << e;
  EXPECT_NE(e.find(std::strerror(ENOSPC)), std::string::npos) << e;
  EXPECT_EQ(Names("/dev"), before);  // the device is written in place: no temporary
  EXPECT_TRUE(fs::is_character_file("/dev/full"));
}

TEST(AtomicFile, AFolderOrAMissingFolderIsAnIoError) {
  const fs::path dir = FreshDir("bbq_test_atomic_bad");
  fs::create_directories(dir / "taken.json");
  { std::ofstream(dir / "file") << "x"; }
  std::string e = IoErrorOf([&] { WriteFileAtomic(dir / "taken.json", "{}"); });
  EXPECT_NE(e.find("taken.json"), std::string::npos) << e;
  EXPECT_NE(e.find(std::strerror(EISDIR)), std::string::npos) << e;
  e = IoErrorOf([&] { WriteFileAtomic(dir / "file" / "out.json", "{}"); });
  EXPECT_NE(e.find("file/out.json"), std::string::npos) << e;
  EXPECT_NE(e.find(std::strerror(ENOTDIR)), std::string::npos) << e;
  e = IoErrorOf([&] { WriteFileAtomic(dir / "missing" / "out.json", "{}"); });
  EXPECT_NE(e.find(std::strerror(ENOENT)), std::string::npos) << e;
  EXPECT_EQ(Names(dir), (std::set<std::string>{"file", "taken.json"}));
  EXPECT_TRUE(fs::is_empty(dir / "taken.json"));
}

TEST(AtomicOutput, OnlyACommittedProgramOutputAppears) {
  const fs::path dir = FreshDir("bbq_test_atomic_output");
  {
    AtomicOutput o(dir / "plot.png");
    std::ofstream(o.temp()) << "png";
  }  // not committed
  EXPECT_TRUE(fs::is_empty(dir));
  AtomicOutput o(dir / "plot.png");
  EXPECT_THROW(o.Commit(), IoError);  // the program wrote nothing
  AtomicOutput p(dir / "plot.png");
  std::ofstream(p.temp()) << "png";
  p.Commit();
  EXPECT_EQ(ReadAll(dir / "plot.png"), "png");
  EXPECT_EQ(Names(dir), std::set<std::string>{"plot.png"});
}

TEST(RunFolder, ARerunRemovesTheEarlierRunsFilesOnly) {
  const fs::path dir = FreshDir("bbq_test_run_folder");
  for (const char* f : {"video.mp4", "log.csv", "notes.txt", ".video.mp4.tmp-1-1"})
    std::ofstream(dir / f) << "old";
  PrepareRunFolder(dir, EpisodeFileNames(), {});
  EXPECT_EQ(Names(dir), std::set<std::string>{"notes.txt"});
}

TEST(RunFolder, AnInputIsNeverAnOutput) {
  const fs::path dir = FreshDir("bbq_test_run_input");
  { std::ofstream(dir / "summary.json") << "sim: {}"; }
  fs::create_symlink(dir / "summary.json", dir / "config.yaml");
  EXPECT_THROW(PrepareRunFolder(dir, EpisodeFileNames(), {dir / "config.yaml"}), UsageError);
  EXPECT_TRUE(fs::exists(dir / "summary.json"));  // refused before anything was removed
  EXPECT_THROW(RefuseInputAsOutput(dir / "config.yaml", {dir / "summary.json"}), UsageError);
  EXPECT_NO_THROW(RefuseInputAsOutput(dir / "other.json", {dir / "summary.json"}));
}

TEST(RunFolder, AFileWhereTheFolderShouldBeIsAnIoError) {
  const fs::path dir = FreshDir("bbq_test_run_file");
  { std::ofstream(dir / "out") << "x"; }
  const std::string e = IoErrorOf([&] { EnsureFolder(dir / "out"); });
  EXPECT_NE(e.find((dir / "out").string()), std::string::npos) << e;
  EXPECT_NE(IoErrorOf([&] { EnsureFolder(dir / "out" / "sub"); }), "");
}

TEST(RunFolder, ABatchRerunRemovesStaleCaseFolders) {
  const fs::path dir = FreshDir("bbq_test_batch_folder");
  fs::create_directories(dir / "old_case");
  fs::create_directories(dir / "mine");
  for (const char* f : {"old_case/log.csv", "old_case/video.mp4", "mine/log.csv", "mine/keep.txt",
                        "batch.csv", "summary.json"})
    std::ofstream(dir / f) << "old";
  PrepareBatchFolder(dir, BatchFileNames(), EpisodeFileNames(), {});
  EXPECT_EQ(Names(dir), std::set<std::string>{"mine"});
  EXPECT_EQ(Names(dir / "mine"), std::set<std::string>{"keep.txt"});
  // A folder where batch.csv goes: an IoError before the batch runs, and nothing removed.
  fs::create_directories(dir / "batch.csv");
  std::ofstream(dir / "mine" / "log.csv") << "old";
  const std::string e =
      IoErrorOf([&] { PrepareBatchFolder(dir, BatchFileNames(), EpisodeFileNames(), {}); });
  EXPECT_NE(e.find("batch.csv"), std::string::npos) << e;
  EXPECT_TRUE(fs::exists(dir / "mine" / "log.csv"));
}

TEST(Process, ArgumentsReachTheProgramVerbatimWithoutAShell) {
  const fs::path dir = FreshDir("bbq_test_process");
  const std::string hostile = "a'b\"c; touch X $(touch Y) `touch Z` | \n*";
  ProcessOptions o;
  o.cwd = dir.string();
  o.out = Redirect::File((dir / "out.txt").string());
  EXPECT_EQ(RunProcess({"printf", "%s", hostile}, o), 0);
  EXPECT_EQ(ReadAll(dir / "out.txt"), hostile);
  EXPECT_EQ(Names(dir), std::set<std::string>{"out.txt"});
  // The working directory is the child's.
  o.out = Redirect::File((dir / "pwd.txt").string());
  EXPECT_EQ(RunProcess({"pwd"}, o), 0);
  EXPECT_EQ(fs::path(ReadAll(dir / "pwd.txt").substr(0, ReadAll(dir / "pwd.txt").size() - 1)),
            fs::canonical(dir));
}

TEST(Process, ExitStatusStdinAndAMissingProgram) {
  const fs::path dir = FreshDir("bbq_test_process_io");
  EXPECT_EQ(RunProcess({"false"}), 1);
  EXPECT_EQ(RunProcess({"true"}), 0);
  ProcessOptions o;
  o.stdin_pipe = true;
  o.out = Redirect::File((dir / "cat.txt").string());
  {
    Process cat({"cat"}, o);
    const std::string text(300000, 'q');  // more than a pipe buffer
    EXPECT_TRUE(cat.Write(text.data(), text.size()));
    EXPECT_EQ(cat.Wait(), 0);
  }
  EXPECT_EQ(fs::file_size(dir / "cat.txt"), 300000u);
  // A child that does not read: Write reports it, and no SIGPIPE ends the test.
  o.out = Redirect::Null();
  Process t({"true"}, o);
  const std::string big(1 << 20, 'z');
  EXPECT_FALSE(t.Write(big.data(), big.size()));
  EXPECT_EQ(t.Wait(), 0);
  try {
    Process p({"bbq-no-such-program-here"});
    ADD_FAILURE() << "started a missing program";
  } catch (const StartError& e) {
    EXPECT_NE(std::string(e.what()).find("bbq-no-such-program-here"), std::string::npos);
  }
}

}  // namespace
}  // namespace bbq
