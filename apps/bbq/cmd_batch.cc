// bbq batch --cases CASES.csv --out DIR [--jobs N] [--config FILE] [--shard K/N]
//           [--case-timeout S] [--logs] [--plots] [--fresh]
// Many closed-loop episodes, one per row of CASES.csv (DESIGN.md §7, README "Batch").
//
// Isolation. The episodes run in worker processes (this executable's hidden `batch-worker`
// verb, started with an argument vector: io/process.h), N at a time; each worker runs a stream
// of cases it reads from its stdin and answers each with one line on its stdout, "ready" once
// its config is loaded, then "done <index> <summary JSON>" after the case's summary.json is
// written. A worker that dies during a case (a signal, or an exit before the case's answer)
// makes that case "crashed"; one that runs a case longer than --case-timeout (wall time) is
// killed and the case is "timed_out"; either way the case's summary.json says so, a new
// worker is started and the batch goes on. A worker dies with the batch (PR_SET_PDEATHSIG).
//
// Resumable. Each case's DIR/<id>/summary.json is written atomically when the case ends, with
// the case's key (digest of the effective config, the case row and the output mode); a re-run
// into DIR skips every case whose summary.json carries its current key. DIR/manifest.json keeps
// the digests of the config and of the case set and the shard and output mode: a re-run with
// another config, shard or mode is a usage error unless --fresh, which starts over (the
// earlier run's files are removed first, io/run_folder.h). An interrupted batch (SIGINT,
// SIGTERM, SIGHUP; or kill -9, which takes the workers with it) loses the cases in flight
// only; it exits 128 + the signal without results.csv.
//
// Monte-Carlo mode: a case writes only DIR/<id>/summary.json; --logs adds log.csv, --plots
// (implies --logs) the plots of `bbq sim`.
//
// When every case has ended: DIR/results.csv and DIR/summary.json (system/batch_results.h, no
// times: a sharded run merged by `bbq merge` gives the same bytes) and DIR/throughput.json
// (wall time, episodes/s, CPU per episode and per simulated second, parallel efficiency),
// also printed. Broken rows and refused requests are skipped rows of results.csv. Per-row
// `latency_ms` and `seed` override the config; with randomize on, a row without a seed gets
// sim.seed + its line (each row its own truth; the summary records the seed used). --shard K/N runs
// the rows i (0-based, file order, skipped rows included) with i mod N = K - 1. Exit status 0 if
// every row ran and succeeded, 1 if not, 128 + signal if interrupted, else as main.cc.
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "apps/bbq/args.h"
#include "apps/bbq/commands.h"
#include "apps/bbq/progress.h"
#include "bbq/io/atomic_file.h"
#include "bbq/io/episode_plots.h"
#include "bbq/io/errors.h"
#include "bbq/io/process.h"
#include "bbq/io/run_folder.h"
#include "bbq/io/text_file.h"
#include "bbq/model/cpu_clock.h"
#include "bbq/system/batch_results.h"
#include "bbq/system/cases.h"
#include "bbq/system/closed_loop.h"
#include "bbq/system/config.h"
#include "bbq/system/setups.h"

namespace bbq::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr int kMaxJobs = 64;
constexpr double kDefaultCaseTimeout = 300.0;  // s of wall time per case
constexpr const char* kManifestFormat = "bbq batch manifest 1";

struct BatchOptions {
  std::string cases, out, config;
  // Numeric options as given (apps/bbq/args.h).
  std::optional<std::string> jobs, case_timeout, shard;
  bool logs = false, plots = false, fresh = false;
};

struct WorkerOptions {
  std::string out, config, config_digest;
  bool logs = false, plots = false;
};

template <class J>
std::string Dump(const J& j, int indent = -1) {
  return j.dump(indent, ' ', false, J::error_handler_t::replace);
}

double ChildrenCpuSeconds() {
  rusage ru{};
  getrusage(RUSAGE_CHILDREN, &ru);
  return ru.ru_utime.tv_sec + 1e-6 * ru.ru_utime.tv_usec + ru.ru_stime.tv_sec +
         1e-6 * ru.ru_stime.tv_usec;
}

// The key of a case's result: a finished case is skipped by a re-run only if its summary.json
// carries the key of the same config, row and output mode.
std::string CaseKey(const std::string& config_digest, const Case& c, bool logs, bool plots) {
  return Digest(config_digest + "|" + CaseCanonical(c) + "|logs=" + (logs ? "1" : "0") +
                "|plots=" + (plots ? "1" : "0"));
}

// --- the worker ----------------------------------------------------------------------------

// A case as the batch sends it to a worker: one line of JSON (doubles read back exactly, like
// the worker's "done" answer).
std::string CaseLine(size_t index, const Case& c, const std::string& key) {
  const JumpRequest& r = c.request;
  const json j = {{"index", index},
                  {"id", c.id},
                  {"line", c.line},
                  {"ball", {r.ball_x, r.ball_z, r.ball_vx, r.ball_vz}},
                  {"target", {r.target_x, r.target_z}},
                  {"lateral", {r.ball_y, r.ball_vy, r.target_y}},
                  {"latency_ms", c.latency_ms},
                  {"seed", c.seed},
                  {"key", key}};
  return Dump(j) + "\n";
}

bool ParseCaseLine(const std::string& line, size_t* index, Case* c, std::string* key) {
  try {
    const json j = json::parse(line);
    *index = j.at("index").get<size_t>();
    c->id = j.at("id").get<std::string>();
    c->line = j.at("line").get<int>();
    const auto ball = j.at("ball").get<std::vector<double>>();
    const auto target = j.at("target").get<std::vector<double>>();
    const auto lateral = j.at("lateral").get<std::vector<double>>();
    if (ball.size() != 4 || target.size() != 2 || lateral.size() != 3) return false;
    c->request.ball_y = lateral[0], c->request.ball_vy = lateral[1];
    c->request.target_y = lateral[2];
    c->request.ball_x = ball[0], c->request.ball_z = ball[1];
    c->request.ball_vx = ball[2], c->request.ball_vz = ball[3];
    c->request.target_x = target[0], c->request.target_z = target[1];
    c->latency_ms = j.at("latency_ms").get<double>();
    c->seed = j.at("seed").get<int>();
    *key = j.at("key").get<std::string>();
  } catch (const json::exception&) {
    return false;
  }
  return true;
}

// One case's episode into `dir`; returns its summary. Throws on anything that keeps the
// episode from running or an asked-for log from being written; a plot gnuplot cannot make is
// noted in the summary (`plots_error`).
json RunCase(const Case& c, const Config& base, const fs::path& dir, const WorkerOptions& o) {
  Config config = base;
  // Given per-row values were range-checked when the file was read (system/cases.h).
  if (c.latency_ms >= 0) config.sim.latency_ms = c.latency_ms;
  if (c.seed >= 0) config.sim.seed = c.seed;  // given, or derived by RunBatch
  EpisodeSpec spec;
  spec.ball_xz = {c.request.ball_x, c.request.ball_z};
  spec.ball_v_xz = {c.request.ball_vx, c.request.ball_vz};
  spec.target_xz = {c.request.target_x, c.request.target_z};
  spec.ball_y = c.request.ball_y;
  spec.ball_vy = c.request.ball_vy;
  spec.target_y = c.request.target_y;
  std::error_code ec;
  if (fs::is_symlink(fs::symlink_status(dir, ec)))
    throw IoError(dir.string() +
                  " is a symbolic link; a case folder must be a real folder "
                  "inside --out");
  // A case that runs again replaces its earlier files (a log of an earlier --logs run).
  PrepareRunFolder(dir, EpisodeFileNames(), {});
  Simulation sim(SimSetupOf(config));
  sim.SetTargetMarker({spec.target_xz.x(), spec.target_y, spec.target_xz.y()});
  Plan plan;
  json summary;
  if (o.logs || o.plots) {
    AtomicFile log(dir / "log.csv");
    summary = RunClosedLoopEpisode(config, sim, spec, &log.stream(), {}, &plan);
    log.Commit();
  } else {
    summary = RunClosedLoopEpisode(config, sim, spec, nullptr, {}, &plan);
  }
  if (o.plots) {
    try {
      RenderEpisodePlots(dir.string(), &plan, config.sim.release_time);
    } catch (const StartError& e) {
      summary["plots_error"] = e.what();
    } catch (const IoError&) {
      throw;
    } catch (const std::exception& e) {
      summary["plots_error"] = e.what();
    }
  }
  return summary;
}

bool WriteAllFd(int fd, const std::string& s) {
  const char* p = s.data();
  size_t n = s.size();
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= static_cast<size_t>(w);
  }
  return true;
}

int RunWorker(const WorkerOptions& o) {
  // The worker dies with the batch (kill -9 of the batch leaves no episode running).
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (getppid() == 1) return kExitFailed;
  // The answers go on a private copy of stdout; anything else printed goes to stderr.
  const int answers = dup(STDOUT_FILENO);
  if (answers < 0 || dup2(STDERR_FILENO, STDOUT_FILENO) < 0) return kExitIo;
  const Config base = LoadVerbConfig(o.config);
  if (Digest(DumpConfig(base)) != o.config_digest) {
    std::cerr << "bbq batch: the config " << (o.config.empty() ? "(default)" : o.config)
              << " changed while the batch ran; start the batch again\n";
    return kExitUsage;
  }
  if (!WriteAllFd(answers, "ready\n")) return kExitIo;
  const fs::path out(o.out);
  for (std::string line; std::getline(std::cin, line);) {
    size_t index = 0;
    Case c;
    std::string key;
    if (!ParseCaseLine(line, &index, &c, &key)) {
      std::cerr << "bbq batch-worker: unreadable case line\n";
      return kExitInternal;
    }
    const double cpu0 = ProcessCpuSeconds();
    const auto t0 = Clock::now();
    const fs::path dir = out / c.id;  // a checked id: one folder inside --out
    json summary;
    // Whatever a case throws makes it an error summary (failure_cause left unknown).
    try {
      summary = RunCase(c, base, dir, o);
    } catch (const std::exception& e) {
      summary = {{"error", e.what()}, {"success", false}};
    }
    summary["id"] = c.id;
    summary["line"] = c.line;
    summary["case_key"] = key;
    summary["case_cpu_s"] = ProcessCpuSeconds() - cpu0;
    summary["case_wall_s"] = std::chrono::duration<double>(Clock::now() - t0).count();
    try {
      std::error_code ec;  // no summary.json where RunCase refused the folder (a link)
      if (fs::is_directory(fs::symlink_status(dir, ec)))
        WriteFileAtomic(dir / "summary.json", Dump(summary, 2) + "\n");
    } catch (const std::exception& e) {
      summary = {{"error", e.what()}, {"success", false}, {"id", c.id}, {"line", c.line}};
    }
    // The answer without the plan's trajectory (the batch keeps only the result row).
    summary.erase("plan");
    if (!WriteAllFd(answers, "done " + std::to_string(index) + " " + Dump(summary) + "\n"))
      return kExitIo;
  }
  return kExitOk;
}

// --- the batch -----------------------------------------------------------------------------

volatile sig_atomic_t g_stop_signal = 0;
extern "C" void OnStopSignal(int sig) {
  g_stop_signal = sig;
}

// SIGINT, SIGTERM and SIGHUP stop the batch (no SA_RESTART: poll returns) while it lives.
class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = OnStopSignal;
    sigemptyset(&sa.sa_mask);
    for (int k = 0; k < 3; ++k) sigaction(kSignals[k], &sa, &old_[k]);
  }
  ~StopSignals() {
    for (int k = 0; k < 3; ++k) sigaction(kSignals[k], &old_[k], nullptr);
  }

 private:
  static constexpr int kSignals[3] = {SIGINT, SIGTERM, SIGHUP};
  struct sigaction old_[3];
};

// A signal that stops the batch rather than crashing a case when it ends a worker.
bool IsStopSignal(int sig) {
  return sig == SIGINT || sig == SIGTERM || sig == SIGHUP || sig == SIGQUIT;
}

// A row of the case set in file order: a case or a skipped row.
struct Row {
  int line = 0;
  bool is_case = false;
  Case c;
  CaseError skipped;
};

struct Worker {
  std::unique_ptr<Process> process;
  std::string buffer;  // answer text not yet ending in a newline
  bool ready = false;
  long current = -1;  // index into `todo` of the case in flight
  Clock::time_point deadline;
};

// "K/N" with 1 <= K <= N <= 100000.
void ParseShard(const std::optional<std::string>& text, int* k, int* n) {
  *k = *n = 1;
  if (!text) return;
  const std::string allowed = "K/N with integers 1 <= K <= N <= 100000";
  const size_t slash = text->find('/');
  if (slash == std::string::npos || text->find('/', slash + 1) != std::string::npos)
    RefuseValue("bbq batch: --shard", *text, allowed);
  try {
    *n = static_cast<int>(ParseInteger(text->substr(slash + 1), "bbq batch: --shard N", 1, 100000));
    *k = static_cast<int>(ParseInteger(text->substr(0, slash), "bbq batch: --shard K", 1, *n));
  } catch (const UsageError&) {
    RefuseValue("bbq batch: --shard", *text, allowed);
  }
}

std::string Describe(const std::string& what, int status) {
  if (status > 128)
    return what + " died by signal " + std::to_string(status - 128) + " (" +
           strsignal(status - 128) + ")";
  return what + " exited with status " + std::to_string(status);
}

int RunBatch(const BatchOptions& o) {
  const std::string verb = "bbq batch";
  const int jobs = static_cast<int>(IntegerOption(o.jobs, 1, 1, kMaxJobs, verb, "--jobs"));
  const double case_timeout =
      RealOption(o.case_timeout, kDefaultCaseTimeout, 1.0, 86400.0, verb, "--case-timeout", "s");
  int shard_k = 1, shard_n = 1;
  ParseShard(o.shard, &shard_k, &shard_n);
  const bool plots = o.plots, logs = o.logs || o.plots;
  const Config base = LoadVerbConfig(o.config);
  const std::string config_digest = Digest(DumpConfig(base));
  const CaseFile file = ReadCases(o.cases);
  for (const CaseError& e : file.errors)
    std::cerr << o.cases << ":" << e.line << ": skipped: " << e.message << "\n";
  if (file.cases.empty()) throw UsageError(o.cases + ": no usable case rows");

  // The case set in file order; a request the planner's check refuses is a skipped row.
  std::vector<Row> rows;
  const PlannerSetup setup = MakePlannerSetup(base);
  for (const Case& c : file.cases) {
    Row r;
    r.line = c.line;
    if (const std::string bad = ValidateRequest(c.request, setup); !bad.empty()) {
      r.skipped = {c.line, "invalid request: " + bad, c.id};
      std::cerr << o.cases << ":" << c.line << ": skipped: invalid request: " << bad << "\n";
    } else {
      r.is_case = true;
      r.c = c;
      if (c.seed < 0 && base.randomize.enabled) {
        // A randomised row without a seed gets its own, sim.seed + its line (fixed by the
        // file: the same in any shard), else every such row would share one truth. Set here,
        // so the case's key, the worker and results.csv all carry it.
        const long long span = static_cast<long long>(ConfigRange("sim.seed").hi) + 1;
        r.c.seed = static_cast<int>((base.sim.seed + static_cast<long long>(c.line)) % span);
      }
    }
    rows.push_back(r);
  }
  for (const CaseError& e : file.errors) {
    Row r;
    r.line = e.line;
    r.skipped = e;
    rows.push_back(r);
  }
  std::stable_sort(rows.begin(), rows.end(),
                   [](const Row& a, const Row& b) { return a.line < b.line; });
  std::string case_set;
  for (const Row& r : rows)
    case_set +=
        std::to_string(r.line) + ":" +
        (r.is_case ? CaseCanonical(r.c) : "skipped id=" + r.skipped.id + " " + r.skipped.message) +
        "\n";
  // This shard's rows, in file order.
  std::vector<const Row*> mine;
  for (size_t i = 0; i < rows.size(); ++i)
    if (static_cast<int>(i % shard_n) + 1 == shard_k) mine.push_back(&rows[i]);

  const fs::path out(o.out);
  const std::vector<fs::path> inputs = {o.cases, o.config, DefaultConfigPath()};
  const nlohmann::ordered_json manifest = {{"format", kManifestFormat},
                                           {"config_digest", config_digest},
                                           {"cases_digest", Digest(case_set)},
                                           {"rows", rows.size()},
                                           {"shard", {shard_k, shard_n}},
                                           {"shard_rows", mine.size()},
                                           {"logs", logs},
                                           {"plots", plots},
                                           {"cases_file", o.cases},
                                           {"config_file", o.config}};
  // Resume or start over.
  bool resume = false;
  std::error_code ec;
  if (!o.fresh && fs::is_regular_file(out / "manifest.json", ec)) {
    json old;
    try {
      old = json::parse(ReadTextFile((out / "manifest.json").string(), "batch manifest"));
    } catch (const json::exception&) {
      throw UsageError((out / "manifest.json").string() +
                       " is not a batch manifest; use --fresh to start over");
    }
    std::string differs;
    if (old.value("format", "") != kManifestFormat)
      differs = "a manifest of another version";
    else if (old.value("config_digest", "") != config_digest)
      differs = "another config";
    else if (old["shard"] != manifest["shard"])
      differs = "another --shard";
    else if (old.value("logs", false) != logs || old.value("plots", false) != plots)
      differs = "another output mode (--logs / --plots)";
    if (!differs.empty())
      throw UsageError(o.out + " holds a batch run with " + differs +
                       "; use --fresh to replace it, or another --out");
    resume = true;
  }
  if (resume) {
    PrepareRunFolder(out, BatchFileNames(), inputs);  // the batch's own files only
  } else {
    PrepareBatchFolder(out, BatchFileNames(), EpisodeFileNames(), inputs);
  }
  WriteFileAtomic(out / "manifest.json", Dump(manifest, 2) + "\n");

  // The finished cases (their summary carries the current key) and the ones to run.
  std::vector<ResultRow> results(mine.size());
  std::vector<size_t> todo;  // indices into `mine`
  std::vector<std::string> keys(mine.size());
  size_t resumed = 0;
  ReplanStats replans;  // of every case, resumed ones included
  for (size_t i = 0; i < mine.size(); ++i) {
    const Row& r = *mine[i];
    if (!r.is_case) {
      results[i] = SkippedResultRow(r.skipped);
      continue;
    }
    keys[i] = CaseKey(config_digest, r.c, logs, plots);
    const fs::path summary_path = out / r.c.id / "summary.json";
    if (resume && fs::is_regular_file(fs::symlink_status(summary_path, ec))) {
      try {
        const json s = json::parse(ReadTextFile(summary_path.string(), "case summary"));
        if (s.value("case_key", "") == keys[i]) {
          results[i] = CaseResultRow(r.c, s);
          replans.Add(s);
          ++resumed;
          continue;
        }
      } catch (const json::exception&) {  // unreadable: run the case again
      }
    }
    // An input is never an output (nor removed): the case folder's files, checked now.
    const fs::path dir = out / r.c.id;
    if (fs::is_directory(fs::symlink_status(dir, ec)))
      for (const std::string& name : EpisodeFileNames()) RefuseInputAsOutput(dir / name, inputs);
    todo.push_back(i);
  }
  if (resumed)
    std::fprintf(stderr, "%s: %zu of %zu cases already done in %s (skipped)\n", verb.c_str(),
                 resumed, resumed + todo.size(), o.out.c_str());

  // The episodes, in worker processes.
  const char* worker_exe = std::getenv("BBQ_BATCH_WORKER");
  std::vector<std::string> worker_argv = {worker_exe && *worker_exe ? worker_exe : "/proc/self/exe",
                                          "batch-worker",
                                          "--out",
                                          o.out,
                                          "--config-digest",
                                          config_digest};
  if (!o.config.empty()) worker_argv.insert(worker_argv.end(), {"--config", o.config});
  if (!RobotFlag().empty()) worker_argv.insert(worker_argv.end(), {"--robot", RobotFlag()});
  if (logs) worker_argv.push_back("--logs");
  if (plots) worker_argv.push_back("--plots");
  ProcessOptions popt;
  popt.stdin_pipe = true;
  popt.stdout_pipe = true;
  popt.err = Redirect::Inherit();

  const StopSignals stop_signals;
  const auto t_start = Clock::now();
  const double children_cpu0 = ChildrenCpuSeconds();
  Progress progress(verb, todo.size());
  std::vector<Worker> workers;
  size_t next = 0, finished = 0, started_workers = 0;
  double episode_cpu = 0.0, case_cpu = 0.0, sim_time = 0.0;
  int stop = 0;

  auto record = [&](size_t i, const json& summary) {
    results[i] = CaseResultRow(mine[i]->c, summary);
    replans.Add(summary);
    if (summary.contains("cpu_time_s") && summary["cpu_time_s"].is_number())
      episode_cpu += summary["cpu_time_s"].get<double>();
    if (summary.contains("sim_time") && summary["sim_time"].is_number())
      sim_time += summary["sim_time"].get<double>();
    if (summary.contains("case_cpu_s") && summary["case_cpu_s"].is_number())
      case_cpu += summary["case_cpu_s"].get<double>();
    ++finished;
    progress.Step();
  };
  // A case whose worker never answered: its own summary.json says why.
  auto record_lost = [&](size_t i, const std::string& cause, const std::string& message,
                         int signal) {
    const Case& c = mine[i]->c;
    const fs::path dir = out / c.id;
    json s = {{"id", c.id},
              {"line", c.line},
              {"case_key", keys[i]},
              {"success", false},
              {"failure_cause", cause},
              {"error", message},
              {"signal", signal ? json(signal) : json(nullptr)}};
    if (!fs::is_symlink(fs::symlink_status(dir, ec))) {
      PrepareRunFolder(dir, EpisodeFileNames(), inputs);  // the killed worker's partial files
      WriteFileAtomic(dir / "summary.json", Dump(s, 2) + "\n");
    }
    progress.Note(verb + ": case " + c.id + " (line " + std::to_string(c.line) + "): " + cause +
                  ": " + message);
    record(i, s);
  };
  auto assign = [&](Worker& w) {
    if (next >= todo.size()) {
      w.current = -1;
      return false;
    }
    w.current = static_cast<long>(next++);
    const size_t i = todo[w.current];
    const std::string line = CaseLine(i, mine[i]->c, keys[i]);
    w.deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                    std::chrono::duration<double>(case_timeout));
    w.process->Write(line.data(), line.size());  // a dead worker: seen as its EOF
    return true;
  };
  auto kill_all = [&] {
    for (Worker& w : workers) w.process->WaitFor(0.0);
    workers.clear();
  };

  while (finished < todo.size() && !stop) {
    // As many workers as there are cases left to hand out or in flight, up to --jobs.
    // (A worker that is ready holds a case: an idle one ends at once.)
    size_t starting = 0;
    for (const Worker& w : workers) starting += !w.ready;
    while (static_cast<int>(workers.size()) < jobs && starting < todo.size() - next) {
      Worker w;
      w.process = std::make_unique<Process>(worker_argv, popt);
      ++started_workers;
      ++starting;
      workers.push_back(std::move(w));
    }
    std::vector<pollfd> fds;
    for (const Worker& w : workers) fds.push_back({w.process->stdout_fd(), POLLIN, 0});
    auto wait = std::chrono::milliseconds(250);
    const auto now = Clock::now();
    for (const Worker& w : workers)
      if (w.current >= 0)
        wait = std::min(wait, std::chrono::duration_cast<std::chrono::milliseconds>(
                                  w.deadline - now + std::chrono::milliseconds(1)));
    const int r = poll(fds.data(), fds.size(), std::max<int>(0, static_cast<int>(wait.count())));
    if (g_stop_signal) {
      stop = g_stop_signal;
      break;
    }
    if (r < 0 && errno != EINTR) throw IoError(std::string("poll: ") + std::strerror(errno));
    std::vector<bool> dead(workers.size(), false);
    for (size_t k = 0; k < workers.size() && r > 0; ++k) {
      if (!(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      Worker& w = workers[k];
      char buf[1 << 16];
      const ssize_t n = ::read(fds[k].fd, buf, sizeof(buf));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        dead[k] = true;
        continue;
      }
      w.buffer.append(buf, static_cast<size_t>(n));
      for (size_t eol; (eol = w.buffer.find('\n')) != std::string::npos;) {
        const std::string line = w.buffer.substr(0, eol);
        w.buffer.erase(0, eol + 1);
        if (line == "ready" && !w.ready) {
          w.ready = true;
          assign(w);
          continue;
        }
        size_t index = 0;
        json summary;
        const size_t sp = line.find(' ', 5);
        bool ok = line.rfind("done ", 0) == 0 && sp != std::string::npos && w.current >= 0;
        if (ok) {
          try {
            index = std::stoull(line.substr(5, sp - 5));
            summary = json::parse(line.substr(sp + 1));
          } catch (const std::exception&) {
            ok = false;
          }
        }
        if (!ok || index != todo[w.current])
          throw std::runtime_error("bbq batch: a worker answered out of protocol: " +
                                   line.substr(0, 80));
        record(index, summary);
        if (!assign(w)) dead[k] = true;  // no work left: this worker ends
      }
    }
    // Deadlines: a case over its time is killed with its worker.
    const auto later = Clock::now();
    for (size_t k = 0; k < workers.size(); ++k) {
      Worker& w = workers[k];
      if (dead[k] || w.current < 0 || later < w.deadline) continue;
      w.process->WaitFor(0.0);
      record_lost(todo[w.current], "timed_out",
                  "the episode ran longer than --case-timeout " + FormatNumber(case_timeout) +
                      " s (wall time); its process was killed",
                  SIGKILL);
      w.current = -1;
      dead[k] = true;
    }
    // Workers that ended: idle ones we let go, or ones that died (with a case: crashed).
    for (size_t k = workers.size(); k-- > 0;) {
      if (!dead[k]) continue;
      Worker& w = workers[k];
      const int status = w.process->Wait();
      if (w.current >= 0) {
        if (status > 128 && IsStopSignal(status - 128)) {
          stop = status - 128;
        } else {
          record_lost(todo[w.current], "crashed",
                      Describe("the episode's process", status) + " during the episode",
                      status > 128 ? status - 128 : 0);
        }
      } else if (status > 128 && IsStopSignal(status - 128)) {
        stop = status - 128;
      } else if (!w.ready) {
        kill_all();
        throw IoError(Describe("bbq batch: a worker process (" + worker_argv[0] + ")", status) +
                      " before it was ready (see its message above)");
      }
      workers.erase(workers.begin() + static_cast<long>(k));
    }
  }
  if (stop) {
    kill_all();
    progress.Done();
    std::fprintf(stderr,
                 "%s: interrupted by signal %d (%s): %zu of %zu cases done and kept in %s; run "
                 "the same command again to go on\n",
                 verb.c_str(), stop, strsignal(stop), resumed + finished, resumed + todo.size(),
                 o.out.c_str());
    return 128 + stop;
  }
  workers.clear();
  progress.Done();
  const double wall = std::chrono::duration<double>(Clock::now() - t_start).count();
  const double worker_cpu = ChildrenCpuSeconds() - children_cpu0;

  WriteFileAtomic(out / "results.csv", ResultsCsv(results));
  const nlohmann::ordered_json summary = SummarizeResults(results);
  WriteFileAtomic(out / "summary.json", Dump(summary, 2) + "\n");
  const size_t n = finished;
  const int used = static_cast<int>(std::min<size_t>(jobs, std::max<size_t>(n, 1)));
  auto per = [](double a, double b) { return b > 0 ? json(a / b) : json(nullptr); };
  const nlohmann::ordered_json throughput = {
      {"jobs", jobs},
      {"workers_started", started_workers},
      {"episodes", n},
      {"episodes_resumed", resumed},
      {"wall_s", wall},
      {"episodes_per_s", per(n, wall)},
      {"episode_cpu_s", episode_cpu},
      {"case_cpu_s", case_cpu},
      {"worker_cpu_s", worker_cpu},
      {"parallel_efficiency", per(episode_cpu, used * wall)},
      {"cpu_per_episode_s", per(episode_cpu, n)},
      {"cpu_per_simulated_s", per(episode_cpu, sim_time)},
      {"overhead_cpu_per_case_s", per(worker_cpu - episode_cpu, n)},
      {"simulated_s", sim_time},
      {"replans", replans.Json()},
      {"definitions",
       "episode_cpu_s: the episodes' own CPU (summary cpu_time_s, the simulation loop); "
       "case_cpu_s: the workers' CPU per case (model load, episode, files); worker_cpu_s: all "
       "the worker processes' CPU (with their start); parallel_efficiency = episode_cpu_s / "
       "(workers used x wall_s), workers used = min(jobs, episodes)"}};
  WriteFileAtomic(out / "throughput.json", Dump(throughput, 2) + "\n");

  // One line per line of the summary's text, each with the verb.
  const std::string text = SummaryText(summary);
  for (size_t at = 0, nl; at < text.size(); at = nl + 1) {
    nl = std::min(text.find('\n', at), text.size());
    std::printf("%s: %s\n", verb.c_str(), text.substr(at, nl - at).c_str());
  }
  if (n > 0 && wall > 0 && sim_time > 0)  // the figures of throughput.json
    std::printf(
        "%s: %zu episodes in %.1f s wall (%.2f episodes/s, %d jobs), %.3f s CPU per episode "
        "(%.3f s per simulated s), parallel efficiency %.0f %%, overhead %.3f s CPU per case\n",
        verb.c_str(), n, wall, throughput["episodes_per_s"].get<double>(), jobs,
        throughput["cpu_per_episode_s"].get<double>(),
        throughput["cpu_per_simulated_s"].get<double>(),
        100 * throughput["parallel_efficiency"].get<double>(),
        throughput["overhead_cpu_per_case_s"].get<double>());
  if (replans.count() > 0) std::printf("%s: %s\n", verb.c_str(), replans.Text().c_str());
  std::printf("%s: wrote %s/results.csv, %s/summary.json, %s/throughput.json\n", verb.c_str(),
              o.out.c_str(), o.out.c_str(), o.out.c_str());
  return EveryRowSucceeded(summary) ? kExitOk : kExitFailed;
}

}  // namespace

void RegisterBatch(CLI::App& app) {
  auto o = std::make_shared<BatchOptions>();
  CLI::App* cmd = app.add_subcommand("batch", "run many closed-loop episodes from a case file");
  cmd->add_option("--cases", o->cases, "CASES.csv (DESIGN.md §7)")->required();
  cmd->add_option("--out", o->out, "output directory")->required();
  cmd->add_option(
         "--jobs", o->jobs,
         "episodes in parallel, an integer in [1, " + std::to_string(kMaxJobs) + "] (default: 1)")
      ->type_name("N");
  cmd->add_option("--config", o->config, "YAML file loaded on top of config/default.yaml");
  cmd->add_option("--shard", o->shard,
                  "run the K-th of N slices: rows i (0-based, file order) with i mod N = K-1")
      ->type_name("K/N");
  cmd->add_option("--case-timeout", o->case_timeout,
                  "wall time per case before it is killed (timed_out), [1, 86400] s (default: " +
                      FormatNumber(kDefaultCaseTimeout) + ")")
      ->type_name("S");
  cmd->add_flag("--logs", o->logs, "write each case's log.csv (default: summary.json only)");
  cmd->add_flag("--plots", o->plots, "write each case's log.csv and plots");
  cmd->add_flag("--fresh", o->fresh,
                "start over: replace an earlier run in --out instead of resuming it");
  Verbs().push_back({cmd, [o] { return RunBatch(*o); }});

  // The worker processes of `bbq batch` (hidden: not for people).
  auto w = std::make_shared<WorkerOptions>();
  CLI::App* wcmd = app.add_subcommand("batch-worker", "");
  wcmd->group("");
  wcmd->add_option("--out", w->out)->required();
  wcmd->add_option("--config", w->config);
  wcmd->add_option("--config-digest", w->config_digest)->required();
  wcmd->add_flag("--logs", w->logs);
  wcmd->add_flag("--plots", w->plots);
  Verbs().push_back({wcmd, [w] { return RunWorker(*w); }});
}

}  // namespace bbq::app
