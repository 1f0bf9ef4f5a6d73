// bbq bench planner [--grid paper] [--warm] [--solver S|both] [--out DIR]
// The paper's 10^4-case planner test (§V-C-1): cold start from the paper's guess (with the
// retry policy) on every case, and with --warm each case again from a neighbouring case's
// solution. Writes DIR/summary.json, DIR/cases.jsonl and DIR/solve_time_hist.png.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <thread>

#include "apps/bbq/commands.h"
#include "apps/bbq/progress.h"
#include "bbq/io/config.h"
#include "bbq/io/plan_json.h"
#include "bbq/io/plot.h"

namespace bbq::app {
namespace {

struct BenchOptions {
  std::string grid = "paper", solver, out = "runs/bench_planner", config;
  bool warm = false;
  int per_axis = 10;
};

// The paper grid: ball x ∈ [0, 0.5], ball z ∈ [1.5, 2.0], target x ∈ [0.5, 1.5],
// target z ∈ [0, 0.5], n values per axis, endpoints included, ball at rest. Ordered as a
// snake (boustrophedon) so consecutive cases are one grid step apart: the warm start of case
// i uses the cold solution of case i − 1.
std::vector<JumpRequest> PaperGrid(int n) {
  auto at = [n](double lo, double hi, int i) { return n == 1 ? lo : lo + (hi - lo) * i / (n - 1); };
  std::vector<JumpRequest> grid;
  int idx[4] = {0, 0, 0, 0};
  const int total = n * n * n * n;
  for (int c = 0; c < total; ++c) {
    // Mixed-radix snake: digit d runs backwards when the sum of the higher digits is odd.
    int rest = c, digits[4];
    for (int d = 3; d >= 0; --d) {
      digits[d] = rest % n;
      rest /= n;
    }
    int parity = 0;
    for (int d = 0; d < 4; ++d) {
      idx[d] = (parity % 2) ? n - 1 - digits[d] : digits[d];
      parity += digits[d];
    }
    JumpRequest r;
    r.ball_x = at(0.0, 0.5, idx[0]);
    r.ball_z = at(1.5, 2.0, idx[1]);
    r.target_x = at(0.5, 1.5, idx[2]);
    r.target_z = at(0.0, 0.5, idx[3]);
    grid.push_back(r);
  }
  return grid;
}

struct Stats {
  double mean = 0, median = 0, p99 = 0, max = 0;
};

Stats Summarise(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  for (double x : v) s.mean += x / v.size();
  auto q = [&](double p) {
    const double pos = p * (v.size() - 1);
    const size_t i = static_cast<size_t>(pos);
    return i + 1 < v.size() ? v[i] + (pos - i) * (v[i + 1] - v[i]) : v.back();
  };
  s.median = q(0.5);
  s.p99 = q(0.99);
  s.max = v.back();
  return s;
}

nlohmann::ordered_json ToJson(const Stats& s) {
  return {{"mean", s.mean}, {"median", s.median}, {"p99", s.p99}, {"max", s.max}};
}

std::string CpuName() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

void Histogram(const std::string& dir, const std::vector<double>& cold,
               const std::vector<double>& warm, size_t cases, size_t solved) {
  constexpr double kBinMs = 1.0;
  const double top = *std::max_element(cold.begin(), cold.end());
  const int bins = static_cast<int>(top / kBinMs) + 1;
  PlotData d{"solve_time_hist", {"bin_centre_ms", "cold", "warm"}, {}};
  std::vector<double> hc(bins, 0), hw(bins, 0);
  for (double t : cold) hc[std::min(bins - 1, static_cast<int>(t / kBinMs))] += 1;
  for (double t : warm) hw[std::min(bins - 1, static_cast<int>(t / kBinMs))] += 1;
  for (int b = 0; b < bins; ++b) d.rows.push_back({(b + 0.5) * kBinMs, hc[b], hw[b]});
  char title[256];
  std::snprintf(title, sizeof title, "Planner solve time, %zu of %zu grid cases solved (IPOPT, exact Hessian)",
                solved, cases);
  std::string script =
      "set terminal pngcairo size 900,500 font ',11'\nset output 'solve_time_hist.png'\n"
      "set title '" + std::string(title) + "'\nset xlabel 'solve time [ms]'\n"
      "set xrange [0:*]\nset ylabel 'cases'\nset style fill solid 0.6 border -1\nset boxwidth " +
      std::to_string(kBinMs * 0.9) + "\nset grid ytics\nset key top right\n"
      "plot 'solve_time_hist.dat' using 1:2 with boxes lc rgb '#1f77b4' title 'cold start (paper guess + retries)'";
  if (!warm.empty())
    script += ", '' using 1:3 with boxes lc rgb '#ff7f0e' title 'warm start (neighbouring case)'";
  script += "\n";
  RenderPlot(dir, "solve_time_hist", script, {d});
}

int RunBenchPlanner(const BenchOptions& o) {
  if (o.grid != "paper") throw std::invalid_argument("--grid '" + o.grid + "': allowed: paper");
  Config config = LoadConfigOrDefault(o.config);
  if (!o.solver.empty()) config.planner.solver = o.solver;
  if (config.planner.solver != "ipopt")
    throw std::invalid_argument("--solver '" + config.planner.solver +
                                "': allowed: ipopt (the fast solver is not built yet)");
  const auto grid = PaperGrid(o.per_axis);
  JumpPlanner planner(MakePlannerSetup(config));
  std::filesystem::create_directories(o.out);
  std::ofstream cases_out(std::filesystem::path(o.out) / "cases.jsonl");

  std::vector<Plan> cold(grid.size());
  std::vector<double> cold_ms, warm_ms, cold_cpu, warm_cpu;
  size_t solved = 0, warm_solved = 0, retried = 0;
  Progress progress("bench planner (cold)", grid.size());
  for (size_t i = 0; i < grid.size(); ++i) {
    cold[i] = planner.Solve(grid[i]);
    const bool ok = cold[i].status == PlanStatus::kSolved;
    solved += ok;
    retried += cold[i].attempts > 1;
    if (ok) {
      cold_ms.push_back(cold[i].solve_ms);
      cold_cpu.push_back(cold[i].cpu_ms);
    }
    nlohmann::ordered_json j = {{"case", i},
                                {"ball", {grid[i].ball_x, grid[i].ball_z}},
                                {"target", {grid[i].target_x, grid[i].target_z}}};
    j.update(PlanToJson(cold[i], false));
    cases_out << j.dump() << "\n";
    progress.Step();
  }
  progress.Done();
  if (o.warm) {
    Progress wp("bench planner (warm)", grid.size() - 1);
    for (size_t i = 1; i < grid.size(); ++i) {
      const Plan& prev = cold[i - 1].status == PlanStatus::kSolved ? cold[i - 1] : cold[i];
      const Plan p = planner.SolveWarm(grid[i], prev);
      if (p.status == PlanStatus::kSolved) {
        ++warm_solved;
        warm_ms.push_back(p.solve_ms);
        warm_cpu.push_back(p.cpu_ms);
      }
      wp.Step();
    }
    wp.Done();
  }

  const Stats cs = Summarise(cold_ms), ws = Summarise(warm_ms);
  nlohmann::ordered_json ipopt = {{"cases", grid.size()},
                                  {"solved", solved},
                                  {"success_rate", double(solved) / grid.size()},
                                  {"retried", retried},
                                  {"solve_ms", ToJson(cs)},
                                  {"cpu_ms", ToJson(Summarise(cold_cpu))}};
  if (o.warm)
    ipopt["warm"] = {{"cases", grid.size() - 1},
                     {"solved", warm_solved},
                     {"success_rate", double(warm_solved) / (grid.size() - 1)},
                     {"solve_ms", ToJson(ws)},
                     {"cpu_ms", ToJson(Summarise(warm_cpu))}};
  nlohmann::ordered_json summary = ipopt;
  summary["solver"] = "ipopt";
  summary["grid"] = o.grid;
  summary["machine"] = {{"cpu", CpuName()}, {"cores", std::thread::hardware_concurrency()}};
  std::ofstream(std::filesystem::path(o.out) / "summary.json") << summary.dump(2) << "\n";
  Histogram(o.out, cold_ms, warm_ms, grid.size(), solved);

  std::printf("\nplanner bench: %zu cases (paper grid), solver ipopt, %s, %u cores\n",
              grid.size(), CpuName().c_str(), std::thread::hardware_concurrency());
  std::printf("%-28s %8s %9s %9s %9s %9s %9s\n", "", "solved", "rate", "mean ms", "median",
              "p99", "max");
  std::printf("%-28s %8zu %8.2f%% %9.2f %9.2f %9.2f %9.2f\n", "cold (paper guess+retries)",
              solved, 100.0 * solved / grid.size(), cs.mean, cs.median, cs.p99, cs.max);
  if (o.warm)
    std::printf("%-28s %8zu %8.2f%% %9.2f %9.2f %9.2f %9.2f\n", "warm (neighbouring case)",
                warm_solved, 100.0 * warm_solved / (grid.size() - 1), ws.mean, ws.median, ws.p99,
                ws.max);
  const Stats cc = Summarise(cold_cpu), wc = Summarise(warm_cpu);
  std::printf("%-28s %8s %9s %9.2f %9.2f %9.2f %9.2f\n", "  cold, thread CPU time", "", "",
              cc.mean, cc.median, cc.p99, cc.max);
  if (o.warm)
    std::printf("%-28s %8s %9s %9.2f %9.2f %9.2f %9.2f\n", "  warm, thread CPU time", "", "",
                wc.mean, wc.median, wc.p99, wc.max);
  std::printf("(times are elapsed ms per solve unless marked CPU; cold: %zu cases needed a retry)\nwrote %s/summary.json, cases.jsonl, solve_time_hist.png\n",
              retried, o.out.c_str());
  return 0;
}

}  // namespace

void RegisterBench(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "benchmarks: planner (10^4 grid), mpc (QP)");
  bench->require_subcommand(1);
  auto o = std::make_shared<BenchOptions>();
  CLI::App* cmd = bench->add_subcommand("planner", "the paper's 10^4-case planner test");
  cmd->add_option("--grid", o->grid, "case grid: paper");
  cmd->add_flag("--warm", o->warm, "also warm-start each case from its grid neighbour");
  cmd->add_option("--solver", o->solver, "ipopt");
  cmd->add_option("--out", o->out, "output directory")->capture_default_str();
  cmd->add_option("--config", o->config, "YAML file loaded on top of config/default.yaml");
  cmd->add_option("--per-axis", o->per_axis, "grid values per axis (paper: 10)")
      ->check(CLI::Range(1, 30))
      ->capture_default_str();
  Verbs().push_back({cmd, [o] { return RunBenchPlanner(*o); }});
  RegisterBenchMpc(bench);
}

}  // namespace bbq::app
