// bbq batch --cases CASES.csv --out DIR [--jobs N] [--config FILE]
// Many closed-loop episodes (one per row of CASES.csv, DESIGN.md §7), N at a time. Each case
// writes DIR/<id>/log.csv, summary.json, trajectory.png and grf.png; the batch writes
// DIR/batch.csv (one line per case) and DIR/summary.json (counts and landing-error figures).
// Per-row `latency_ms` and `seed` override the config. Broken rows (a bad number, a bad or
// repeated id: io/cases.h) are reported, skipped and listed in batch.csv and summary.json as
// error rows, as is a case whose episode throws. Every file is written atomically inside DIR;
// a re-run into DIR first removes the files of an earlier run (io/run_folder.h). Exit status
// 0 if every row ran and succeeded, 1 if not, else as main.cc.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "apps/bbq/args.h"
#include "apps/bbq/commands.h"
#include "bbq/io/atomic_file.h"
#include "bbq/io/cases.h"
#include "bbq/io/config.h"
#include "bbq/io/episode_plots.h"
#include "bbq/io/errors.h"
#include "bbq/io/process.h"
#include "bbq/io/run_folder.h"
#include "bbq/sim/closed_loop.h"

namespace bbq::app {
namespace {

struct BatchOptions {
  std::string cases, out, config;
  std::optional<std::string> jobs;  // as given (apps/bbq/args.h); default 1
};

constexpr int kMaxJobs = 64;

double Num(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
}

// One CSV field (RFC 4180): quoted when it holds a comma, a quote or a line break.
std::string Csv(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

std::string Dump(const nlohmann::json& j, int indent = -1) {
  return j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

// One case's episode into `dir` (inside the batch folder): log.csv, the plots; returns the
// summary. Throws on anything that keeps the episode from running or its log from being
// written; a plot gnuplot cannot make is noted in the summary (`plots_error`).
nlohmann::json RunCase(const Case& c, const Config& base, const std::filesystem::path& dir,
                       std::mutex& io_mutex) {
  Config config = base;
  // Given per-row values were range-checked when the file was read (io/cases.h).
  if (c.latency_ms >= 0) config.sim.latency_ms = c.latency_ms;
  if (c.seed >= 0) config.sim.seed = c.seed;
  EpisodeSpec spec;
  spec.ball_xz = {c.request.ball_x, c.request.ball_z};
  spec.ball_v_xz = {c.request.ball_vx, c.request.ball_vz};
  spec.target_xz = {c.request.target_x, c.request.target_z};
  std::error_code ec;
  if (std::filesystem::is_symlink(std::filesystem::symlink_status(dir, ec)))
    throw IoError(dir.string() +
                  " is a symbolic link; a case folder must be a real folder "
                  "inside --out");
  EnsureFolder(dir);
  std::unique_ptr<Simulation> sim;
  {
    std::lock_guard<std::mutex> lock(io_mutex);
    sim = std::make_unique<Simulation>(config);
  }
  sim->SetTargetMarker({spec.target_xz.x(), 0.0, spec.target_xz.y()});
  AtomicFile log(dir / "log.csv");
  Plan plan;
  nlohmann::json summary = RunClosedLoopEpisode(*sim, spec, &log.stream(), {}, &plan);
  log.Commit();
  try {
    RenderEpisodePlots(dir.string(), &plan, config.sim.release_time);
  } catch (const StartError& e) {
    summary["plots_error"] = e.what();
  } catch (const IoError&) {
    throw;
  } catch (const std::exception& e) {
    summary["plots_error"] = e.what();
  }
  return summary;
}

int RunBatch(const BatchOptions& o) {
  const int jobs = static_cast<int>(IntegerOption(o.jobs, 1, 1, kMaxJobs, "bbq batch", "--jobs"));
  const Config base = LoadConfigOrDefault(o.config);
  const CaseFile file = ReadCases(o.cases);
  for (const CaseError& e : file.errors)
    std::cerr << o.cases << ":" << e.line << ": skipped: " << e.message << "\n";
  if (file.cases.empty()) throw UsageError(o.cases + ": no usable case rows");
  namespace fs = std::filesystem;
  const fs::path out(o.out);
  PrepareBatchFolder(out, BatchFileNames(), EpisodeFileNames(),
                     {o.cases, o.config, DefaultConfigPath()});

  const size_t n = file.cases.size();
  std::vector<nlohmann::json> results(n);
  std::atomic<size_t> next{0}, done{0};
  std::mutex io_mutex;  // MuJoCo's model loading and the progress lines
  // No exception leaves a worker: whatever a case throws makes it an error row.
  auto worker = [&] {
    for (size_t i = next++; i < n; i = next++) {
      const Case& c = file.cases[i];
      const fs::path dir = out / c.id;  // a checked id: one folder inside --out
      nlohmann::json summary;
      try {
        summary = RunCase(c, base, dir, io_mutex);
      } catch (const std::exception& e) {
        summary = {{"error", e.what()}, {"success", false}};
      } catch (...) {
        summary = {{"error", "unknown exception"}, {"success", false}};
      }
      summary["id"] = c.id;
      summary["line"] = c.line;
      try {
        std::error_code ec;  // no summary.json where RunCase refused the folder (a link)
        if (fs::is_directory(fs::symlink_status(dir, ec)))
          WriteFileAtomic(dir / "summary.json", Dump(summary, 2) + "\n");
      } catch (const std::exception& e) {
        summary = {{"error", e.what()}, {"success", false}, {"id", c.id}, {"line", c.line}};
      }
      results[i] = summary;
      std::lock_guard<std::mutex> lock(io_mutex);
      const size_t k = ++done;
      const double err = Num(summary, "landing_error_m");
      std::fprintf(stderr, "batch %zu/%zu  %-10s landing error %s  %s\n", k, n, c.id.c_str(),
                   std::isnan(err) ? "   -   " : (std::to_string(err).substr(0, 6) + " m").c_str(),
                   summary.contains("error") && summary["error"].is_string() ? "error"
                   : summary.value("success", false)                         ? "success"
                                                                             : "no success");
    }
  };
  std::vector<std::thread> pool;
  for (int j = 0; j < jobs; ++j) pool.emplace_back(worker);
  for (auto& t : pool) t.join();

  AtomicFile batch_csv(out / "batch.csv");
  std::ostream& csv = batch_csv.stream();
  csv << "id,ball_x,ball_z,ball_vx,ball_vz,target_x,target_z,latency_ms,seed,plan_status,hit,"
         "landing_x,landing_error_m,takeoff_position_error_m,takeoff_velocity_error_mps,"
         "upright_at_end,success,line,error\n";
  std::vector<double> errors;
  nlohmann::ordered_json error_rows = nlohmann::ordered_json::array();
  size_t successes = 0;
  for (size_t i = 0; i < n; ++i) {
    const Case& c = file.cases[i];
    const nlohmann::json& s = results[i];
    const double err = Num(s, "landing_error_m");
    if (!std::isnan(err)) errors.push_back(err);
    successes += s.value("success", false);
    const bool has_to = s.contains("takeoff_error") && s["takeoff_error"].is_object();
    const std::string error =
        s.contains("error") && s["error"].is_string() ? s["error"].get<std::string>() : "";
    if (!error.empty()) error_rows.push_back({{"id", c.id}, {"line", c.line}, {"message", error}});
    csv << c.id << "," << c.request.ball_x << "," << c.request.ball_z << "," << c.request.ball_vx
        << "," << c.request.ball_vz << "," << c.request.target_x << "," << c.request.target_z << ","
        << Num(s, "latency_ms") << "," << (s.contains("seed") ? s["seed"].dump() : "") << ","
        << s.value("plan_status", std::string("error")) << "," << s.value("hit", false) << ","
        << (s.contains("landing") && s["landing"].is_array() ? s["landing"][0].dump() : "") << ","
        << (std::isnan(err) ? "" : std::to_string(err)) << ","
        << (has_to ? s["takeoff_error"]["position_m"].dump() : "") << ","
        << (has_to ? s["takeoff_error"]["velocity_mps"].dump() : "") << ","
        << s.value("upright_at_end", false) << "," << s.value("success", false) << "," << c.line
        << "," << Csv(error) << "\n";
  }
  // The skipped rows: no numbers, plan_status "error", the reason.
  for (const CaseError& e : file.errors) {
    error_rows.push_back({{"id", e.id}, {"line", e.line}, {"message", e.message}});
    csv << Csv(e.id) << ",,,,,,,,,error,0,,,,,0,0," << e.line << "," << Csv(e.message) << "\n";
  }
  batch_csv.Commit();
  std::sort(errors.begin(), errors.end());
  nlohmann::ordered_json summary = {
      {"cases", n},
      {"skipped_rows", file.errors.size()},
      {"errors", error_rows},
      {"success", successes},
      {"landed", errors.size()},
      {"landing_error_m", errors.empty()
                              ? nlohmann::ordered_json(nullptr)
                              : nlohmann::ordered_json{{"median", errors[errors.size() / 2]},
                                                       {"max", errors.back()}}}};
  WriteFileAtomic(out / "summary.json", Dump(summary, 2) + "\n");
  std::printf("bbq batch: %zu cases, %zu successes, %zu landed", n, successes, errors.size());
  if (!errors.empty())
    std::printf(", landing error median %.3f m, max %.3f m", errors[errors.size() / 2],
                errors.back());
  if (!error_rows.empty()) std::printf(", %zu error rows", error_rows.size());
  std::printf("; wrote %s/batch.csv, %s/summary.json\n", o.out.c_str(), o.out.c_str());
  return successes == n && file.errors.empty() ? kExitOk : kExitFailed;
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
  Verbs().push_back({cmd, [o] { return RunBatch(*o); }});
}

}  // namespace bbq::app
