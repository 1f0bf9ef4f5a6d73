// Runs the built `bbq` binary (BBQ_BIN_DIR/bbq) from tests: an argument vector through
// io/process.h, never a shell. Header-only; include from any test executable.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "bbq/io/process.h"

namespace bbq::testing {

struct CliResult {
  int status = -1;  // exit status (128 + signal if killed)
  std::string out, err;
};

inline std::string ReadAll(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// bbq <args...> with its working directory `cwd` (empty: the test's); stdout and stderr are
// collected through files in `scratch` (a folder the test owns, not inspected by it).
inline CliResult RunBbq(const std::vector<std::string>& args, const std::filesystem::path& scratch,
                        const std::filesystem::path& cwd = {}) {
  namespace fs = std::filesystem;
  fs::create_directories(scratch);
  std::vector<std::string> argv = {std::string(BBQ_BIN_DIR) + "/bbq"};
  argv.insert(argv.end(), args.begin(), args.end());
  ProcessOptions o;
  o.cwd = cwd.string();
  o.out = Redirect::File((fs::absolute(scratch) / "stdout").string());
  o.err = Redirect::File((fs::absolute(scratch) / "stderr").string());
  CliResult r;
  r.status = RunProcess(argv, o);
  r.out = ReadAll(scratch / "stdout");
  r.err = ReadAll(scratch / "stderr");
  return r;
}

// The names in a folder (not recursive).
inline std::set<std::string> Names(const std::filesystem::path& dir) {
  std::set<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    names.insert(e.path().filename().string());
  return names;
}

// An empty folder of the temporary directory: `name` and this process's id, so test processes
// that ctest -j runs at the same time (each test of a suite in its own process, each with its
// own SetUpTestSuite) never share one.
inline std::filesystem::path FreshDir(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / (name + "." + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace bbq::testing
