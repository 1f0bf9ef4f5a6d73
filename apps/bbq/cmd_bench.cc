// bbq bench planner [--grid paper] [--warm] [--solver S|both] [--out DIR]
// The paper's 10^4-case planner test (§V-C-1): cold start from the paper's guess (with the
// retry policy) on every case, and with --warm each case again from a neighbouring case's
// solution. Writes DIR/summary.json, DIR/cases.jsonl and DIR/solve_time_hist.png (each
// atomically; a re-run first removes them, io/run_folder.h). Exit status 0 once it ran.
// bbq bench planner --cases CASES.csv [--solver S] [--out DIR]
// Times each row's whole request (e.g. config/cases/infeasible.csv): per-status counts,
// median/p99/max elapsed and CPU ms, the worst case, each case's status and reason; writes
// DIR/summary.json and DIR/cases.jsonl (atomically, as above).
#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <thread>

#include "apps/bbq/args.h"
#include "apps/bbq/commands.h"
#include "apps/bbq/progress.h"
#include "bbq/control/phase_machine.h"
#include "bbq/io/atomic_file.h"
#include "bbq/io/errors.h"
#include "bbq/io/plan_json.h"
#include "bbq/io/plot.h"
#include "bbq/io/process.h"
#include "bbq/io/run_folder.h"
#include "bbq/model/cpu_clock.h"
#include "bbq/system/batch_results.h"
#include "bbq/system/case_sets.h"
#include "bbq/system/cases.h"
#include "bbq/system/config.h"
#include "bbq/system/setups.h"

namespace bbq::app {
namespace {

struct BenchOptions {
  std::string grid = "paper", out = "runs/bench_planner", config, cases;
  std::optional<std::string> solver, per_axis;  // as given (apps/bbq/args.h)
  bool warm = false;
};

constexpr int kPerAxisDefault = 10, kPerAxisMax = 30;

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
  if (cold.empty()) return;  // nothing solved: no histogram (the table says so)
  const double top = *std::max_element(cold.begin(), cold.end());
  const int bins = static_cast<int>(top / kBinMs) + 1;
  PlotData d{"solve_time_hist", {"bin_centre_ms", "cold", "warm"}, {}};
  std::vector<double> hc(bins, 0), hw(bins, 0);
  for (double t : cold) hc[std::min(bins - 1, static_cast<int>(t / kBinMs))] += 1;
  for (double t : warm) hw[std::min(bins - 1, static_cast<int>(t / kBinMs))] += 1;
  for (int b = 0; b < bins; ++b) d.rows.push_back({(b + 0.5) * kBinMs, hc[b], hw[b]});
  char title[256];
  std::snprintf(title, sizeof title,
                "Planner solve time, %zu of %zu grid cases solved (IPOPT, exact Hessian)", solved,
                cases);
  std::string script =
      "set terminal pngcairo size 900,500 font ',11'\nset output 'solve_time_hist.png'\n"
      "set title '" +
      std::string(title) +
      "'\nset xlabel 'solve time [ms]'\n"
      "set xrange [0:*]\nset ylabel 'cases'\nset style fill solid 0.6 border -1\nset boxwidth " +
      std::to_string(kBinMs * 0.9) +
      "\nset grid ytics\nset key top right\n"
      "plot 'solve_time_hist.dat' using 1:2 with boxes lc rgb '#1f77b4' title 'cold start (paper "
      "guess + retries)'";
  if (!warm.empty())
    script += ", '' using 1:3 with boxes lc rgb '#ff7f0e' title 'warm start (neighbouring case)'";
  script += "\n";
  RenderPlot(dir, "solve_time_hist", script, {d});
}

// Both solvers on the same cases: one histogram per solver and start, log-spaced bins so that
// sub-millisecond and 10 ms solves are both readable.
void HistogramBoth(const std::string& dir, const std::vector<std::string>& names,
                   const std::vector<std::vector<double>>& series, const std::string& title) {
  double lo = 1e300, hi = 0.0;
  for (const auto& v : series)
    for (double t : v) {
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
  if (hi <= 0.0) return;
  lo = std::max(lo, 1e-3);  // ms: the clock's resolution is far below this
  constexpr int kBinsPerDecade = 20;
  const double l0 = std::floor(std::log10(lo) * kBinsPerDecade) / kBinsPerDecade;
  const int bins = static_cast<int>(std::ceil((std::log10(hi) - l0) * kBinsPerDecade)) + 1;
  std::vector<std::string> cols = {"bin_centre_ms"};
  for (const auto& n : names) cols.push_back(n);
  PlotData d{"solve_time_hist", cols, {}};
  std::vector<std::vector<double>> h(series.size(), std::vector<double>(bins, 0.0));
  for (size_t s = 0; s < series.size(); ++s)
    for (double t : series[s]) {
      const int b = static_cast<int>((std::log10(std::max(t, lo)) - l0) * kBinsPerDecade);
      h[s][std::clamp(b, 0, bins - 1)] += 1;
    }
  for (int b = 0; b < bins; ++b) {
    std::vector<double> row = {std::pow(10.0, l0 + (b + 0.5) / kBinsPerDecade)};
    for (const auto& hs : h) row.push_back(hs[b]);
    d.rows.push_back(row);
  }
  static const char* kColours[] = {"#1f77b4", "#aec7e8", "#d62728", "#ff9896"};
  std::string script =
      "set terminal pngcairo size 1000,520 font ',11'\nset output 'solve_time_hist.png'\n"
      "set title '" +
      title +
      "'\nset xlabel 'elapsed solve time per solved case [ms] (log scale; thread CPU time in "
      "summary.json)'\n"
      "set logscale x\nset ylabel 'cases'\nset grid xtics ytics\nset key top right\n"
      "set style fill transparent solid 0.45 noborder\nplot ";
  for (size_t s = 0; s < names.size(); ++s)
    script += std::string(s ? ", " : "") +
              "'solve_time_hist.dat' using 1:" + std::to_string(s + 2) +
              " with steps lw 2 lc rgb '" + kColours[s % 4] + "' title '" + names[s] + "'";
  script += "\n";
  RenderPlot(dir, "solve_time_hist", script, {d});
}

// The planning-latency model (control.phases.planning_latency "modelled",
// control/phase_machine.h ModelledPlanningMs) against this machine: every plan of the bench,
// its work and its measured thread CPU.
struct CostSamples {
  std::vector<PlanWork> work;
  std::vector<double> cpu_ms;
  void Add(const Plan& p) {
    if (p.work.solves == 0) return;  // refused before any solver ran
    work.push_back(p.work);
    cpu_ms.push_back(p.cpu_ms);
  }
};

// This machine's costs: cpu ≈ a · runs + b · iterations by least squares over the plans of
// one solver (ipopt false: the plans without IPOPT iterations, true: those with no fast ones);
// NaN with fewer than 10 such plans.
Eigen::Vector2d FitCosts(const CostSamples& s, bool ipopt) {
  Eigen::Matrix2d ata = Eigen::Matrix2d::Zero();
  Eigen::Vector2d atb = Eigen::Vector2d::Zero();
  int n = 0;
  for (size_t i = 0; i < s.work.size(); ++i) {
    const PlanWork& w = s.work[i];
    if ((ipopt ? w.fast_iterations : w.ipopt_iterations) != 0) continue;
    const Eigen::Vector2d a = ipopt ? Eigen::Vector2d(w.ipopt_solves, w.ipopt_iterations)
                                    : Eigen::Vector2d(w.solves, w.fast_iterations);
    ata += a * a.transpose();
    atb += a * s.cpu_ms[i];
    ++n;
  }
  if (n < 10 || std::abs(ata.determinant()) < 1e-9)
    return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  return ata.ldlt().solve(atb);
}

nlohmann::ordered_json CostModelJson(const CostSamples& s, const PhaseParams& phases) {
  std::vector<double> ratio;
  for (size_t i = 0; i < s.work.size(); ++i)
    if (s.cpu_ms[i] > 0.0) ratio.push_back(ModelledPlanningMs(phases, s.work[i]) / s.cpu_ms[i]);
  std::sort(ratio.begin(), ratio.end());
  const double p1 = ratio.empty() ? 0.0 : Quantile(ratio, 0.01);  // system/batch_results.h
  const Eigen::Vector2d fast = FitCosts(s, false), ipopt = FitCosts(s, true);
  auto num = [](double x) { return std::isfinite(x) ? nlohmann::ordered_json(x) : nullptr; };
  return {{"plans", s.work.size()},
          {"configured_ms",
           {{"per_fast_solve", phases.cost_per_fast_solve_ms},
            {"per_ipopt_solve", phases.cost_per_ipopt_solve_ms},
            {"per_fast_iteration", phases.cost_per_fast_iteration_ms},
            {"per_ipopt_iteration", phases.cost_per_ipopt_iteration_ms}}},
          {"fitted_here_ms",
           {{"fast", {{"per_solve", num(fast[0])}, {"per_iteration", num(fast[1])}}},
            {"ipopt", {{"per_solve", num(ipopt[0])}, {"per_iteration", num(ipopt[1])}}}}},
          {"modelled_over_measured", ToJson(Summarise(ratio))},
          {"modelled_over_measured_p1", p1}};
}

// One solver over the grid: cold start on every case, and with --warm every case again from
// its grid neighbour's cold solution. A fast-solver case counts as solved only if the fast
// solver itself produced the plan (not IPOPT's fallback).
struct SolverRun {
  std::string solver;
  size_t cases = 0, solved = 0, retried = 0, fallback = 0, warm_solved = 0, warm_fallback = 0;
  std::vector<double> cold_ms, cold_cpu, warm_ms, warm_cpu, cold_iterations, warm_iterations;
};

SolverRun RunSolver(const std::string& solver, Config config, const std::vector<JumpRequest>& grid,
                    bool warm, std::ostream& cases_out, CostSamples* costs) {
  config.planner.solver = solver;
  config.planner.keep_clear = false;  // the paper's NLP; the keep-clear rule is KeepClearRun's
  JumpPlanner planner(MakePlannerSetup(config));
  SolverRun run;
  run.solver = solver;
  run.cases = grid.size();
  std::vector<Plan> cold(grid.size());
  auto own = [&](const Plan& p) { return p.status == PlanStatus::kSolved && p.solver == solver; };
  Progress progress("bench planner (" + solver + ", cold)", grid.size());
  for (size_t i = 0; i < grid.size(); ++i) {
    cold[i] = planner.Solve(grid[i]);
    costs->Add(cold[i]);
    const bool ok = own(cold[i]);
    run.solved += ok;
    run.fallback += cold[i].status == PlanStatus::kSolved && !ok;
    run.retried += ok && cold[i].attempts > 1;
    if (ok) {
      run.cold_ms.push_back(cold[i].solve_ms);
      run.cold_cpu.push_back(cold[i].cpu_ms);
      run.cold_iterations.push_back(cold[i].iterations);
    }
    nlohmann::ordered_json j = {{"case", i},
                                {"ball", {grid[i].ball_x, grid[i].ball_z}},
                                {"target", {grid[i].target_x, grid[i].target_z}},
                                {"run", solver}};
    j.update(PlanToJson(cold[i], false));
    cases_out << j.dump() << "\n";
    progress.Step();
  }
  progress.Done();
  if (warm) {
    Progress wp("bench planner (" + solver + ", warm)", grid.size() - 1);
    for (size_t i = 1; i < grid.size(); ++i) {
      const Plan& prev = cold[i - 1].status == PlanStatus::kSolved ? cold[i - 1] : cold[i];
      const Plan p = planner.SolveWarm(grid[i], prev);
      costs->Add(p);
      if (own(p)) {
        ++run.warm_solved;
        run.warm_ms.push_back(p.solve_ms);
        run.warm_cpu.push_back(p.cpu_ms);
        run.warm_iterations.push_back(p.iterations);
      } else if (p.status == PlanStatus::kSolved) {
        ++run.warm_fallback;
      }
      wp.Step();
    }
    wp.Done();
  }
  return run;
}

// The keep-clear rule (planner.keep_clear, README "Keeping the ball clear of the robot") over
// the grid: every case planned cold with it on, counted by what the rule did. Its time is that
// of the whole Solve (the paper's NLP, then the re-solves) for the cases it changed.
struct KeepClearRun {
  std::string solver;
  size_t cases = 0, clear = 0, ahead = 0, behind = 0, refused = 0, other = 0;
  std::vector<double> changed_ms;
};

KeepClearRun RunKeepClear(const std::string& solver, Config config,
                          const std::vector<JumpRequest>& grid, CostSamples* costs) {
  config.planner.solver = solver;
  config.planner.keep_clear = true;
  JumpPlanner planner(MakePlannerSetup(config));
  KeepClearRun run;
  run.solver = solver;
  run.cases = grid.size();
  Progress progress("bench planner (" + solver + ", keep clear)", grid.size());
  for (const JumpRequest& r : grid) {
    const Plan p = planner.Solve(r);
    costs->Add(p);
    const bool refused = p.status == PlanStatus::kInfeasible && p.clearance_refused;
    if (refused) {
      ++run.refused;
    } else if (p.status != PlanStatus::kSolved) {
      ++run.other;
    } else if (p.clearance == Clearance::kAhead) {
      ++run.ahead;
    } else if (p.clearance == Clearance::kBehind) {
      ++run.behind;
    } else {
      ++run.clear;
    }
    if (refused || (p.status == PlanStatus::kSolved && p.clearance != Clearance::kNone))
      run.changed_ms.push_back(p.solve_ms);
    progress.Step();
  }
  progress.Done();
  return run;
}

nlohmann::ordered_json KeepClearJson(const KeepClearRun& r) {
  return {{"solver", r.solver},       {"cases", r.cases},
          {"clear", r.clear},         {"replanned_ahead", r.ahead},
          {"replanned_behind", r.behind}, {"refused", r.refused},
          {"not_solved_otherwise", r.other}, {"changed_solve_ms", ToJson(Summarise(r.changed_ms))}};
}

nlohmann::ordered_json RunJson(const SolverRun& r, bool warm) {
  nlohmann::ordered_json j = {{"cases", r.cases},
                              {"solved", r.solved},
                              {"success_rate", double(r.solved) / r.cases},
                              {"retried", r.retried},
                              {"solve_ms", ToJson(Summarise(r.cold_ms))},
                              {"cpu_ms", ToJson(Summarise(r.cold_cpu))},
                              {"iterations", ToJson(Summarise(r.cold_iterations))}};
  if (r.solver == "fast") j["solved_by_ipopt_fallback"] = r.fallback;
  if (warm) {
    j["warm"] = {{"cases", r.cases - 1},
                 {"solved", r.warm_solved},
                 {"success_rate", double(r.warm_solved) / (r.cases - 1)},
                 {"solve_ms", ToJson(Summarise(r.warm_ms))},
                 {"cpu_ms", ToJson(Summarise(r.warm_cpu))},
                 {"iterations", ToJson(Summarise(r.warm_iterations))}};
    if (r.solver == "fast") j["warm"]["solved_by_fallback"] = r.warm_fallback;
  }
  return j;
}

void PrintRun(const SolverRun& r, bool warm) {
  const Stats cs = Summarise(r.cold_ms), ws = Summarise(r.warm_ms);
  const Stats cc = Summarise(r.cold_cpu), wc = Summarise(r.warm_cpu);
  const std::string tag = r.solver == "fast" ? " (no fallback)" : "";
  std::printf("%-34s %8zu %8.2f%% %9.3f %9.3f %9.3f %9.3f\n", ("cold " + r.solver + tag).c_str(),
              r.solved, 100.0 * r.solved / r.cases, cs.mean, cs.median, cs.p99, cs.max);
  std::printf("%-34s %8s %9s %9.3f %9.3f %9.3f %9.3f\n", "  cold, thread CPU time", "", "", cc.mean,
              cc.median, cc.p99, cc.max);
  if (warm) {
    std::printf("%-34s %8zu %8.2f%% %9.3f %9.3f %9.3f %9.3f\n", ("warm " + r.solver + tag).c_str(),
                r.warm_solved, 100.0 * r.warm_solved / (r.cases - 1), ws.mean, ws.median, ws.p99,
                ws.max);
    std::printf("%-34s %8s %9s %9.3f %9.3f %9.3f %9.3f\n", "  warm, thread CPU time", "", "",
                wc.mean, wc.median, wc.p99, wc.max);
  }
  const Stats it = Summarise(r.cold_iterations);
  std::printf("  %s: cold iterations median %.0f, max %.0f; %zu cases needed a retry",
              r.solver.c_str(), it.median, it.max, r.retried);
  if (r.solver == "fast") std::printf(", %zu solved only by the IPOPT fallback", r.fallback);
  std::printf("\n");
}

void PrintCostModel(const nlohmann::ordered_json& j) {
  auto ms = [](const nlohmann::ordered_json& x) {
    if (!x.is_number()) return std::string("-");
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3f", x.get<double>());
    return std::string(buf);
  };
  const auto& c = j["configured_ms"];
  const auto& f = j["fitted_here_ms"];
  const auto& r = j["modelled_over_measured"];
  std::printf(
      "planning cost model (control.phases, \"modelled\" latency) over %zu plans, ms per run + "
      "per iteration: configured fast %.3f + %.3f, IPOPT %.3f + %.3f; fitted on this machine: "
      "fast %s + %s, IPOPT %s + %s; modelled / measured CPU median %.2f (p1 %.2f, p99 %.2f)\n",
      j["plans"].get<size_t>(), c["per_fast_solve"].get<double>(),
      c["per_fast_iteration"].get<double>(), c["per_ipopt_solve"].get<double>(),
      c["per_ipopt_iteration"].get<double>(), ms(f["fast"]["per_solve"]).c_str(),
      ms(f["fast"]["per_iteration"]).c_str(), ms(f["ipopt"]["per_solve"]).c_str(),
      ms(f["ipopt"]["per_iteration"]).c_str(), r["median"].get<double>(),
      j["modelled_over_measured_p1"].get<double>(), r["p99"].get<double>());
}

// --cases FILE: each row planned cold, once, as `bbq plan` does (prechecks, attempts, fallback),
// timed around the whole JumpPlanner::Solve call: elapsed (steady clock) and the thread's CPU
// time. Prints and writes per-status counts, median/p99/max, the worst case, and each case's
// status and reason; a normal feasible plan (the paper's showcase) is timed beside it as the
// yardstick of this machine.
struct Timed {
  Plan plan;
  double ms = 0.0, cpu_ms = 0.0;
};

Timed TimedSolve(JumpPlanner& planner, const JumpRequest& r) {
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = ThreadCpuMs();
  Timed t;
  t.plan = planner.Solve(r);
  t.cpu_ms = ThreadCpuMs() - c0;
  t.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return t;
}

int RunBenchCases(const BenchOptions& o) {
  const std::string verb = "bbq bench planner";
  Config config = LoadVerbConfig(o.config);  // checks the config's own planner.solver
  if (o.solver) CheckChoice(*o.solver, verb + ": --solver (with --cases)", {"fast", "ipopt"});
  ApplyOption(config, o.solver, "planner.solver", verb, "--solver");
  const CaseFile file = ReadCases(o.cases);
  for (const CaseError& e : file.errors)
    std::cerr << o.cases << ":" << e.line << ": skipped: " << e.message << "\n";
  JumpPlanner planner(MakePlannerSetup(config));
  PrepareRunFolder(o.out, {"summary.json", "cases.jsonl"},
                   {o.config, DefaultConfigPath(), o.cases});
  AtomicFile cases_file(std::filesystem::path(o.out) / "cases.jsonl");
  std::ostream& cases_out = cases_file.stream();
  std::map<std::string, int> counts;
  std::vector<double> ms, cpu;
  size_t worst = 0;
  std::vector<Timed> results;
  for (const Case& c : file.cases) {
    Timed t = TimedSolve(planner, c.request);
    counts[ToString(t.plan.status)] += 1;
    ms.push_back(t.ms);
    cpu.push_back(t.cpu_ms);
    if (t.ms > ms[worst]) worst = ms.size() - 1;
    nlohmann::ordered_json j = {
        {"id", c.id}, {"line", c.line}, {"elapsed_ms", t.ms}, {"thread_cpu_ms", t.cpu_ms}};
    j.update(PlanToJson(t.plan, false));
    cases_out << j.dump() << "\n";
    results.push_back(std::move(t));
  }
  // The yardstick: the showcase (ball at rest at (0, 1.56) m, target 1 m), 21 cold plans.
  std::vector<double> ref_ms, ref_cpu;
  JumpRequest showcase;
  showcase.ball_x = 0.0, showcase.ball_z = 1.56, showcase.target_x = 1.0;
  for (int i = 0; i < 21; ++i) {
    const Timed t = TimedSolve(planner, showcase);
    if (t.plan.status != PlanStatus::kSolved) continue;
    ref_ms.push_back(t.ms);
    ref_cpu.push_back(t.cpu_ms);
  }

  std::printf("\nplanner bench: %zu cases from %s, solver %s, %s, %u cores\n", file.cases.size(),
              o.cases.c_str(), config.planner.solver.c_str(), CpuName().c_str(),
              std::thread::hardware_concurrency());
  for (size_t i = 0; i < file.cases.size(); ++i)
    std::printf("  %-22s %-10s %7.2f ms %7.2f cpu  %s\n", file.cases[i].id.c_str(),
                ToString(results[i].plan.status), results[i].ms, results[i].cpu_ms,
                results[i].plan.message.c_str());
  std::printf("status:");
  for (const auto& [status, n] : counts) std::printf(" %s %d", status.c_str(), n);
  const Stats s = Summarise(ms), sc = Summarise(cpu);
  const Stats r = Summarise(ref_ms), rc = Summarise(ref_cpu);
  std::printf("\n%-28s %9s %9s %9s\n", "per request (whole Solve)", "median", "p99", "max");
  std::printf("%-28s %9.3f %9.3f %9.3f\n", "  elapsed ms", s.median, s.p99, s.max);
  std::printf("%-28s %9.3f %9.3f %9.3f\n", "  thread CPU ms", sc.median, sc.p99, sc.max);
  std::printf("%-28s %9.3f %9.3f %9.3f\n", "yardstick: showcase, elapsed", r.median, r.p99, r.max);
  std::printf("%-28s %9.3f %9.3f %9.3f\n", "  thread CPU ms", rc.median, rc.p99, rc.max);
  if (!file.cases.empty())
    std::printf("worst: %s (%s, %.2f ms elapsed, %.2f ms CPU): %s\n", file.cases[worst].id.c_str(),
                ToString(results[worst].plan.status), ms[worst], cpu[worst],
                results[worst].plan.message.c_str());

  nlohmann::ordered_json summary = {
      {"cases_file", o.cases},
      {"cases", file.cases.size()},
      {"skipped_rows", file.errors.size()},
      {"solver", config.planner.solver},
      {"status", counts},
      {"elapsed_ms", ToJson(s)},
      {"thread_cpu_ms", ToJson(sc)},
      {"yardstick_showcase",
       {{"plans", ref_ms.size()}, {"elapsed_ms", ToJson(r)}, {"thread_cpu_ms", ToJson(rc)}}}};
  if (!file.cases.empty())
    summary["worst"] = {{"id", file.cases[worst].id},
                        {"status", ToString(results[worst].plan.status)},
                        {"elapsed_ms", ms[worst]},
                        {"thread_cpu_ms", cpu[worst]},
                        {"message", results[worst].plan.message}};
  summary["machine"] = {{"cpu", CpuName()}, {"cores", std::thread::hardware_concurrency()}};
  cases_file.Commit();
  WriteFileAtomic(std::filesystem::path(o.out) / "summary.json", summary.dump(2) + "\n");
  std::printf("wrote %s/summary.json, cases.jsonl\n", o.out.c_str());
  return 0;
}

int RunBenchPlanner(const BenchOptions& o) {
  if (!o.cases.empty()) return RunBenchCases(o);
  const std::string verb = "bbq bench planner";
  CheckChoice(o.grid, verb + ": --grid", {"paper"});
  const int per_axis = static_cast<int>(
      IntegerOption(o.per_axis, kPerAxisDefault, 1, kPerAxisMax, verb, "--per-axis"));
  Config config = LoadVerbConfig(o.config);  // checks the config's own planner.solver
  // --solver both runs the two solvers; fast and ipopt are set as planner.solver.
  if (o.solver) CheckChoice(*o.solver, verb + ": --solver", {"fast", "ipopt", "both"});
  const bool both = o.solver && *o.solver == "both";
  if (!both) ApplyOption(config, o.solver, "planner.solver", verb, "--solver");
  const std::string which = both ? "both" : config.planner.solver;
  const auto grid = PaperGrid(per_axis);
  PrepareRunFolder(o.out,
                   {"summary.json", "cases.jsonl", "solve_time_hist.png", "solve_time_hist.gp",
                    "solve_time_hist.dat", "solve_time_hist.gp.log"},
                   {o.config, DefaultConfigPath()});
  AtomicFile cases_file(std::filesystem::path(o.out) / "cases.jsonl");
  std::ostream& cases_out = cases_file.stream();
  const std::vector<std::string> solvers =
      which == "both" ? std::vector<std::string>{"fast", "ipopt"} : std::vector<std::string>{which};
  std::vector<SolverRun> runs;
  CostSamples costs;
  for (const std::string& s : solvers)
    runs.push_back(RunSolver(s, config, grid, o.warm, cases_out, &costs));
  cases_file.Commit();
  const KeepClearRun keep_clear = RunKeepClear(solvers[0], config, grid, &costs);

  nlohmann::ordered_json summary;
  if (runs.size() == 1) {
    summary = RunJson(runs[0], o.warm);
    summary["solver"] = which;
  } else {
    for (const SolverRun& r : runs) summary[r.solver] = RunJson(r, o.warm);
    const double fast_med = Summarise(runs[0].cold_ms).median;
    const double fast_cpu = Summarise(runs[0].cold_cpu).median;
    summary["speedup"] = fast_med > 0 ? Summarise(runs[1].cold_ms).median / fast_med : 0.0;
    summary["speedup_cpu"] = fast_cpu > 0 ? Summarise(runs[1].cold_cpu).median / fast_cpu : 0.0;
    if (o.warm) {
      const double wf = Summarise(runs[0].warm_ms).median;
      summary["speedup_warm"] = wf > 0 ? Summarise(runs[1].warm_ms).median / wf : 0.0;
    }
  }
  summary["keep_clear"] = KeepClearJson(keep_clear);
  const nlohmann::ordered_json cost_model = CostModelJson(costs, config.control.phases);
  summary["planning_cost_model"] = cost_model;
  summary["grid"] = o.grid;
  summary["machine"] = {{"cpu", CpuName()}, {"cores", std::thread::hardware_concurrency()}};
  WriteFileAtomic(std::filesystem::path(o.out) / "summary.json", summary.dump(2) + "\n");
  // The histogram is optional (a warning if gnuplot is missing or fails); a file bbq cannot
  // write is an error.
  try {
    if (runs.size() == 1) {
      Histogram(o.out, runs[0].cold_ms, runs[0].warm_ms, grid.size(), runs[0].solved);
    } else {
      std::vector<std::string> names;
      std::vector<std::vector<double>> series;
      for (const SolverRun& r : runs) {
        names.push_back(r.solver + ", cold start (" + std::to_string(r.solved) + " solved)");
        series.push_back(r.cold_ms);
        if (o.warm) {
          names.push_back(r.solver + ", warm start (" + std::to_string(r.warm_solved) + " solved)");
          series.push_back(r.warm_ms);
        }
      }
      char title[256];
      std::snprintf(title, sizeof title,
                    "Planner solve time on %zu grid cases: fast (Riccati interior point) vs IPOPT",
                    grid.size());
      HistogramBoth(o.out, names, series, title);
    }
  } catch (const StartError& e) {
    std::fprintf(stderr, "bbq bench planner: warning: no histogram: %s\n", e.what());
  } catch (const IoError&) {
    throw;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bbq bench planner: warning: no histogram: %s\n", e.what());
  }

  std::printf("\nplanner bench: %zu cases (paper grid), solver %s, %s, %u cores\n", grid.size(),
              which.c_str(), CpuName().c_str(), std::thread::hardware_concurrency());
  std::printf("%-34s %8s %9s %9s %9s %9s %9s\n", "", "solved", "rate", "mean ms", "median", "p99",
              "max");
  for (const SolverRun& r : runs) PrintRun(r, o.warm);
  if (runs.size() == 2)
    std::printf("speedup (IPOPT median / fast median, cold): %.1fx elapsed, %.1fx thread CPU\n",
                summary["speedup"].get<double>(), summary["speedup_cpu"].get<double>());
  const Stats kc = Summarise(keep_clear.changed_ms);
  std::printf(
      "keep clear (%s, planner.keep_clear on; the rows above are the paper's NLP without it):\n"
      "  %zu plans clear of the landed robot, %zu re-planned ahead of the ball's descent, %zu "
      "behind it, %zu refused (no jump keeps clear), %zu not solved otherwise; the changed "
      "cases took median %.3f ms, p99 %.3f ms\n",
      keep_clear.solver.c_str(), keep_clear.clear, keep_clear.ahead, keep_clear.behind,
      keep_clear.refused, keep_clear.other, kc.median, kc.p99);
  PrintCostModel(cost_model);
  std::printf(
      "(times are elapsed ms per solved case unless marked CPU)\nwrote %s/summary.json, "
      "cases.jsonl, solve_time_hist.png\n",
      o.out.c_str());
  return 0;
}

}  // namespace

void RegisterBench(CLI::App& app) {
  CLI::App* bench = app.add_subcommand(
      "bench", "benchmarks: planner (10^4 grid), mpc (QP), sim (simulation speed)");
  bench->require_subcommand(1);
  auto o = std::make_shared<BenchOptions>();
  CLI::App* cmd = bench->add_subcommand("planner", "the paper's 10^4-case planner test");
  cmd->add_option("--grid", o->grid, "case grid: paper");
  cmd->add_flag("--warm", o->warm, "also warm-start each case from its grid neighbour");
  cmd->add_option("--solver", o->solver, "fast | ipopt | both (default from config)");
  cmd->add_option("--out", o->out, "output directory")->capture_default_str();
  cmd->add_option("--config", o->config, "YAML file loaded on top of config/default.yaml");
  cmd->add_option("--cases", o->cases, "CASES.csv: time each row's plan instead of the grid");
  cmd->add_option("--per-axis", o->per_axis,
                  "grid values per axis, an integer in [1, " + std::to_string(kPerAxisMax) +
                      "] (default and paper: " + std::to_string(kPerAxisDefault) + ")")
      ->type_name("N");
  Verbs().push_back({cmd, [o] { return RunBenchPlanner(*o); }});
  RegisterBenchMpc(bench);
  RegisterBenchSim(bench);
}

}  // namespace bbq::app
