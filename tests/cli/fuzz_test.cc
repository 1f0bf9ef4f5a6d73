// Hostile input keeps failing safely (issue #9 §7): thousands of generated case files, YAML
// files and command lines (random bytes, huge / NaN / negative numbers, long strings, path
// tricks, shell metacharacters) go to the entry points the command line uses: ParseCases
// (system/cases.h), LoadConfigFromString (system/config.h) and bbq::app::Main itself, in-process.
// Every call must
//   - not crash (a crash ends this test executable) and not hang (each call is timed against a
//     bound far above any honest call: a hang detector, not a speed target);
//   - refuse with a message: a refusal is a UsageError / ConfigError / IoError with a
//     non-empty one-line message naming its source, or exit code 2 / 3 with a message on
//     stderr; never an internal error (exit 4) or any other exception;
//   - write nothing outside the output the command line named (a file, or a folder), leave no
//     temporary file behind, and never run a shell (no file named PWNED appears, whatever the
//     `$(touch PWNED)` in an id, a path or a value).
// The generator is seeded: a failure names the input, and the same run repeats it.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "apps/bbq/commands.h"
#include "bbq/io/errors.h"
#include "bbq/system/cases.h"
#include "bbq/system/config.h"

namespace bbq {
namespace {

namespace fs = std::filesystem;

// Hang bound per call (s of elapsed time): an honest call here takes well under a second in a
// Release build and a few seconds in a sanitizer build.
constexpr double kHangBound = 60.0;

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Prints an input readably (control characters escaped, long ones cut).
std::string Show(const std::string& s) {
  std::string out;
  for (unsigned char c : s.substr(0, 300)) {
    if (c == '\n') {
      out += "\\n";
    } else if (c < 32 || c >= 127) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  if (s.size() > 300) out += "...(" + std::to_string(s.size()) + " bytes)";
  return out;
}

class Hostile {
 public:
  explicit Hostile(uint64_t seed) : rng_(seed) {}

  int Int(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }
  bool Chance(double p) { return std::uniform_real_distribution<double>(0, 1)(rng_) < p; }
  template <class T>
  const T& Pick(const std::vector<T>& v) {
    return v[static_cast<size_t>(Int(0, static_cast<int>(v.size()) - 1))];
  }

  // A number-like text: valid values of every size, and everything that must be refused.
  std::string Number() {
    static const std::vector<std::string> kSpecial = {"0",
                                                      "1",
                                                      "-1",
                                                      "-5",
                                                      "0.5",
                                                      "1.56",
                                                      "8",
                                                      "20",
                                                      "21",
                                                      "1e200",
                                                      "-1e200",
                                                      "1e400",
                                                      "nan",
                                                      "NaN",
                                                      "-nan",
                                                      "inf",
                                                      "-inf",
                                                      "Infinity",
                                                      "",
                                                      " ",
                                                      "0x10",
                                                      "1,5",
                                                      "1e-320",
                                                      "-0",
                                                      "3.5",
                                                      "007",
                                                      "+1",
                                                      "1e20",
                                                      "99999999999999999999",
                                                      "1.",
                                                      ".5",
                                                      "1e",
                                                      "e1",
                                                      "--1",
                                                      "1_000",
                                                      "\xd9\xa1",
                                                      "0.0000001",
                                                      "4294967296",
                                                      "-2147483649",
                                                      "1e9",
                                                      "1000000000",
                                                      "1000000001"};
    if (Chance(0.6)) return Pick(kSpecial);
    std::ostringstream s;
    s << std::uniform_real_distribution<double>(-3.0, 3.0)(rng_);
    return s.str();
  }
  // Any text: shell metacharacters, path tricks, control bytes, long strings, random bytes.
  std::string Text() {
    static const std::vector<std::string> kSpecial = {"'; touch PWNED; '",
                                                      "$(touch PWNED)",
                                                      "`touch PWNED`",
                                                      "a b",
                                                      "new\nline",
                                                      "\r",
                                                      "..",
                                                      ".",
                                                      "../x",
                                                      "../../x",
                                                      "/",
                                                      "/etc/passwd",
                                                      "~",
                                                      "-",
                                                      "--",
                                                      "-x",
                                                      "%s%n",
                                                      "\x01\x02",
                                                      "\xef\xbb\xbf",
                                                      "\xff\xfe",
                                                      "batch.csv",
                                                      "summary.json",
                                                      "BATCH.CSV",
                                                      "a/b",
                                                      "a\\b",
                                                      "\"quoted\"",
                                                      "ok",
                                                      "case-1",
                                                      "x.y_z",
                                                      "\xc3\xbc",
                                                      "*",
                                                      "?",
                                                      "[a]",
                                                      "{}",
                                                      "&a",
                                                      "*a",
                                                      "!!binary",
                                                      "|",
                                                      ">",
                                                      "#",
                                                      "'",
                                                      "\"",
                                                      ";",
                                                      "&&",
                                                      "||",
                                                      "\t",
                                                      "$HOME",
                                                      "${PATH}"};
    const int kind = Int(0, 9);
    if (kind < 6) return Pick(kSpecial);
    if (kind == 6) return std::string(static_cast<size_t>(Int(65, 5000)), 'k');
    if (kind == 7) return Number();
    std::string s(static_cast<size_t>(Int(0, 40)), ' ');
    for (char& c : s) c = static_cast<char>(Int(1, 255));  // argv cannot hold a NUL
    return s;
  }
  // A folder or file name for an output, under out/ of the working folder (it may climb back
  // to out/ itself with '..', not above it).
  std::string OutPath() {
    static const std::vector<std::string> kNames = {"run",
                                                    "a b",
                                                    "q'uote",
                                                    "semi;colon",
                                                    "$(touch PWNED)",
                                                    "`touch PWNED`",
                                                    "new\nline",
                                                    "\xc3\xbc",
                                                    ".hidden",
                                                    "-dash",
                                                    "x/../y",
                                                    "sub/dir",
                                                    ".",
                                                    "d'; touch PWNED; '",
                                                    "tab\there",
                                                    "star*",
                                                    "results.jsonl",
                                                    "batch.csv",
                                                    "summary.json"};
    return "out/" + Pick(kNames);
  }

  std::mt19937_64& rng() { return rng_; }

 private:
  std::mt19937_64 rng_;
};

const char* kColumns[] = {"ball_x",   "ball_z", "ball_vx",    "ball_vz", "target_x",
                          "target_z", "id",     "latency_ms", "seed"};

std::string CaseText(Hostile& h, int max_rows) {
  std::vector<std::string> header;
  if (h.Chance(0.8)) {
    for (const char* c : kColumns)
      if (h.Chance(0.85)) header.push_back(c);
  } else {
    for (int i = h.Int(0, 10); i > 0; --i)
      header.push_back(h.Chance(0.5) ? h.Text() : kColumns[h.Int(0, 8)]);
  }
  const std::string eol = h.Chance(0.3) ? "\r\n" : "\n";
  std::string text = h.Chance(0.2) ? "\xef\xbb\xbf" : "";
  for (size_t i = 0; i < header.size(); ++i) text += (i ? "," : "") + header[i];
  text += eol;
  for (int r = h.Int(0, max_rows); r > 0; --r) {
    const size_t cells = h.Chance(0.85) ? header.size() : static_cast<size_t>(h.Int(0, 12));
    for (size_t i = 0; i < cells; ++i) {
      std::string cell;
      const std::string col = i < header.size() ? header[i] : "";
      // Most cells valid (so that many rows are read), the rest hostile.
      const bool hostile = h.Chance(0.15);
      if (col == "id")
        cell = hostile ? h.Text() : "c" + std::to_string(h.Int(0, 30));
      else if (!hostile && col == "latency_ms")
        cell = std::to_string(h.Int(0, 20));
      else if (!hostile && col == "seed")
        cell = std::to_string(h.Int(0, 1000));
      else if (!hostile)
        cell = h.Pick(std::vector<std::string>{"0", "0.25", "1.6", "1", "-0.1", "0.5", "", "2"});
      else
        cell = h.Chance(0.7) ? h.Number() : h.Text();
      text += (i ? "," : "") + cell;
    }
    text += eol;
    if (h.Chance(0.05)) text += "#" + h.Text() + eol;
    if (h.Chance(0.05)) text += std::string(1, '\0') + eol;
  }
  return text;
}

// YAML: the effective default configuration with lines mutated, duplicated, moved, replaced by
// hostile values or junk; extra documents, aliases, deep nesting, random bytes.
std::string YamlText(Hostile& h, const std::vector<std::string>& lines) {
  const int kind = h.Int(0, 19);
  if (kind == 0) {
    std::string s(static_cast<size_t>(h.Int(0, 200)), ' ');
    for (char& c : s) c = static_cast<char>(h.Int(0, 255));
    return s;
  }
  if (kind == 1) {  // deep nesting
    const int depth = h.Int(10, 3000);
    return "sim: " + std::string(depth, '[') + std::string(depth, ']') + "\n";
  }
  if (kind == 2) return "a: &a [*a, *a]\nsim: *a\n";
  if (kind == 3) return "planner:\n  knots: 20\n---\nplanner:\n  knots: 30\n";
  std::vector<std::string> out;
  for (int i = h.Int(1, 12); i > 0; --i) {
    // A section header and one of its lines, so most keys are real ones.
    const size_t k = static_cast<size_t>(h.Int(0, static_cast<int>(lines.size()) - 1));
    size_t s = k;
    while (s > 0 && lines[s].rfind("  ", 0) == 0) --s;
    out.push_back(lines[s]);
    if (k != s) {
      std::string line = lines[k];
      const auto colon = line.find(':');
      if (colon != std::string::npos && h.Chance(0.3)) {
        const std::string key = line.substr(0, colon + 1);
        const int v = h.Int(0, 6);
        line = key + (v == 0   ? ""
                      : v == 1 ? " ~"
                      : v == 2 ? " null"
                      : v == 3 ? " [" + h.Number() + ", " + h.Number() + "]"
                      : v == 4 ? " \"" + h.Text() + "\""
                               : " " + h.Number());
      }
      out.push_back(line);
      if (h.Chance(0.1)) out.push_back(line);  // a duplicate key
    }
    if (h.Chance(0.05)) out.push_back(h.Text() + ": " + h.Text());
    if (h.Chance(0.03)) out.push_back("---");
  }
  std::string text;
  for (const auto& l : out) text += l + "\n";
  return text;
}

void ExpectOneLineNaming(const std::string& what, const std::string& source,
                         const std::string& input) {
  EXPECT_FALSE(what.empty()) << Show(input);
  EXPECT_EQ(what.find('\n'), std::string::npos)
      << "message: " << Show(what) << "\ninput: " << Show(input);
  EXPECT_NE(what.find(source), std::string::npos) << "message: " << Show(what);
}

TEST(Fuzz, HostileCaseFilesAreParsedOrRefusedWithAMessage) {
  Hostile h(20261216);
  constexpr int kFiles = 3000;
  int refused = 0, rows = 0, row_errors = 0;
  for (int i = 0; i < kFiles; ++i) {
    const std::string text = CaseText(h, 6);
    const auto t0 = std::chrono::steady_clock::now();
    try {
      const CaseFile f = ParseCases(text, "fuzz.csv");
      for (const Case& c : f.cases) {
        ++rows;
        const JumpRequest& r = c.request;
        for (double x : {r.ball_x, r.ball_z, r.ball_vx, r.ball_vz, r.target_x, r.target_z})
          ASSERT_TRUE(std::isfinite(x)) << Show(text);
        EXPECT_EQ(CaseIdProblem(c.id), "") << Show(c.id);
        EXPECT_TRUE(c.latency_ms == -1.0 || (c.latency_ms >= 0.0 && c.latency_ms <= 20.0));
        EXPECT_TRUE(c.seed == -1 || (c.seed >= 0 && c.seed <= 1000000000));
      }
      for (const CaseError& e : f.errors) {
        ++row_errors;
        EXPECT_GT(e.line, 0);
        EXPECT_FALSE(e.message.empty()) << Show(text);
        EXPECT_EQ(e.message.find('\n'), std::string::npos) << Show(e.message);
      }
    } catch (const UsageError& e) {
      ++refused;
      ExpectOneLineNaming(e.what(), "fuzz.csv", text);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "unexpected exception " << e.what() << " on " << Show(text);
    }
    ASSERT_LT(Seconds(t0), kHangBound) << Show(text);
  }
  // The generator reached every outcome.
  std::printf("case files: %d, %d refused, %d rows read, %d row errors\n", kFiles, refused, rows,
              row_errors);
  EXPECT_GT(refused, 100);
  EXPECT_GT(rows, 500);
  EXPECT_GT(row_errors, 1000);
}

TEST(Fuzz, HostileYamlFilesLoadOrAreRefusedWithAMessage) {
  std::vector<std::string> lines;
  {
    std::istringstream s(DumpConfig(LoadConfigOrDefault("")));
    for (std::string l; std::getline(s, l);) lines.push_back(l);
  }
  Hostile h(7);
  constexpr int kFiles = 3000;
  int refused = 0, loaded = 0;
  for (int i = 0; i < kFiles; ++i) {
    const std::string text = YamlText(h, lines);
    const auto t0 = std::chrono::steady_clock::now();
    try {
      const Config c = LoadConfigFromString(text, "fuzz.yaml");
      ++loaded;
      // What loads is a valid configuration: its dump loads back to the same dump.
      const std::string dump = DumpConfig(c);
      EXPECT_EQ(DumpConfig(LoadConfigFromString(dump, "dump")), dump) << Show(text);
    } catch (const ConfigError& e) {
      ++refused;
      ExpectOneLineNaming(e.what(), "fuzz.yaml", text);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "unexpected exception " << e.what() << " on " << Show(text);
    }
    ASSERT_LT(Seconds(t0), kHangBound) << Show(text);
  }
  std::printf("yaml: %d files, %d refused, %d loaded\n", kFiles, refused, loaded);
  EXPECT_GT(refused, 1000);
  EXPECT_GT(loaded, 50);
}

// Runs bbq::app::Main in-process with stdout and stderr captured (through a file: the verbs
// print with printf and iostreams alike), in the working folder `cwd`.
struct MainResult {
  int status = -1;
  std::string out, err;
  double seconds = 0.0;
};

std::string ReadFile(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

MainResult RunMain(const std::vector<std::string>& args, const fs::path& cwd,
                   const fs::path& capture) {
  std::vector<std::string> argv_store = {"bbq"};
  argv_store.insert(argv_store.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_store) argv.push_back(a.data());
  argv.push_back(nullptr);
  const fs::path out_file = capture / "stdout", err_file = capture / "stderr";
  std::fflush(stdout);
  std::fflush(stderr);
  std::cout.flush();
  std::cerr.flush();
  const int saved_out = dup(1), saved_err = dup(2);
  const int fo = open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int fe = open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  dup2(fo, 1);
  dup2(fe, 2);
  close(fo);
  close(fe);
  const fs::path here = fs::current_path();
  fs::current_path(cwd);
  MainResult r;
  const auto t0 = std::chrono::steady_clock::now();
  r.status = app::Main(static_cast<int>(argv_store.size()), argv.data(), "bbq fuzz");
  r.seconds = Seconds(t0);
  std::cout.flush();
  std::cerr.flush();
  std::fflush(stdout);
  std::fflush(stderr);
  fs::current_path(here);
  dup2(saved_out, 1);
  dup2(saved_err, 2);
  close(saved_out);
  close(saved_err);
  r.out = ReadFile(out_file);
  r.err = ReadFile(err_file);
  return r;
}

std::string ShowArgs(const std::vector<std::string>& args) {
  std::string s = "bbq";
  for (const auto& a : args) s += " [" + Show(a) + "]";
  return s;
}

// Files (not folders) under `root`, recursively, as paths.
std::vector<fs::path> FilesUnder(const fs::path& root) {
  std::vector<fs::path> files;
  if (!fs::exists(root)) return files;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator();
       ++it)
    if (!it->is_directory()) files.push_back(it->path());
  return files;
}

// Lexically (no file system access: a name may be too long for the system): p is root or in it.
bool Under(const fs::path& p, const fs::path& root) {
  const fs::path rel = p.lexically_normal().lexically_relative(root.lexically_normal());
  return !rel.empty() && *rel.begin() != "..";
}

TEST(Fuzz, HostileCommandLinesRunOrAreRefusedAndWriteOnlyWhereTheyAreTold) {
  // `bbq batch` runs its episodes in worker processes of the bbq program; in-process here,
  // the program is the built bbq, not this test executable.
  setenv("BBQ_BATCH_WORKER", BBQ_BIN_DIR "/bbq", 1);
  const fs::path top = fs::temp_directory_path() / ("bbq_fuzz_cli_" + std::to_string(getpid()));
  fs::remove_all(top);
  const fs::path box = top / "box", work = box / "work", in = box / "in", capture = top / "cap";
  for (const auto& d : {work, in, capture}) fs::create_directories(d);
  // Inputs: a small valid config (short episodes), refused configs, case files.
  std::vector<std::string> lines;
  {
    std::istringstream s(DumpConfig(LoadConfigOrDefault("")));
    for (std::string l; std::getline(s, l);) lines.push_back(l);
  }
  Hostile h(42), hb(43);
  // Input paths as given on the command line, relative to the working folder.
  std::ofstream(in / "small.yaml") << "sim:\n  duration: 0.1\n";
  std::ofstream(in / "empty.yaml") << "";
  std::vector<std::string> configs = {"../in/small.yaml", "../in/missing.yaml", "../in",
                                      "../in/empty.yaml"};
  for (int i = 0, made = 0; made < 20 && i < 1000; ++i) {
    const std::string text = YamlText(h, lines);
    try {
      LoadConfigFromString(text, "x");
    } catch (const ConfigError&) {  // keep only the ones that must be refused
      const std::string name = "../in/bad" + std::to_string(made++) + ".yaml";
      std::ofstream(work / name, std::ios::binary) << text;
      configs.push_back(name);
    }
  }
  // One case file that runs (so batches reach their worker processes), then hostile ones.
  std::ofstream(in / "good.csv") << "id,ball_x,ball_z,target_x\nc1,0,1.56,1.0\nc2,0,1.56,0.8\n";
  std::vector<std::string> cases = {"../in/missing.csv", "../in"};
  for (int i = 0; i < 20; ++i) {
    const std::string name = "../in/cases" + std::to_string(i) + ".csv";
    std::ofstream(work / name, std::ios::binary) << CaseText(h, 2);
    cases.push_back(name);
  }
  const std::vector<std::string> balls = {"0,1.56", "0.25,1.7,0.1,0", "0.4,1.56"};
  const std::vector<std::string> targets = {"1", "1.2,0.1", "0.8"};

  auto value = [&](double p_valid, const std::vector<std::string>& valid) {
    return h.Chance(p_valid) ? h.Pick(valid) : (h.Chance(0.5) ? h.Number() : h.Text());
  };
  constexpr int kCommandLines = 1200;
  int refused = 0, ran = 0, failed = 0, batches = 0;
  for (int i = 0; i < kCommandLines; ++i) {
    std::vector<std::string> args;
    std::vector<fs::path> allowed = {in};  // where files may appear (besides the captures)
    const int verb = h.Int(0, 10);
    auto out_flag = [&](const char* flag) {
      // A named output: hostile names, but none that climbs out of the test's folder (an
      // absolute path or ../.. would be the user's choice of a folder elsewhere).
      std::string o = h.Chance(0.8) ? h.OutPath() : h.Text();
      if (o.empty() || o[0] == '/' || o.find("..") != std::string::npos) o = "out/" + o;
      args.insert(args.end(), {flag, o});
      allowed.push_back(work / o);
    };
    if (verb <= 2) {  // plan
      args = {"plan"};
      if (h.Chance(0.9)) args.insert(args.end(), {"--ball", value(0.3, balls)});
      if (h.Chance(0.9)) args.insert(args.end(), {"--target", value(0.4, targets)});
      if (h.Chance(0.2)) args.insert(args.end(), {"--solver", value(0.5, {"fast", "ipopt"})});
      if (h.Chance(0.3)) args.insert(args.end(), {"--config", h.Pick(configs)});
      if (h.Chance(0.15)) {
        args.insert(args.end(), {"--cases", h.Pick(cases)});
        out_flag("--out");
      }
      if (h.Chance(0.5)) args.push_back("--quiet");
    } else if (verb <= 5) {  // sim: always a duration flag (valid ones short)
      args = {"sim", "--duration", value(0.35, {"0.02", "0.05"})};
      if (h.Chance(0.9)) args.insert(args.end(), {"--ball", value(0.4, balls)});
      if (h.Chance(0.9)) args.insert(args.end(), {"--target", value(0.5, targets)});
      if (h.Chance(0.3)) args.insert(args.end(), {"--latency-ms", value(0.3, {"0", "8"})});
      if (h.Chance(0.3)) args.insert(args.end(), {"--seed", value(0.3, {"3"})});
      if (h.Chance(0.3)) args.insert(args.end(), {"--config", h.Pick(configs)});
      if (h.Chance(0.05)) args.push_back("--video");
      if (h.Chance(0.9))
        out_flag("--out");
      else
        allowed.push_back(work / "out/sim");  // its default
    } else if (verb == 6) {                   // batch: short episodes or a refused config
      const std::string picked = h.Pick(cases);
      args = {"batch", "--cases", hb.Chance(0.3) ? "../in/good.csv" : picked, "--config",
              h.Chance(0.4) ? "../in/small.yaml" : h.Pick(configs)};
      if (h.Chance(0.5)) args.insert(args.end(), {"--jobs", value(0.4, {"1", "2"})});
      if (h.Chance(0.95)) out_flag("--out");
      // The batch's newer options and `bbq merge` draw from their own generator (hb), so the
      // command lines of the other verbs stay those of earlier versions of this test.
      auto hvalue = [&](double p_valid, const std::vector<std::string>& valid) {
        return hb.Chance(p_valid) ? hb.Pick(valid) : (hb.Chance(0.5) ? hb.Number() : hb.Text());
      };
      if (hb.Chance(0.2)) args.insert(args.end(), {"--shard", hvalue(0.4, {"1/1", "1/2", "2/2"})});
      if (hb.Chance(0.2)) args.insert(args.end(), {"--case-timeout", hvalue(0.4, {"30", "60"})});
      if (hb.Chance(0.1)) args.push_back("--logs");
      if (hb.Chance(0.05)) args.push_back("--plots");
      if (hb.Chance(0.2)) args.push_back("--fresh");
      if (hb.Chance(0.15)) {  // merge instead: of folders that are no shards
        args = {"merge"};
        if (hb.Chance(0.9)) {
          const std::string o = hb.OutPath();
          args.insert(args.end(), {"--out", o});
          allowed.push_back(work / o);
        }
        for (int k = hb.Int(0, 3); k > 0; --k)
          args.push_back(hb.Chance(0.5) ? hb.Pick(std::vector<std::string>{"../in", "../in/missing",
                                                                           "out", "."})
                                        : hb.Text());
      }
    } else if (verb == 7) {  // config
      args = {"config"};
      if (h.Chance(0.8)) args.insert(args.end(), {"--config", h.Pick(configs)});
    } else if (verb == 8) {  // bench: the planner on a 1-case grid, mpc only with a bad flag
      if (h.Chance(0.5)) {
        args = {"bench", "planner", "--per-axis", value(0.3, {"1"})};
        if (h.Chance(0.3)) args.insert(args.end(), {"--solver", value(0.3, {"fast"})});
        if (h.Chance(0.2)) args.insert(args.end(), {"--grid", value(0.3, {"paper"})});
        if (h.Chance(0.9))
          out_flag("--out");
        else
          allowed.push_back(work / "runs/bench_planner");
      } else {
        args = {
            "bench", "mpc",
            h.Pick(std::vector<std::string>{"--qps", "--horizon", "--repeats", "--seed", "--rate"}),
            h.Chance(0.5) ? h.Text() : "-1"};
        out_flag("--out");
      }
    } else if (verb == 9) {  // cases: a small grid or a few random cases
      if (h.Chance(0.5)) {
        args = {"cases", "grid", "--per-axis", value(0.4, {"1", "2"})};
      } else {
        args = {"cases", "random", "--count", value(0.4, {"1", "7"})};
        if (h.Chance(0.5)) args.insert(args.end(), {"--seed", value(0.5, {"3"})});
      }
      if (h.Chance(0.3)) args.insert(args.end(), {"--latency-ms", value(0.4, {"0", "8"})});
      if (h.Chance(0.3)) args.insert(args.end(), {"--first-seed", value(0.4, {"5"})});
      if (h.Chance(0.9)) out_flag("--out");
    } else {  // junk
      for (int k = h.Int(0, 6); k > 0; --k)
        args.push_back(h.Chance(0.3) ? "--" + h.Text() : h.Text());
    }
    if (h.Chance(0.05)) args.push_back(h.Text());  // a stray argument

    const MainResult r = RunMain(args, work, capture);
    ASSERT_LT(r.seconds, kHangBound) << ShowArgs(args);
    ASSERT_TRUE(r.status >= 0 && r.status <= 3)
        << "exit " << r.status << " (internal error) for " << ShowArgs(args) << "\n"
        << r.err;
    if (r.status == kExitUsage || r.status == kExitIo) {
      ++refused;
      EXPECT_FALSE(r.err.empty()) << "refused without a message: " << ShowArgs(args);
    } else {
      ++ran;
      failed += r.status == kExitFailed;
      batches += !args.empty() && args[0] == "batch";  // its episodes ran in worker processes
    }
    // Nothing outside what the command line named; no temporaries; no shell ever ran.
    for (const fs::path& f : FilesUnder(top)) {
      if (Under(f, capture)) continue;
      bool ok = false;
      for (const fs::path& a : allowed) ok |= Under(f, a);
      EXPECT_TRUE(ok) << "wrote " << Show(f.string()) << " for " << ShowArgs(args);
      EXPECT_EQ(f.filename().string().find(".tmp-"), std::string::npos)
          << "temporary left: " << Show(f.string()) << " for " << ShowArgs(args);
      ASSERT_NE(f.filename(), "PWNED") << "a shell ran for " << ShowArgs(args);
    }
    // Start the next command line from a clean working folder.
    fs::remove_all(work);
    fs::create_directories(work);
  }
  std::printf("command lines: %d, %d refused (exit 2/3), %d ran (%d of them exit 1, %d batches)\n",
              kCommandLines, refused, ran, failed, batches);
  EXPECT_GT(batches, 2);
  EXPECT_GT(refused, 600);
  EXPECT_GT(ran, 50);
  EXPECT_GT(failed, 5);
  fs::remove_all(top);
}

}  // namespace
}  // namespace bbq
