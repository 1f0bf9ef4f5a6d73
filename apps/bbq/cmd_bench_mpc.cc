// bbq bench mpc [--out DIR] [--qps N] [--horizon H] [--repeats R] [--seed S]
// Times the MPC QP solver (condensing + dense dual active set, bbq::qp) against IPOPT on the
// same jump-MPC QPs (qp/mpc_scenario.h: CoM pushed from 0.30 m to ż = 1.6 m/s in 0.2 s,
// 24.9 kg model, 4 feet in contact, μ = 0.6, random measured state, seeded), in one run.
// Ours is timed R times per QP in a control loop paced at --rate (1 kHz: sleep to the next tick,
// build + solve cold; the headline ours_ms), then R times back to back (cold each time;
// build = condensing, solve = QP; wall clock and thread CPU time) and R times as a warm re-solve
// (the next 1 kHz tick: x_0 moved by 1 ms of motion, warm-started from the previous active set);
// then IPOPT once per QP (OptimizeTNLP only, same condensed QP, regenerated from the same seed) in
// a second pass, so that IPOPT's memory traffic does not evict our workspace between our timed
// solves. Writes DIR/summary.json (DESIGN.md §7; atomically, a re-run replaces it). Exit status
// 0 once it ran: solver failures are figures of the bench, not its failure.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "apps/bbq/args.h"
#include "apps/bbq/commands.h"
#include "bbq/io/atomic_file.h"
#include "bbq/io/errors.h"
#include "bbq/io/run_folder.h"
#include "bbq/model/cpu_clock.h"
#include "bbq/model/params.h"
#include "bbq/model/srbm3d.h"
#include "bbq/qp/dense_qp_solver.h"
#include "bbq/qp/ipopt_qp.h"
#include "bbq/qp/mpc_qp.h"
#include "bbq/qp/mpc_scenario.h"

namespace bbq::app {
namespace {

struct BenchMpcOptions {
  std::string out = "runs/bench_mpc";
  int qps = 300;
  int horizon = 10;
  int repeats = 20;
  unsigned seed = 1;
  double rate_hz = 1000.0;  // control rate of the paced loop, Hz
};

// The numeric flags as given (apps/bbq/args.h), checked into BenchMpcOptions by Resolve().
struct BenchMpcFlags {
  std::string out = BenchMpcOptions{}.out;
  std::optional<std::string> qps, horizon, repeats, seed, rate_hz;

  BenchMpcOptions Resolve() const {
    const std::string verb = "bbq bench mpc";
    const BenchMpcOptions d;
    BenchMpcOptions o;
    o.out = out;
    o.qps = static_cast<int>(IntegerOption(qps, d.qps, 1, 100000, verb, "--qps"));
    o.horizon =
        static_cast<int>(IntegerOption(horizon, d.horizon, 1, 40, verb, "--horizon", "knots"));
    o.repeats = static_cast<int>(IntegerOption(repeats, d.repeats, 1, 1000, verb, "--repeats"));
    o.seed = static_cast<unsigned>(IntegerOption(seed, d.seed, 0, 4294967295LL, verb, "--seed"));
    o.rate_hz = RealOption(rate_hz, d.rate_hz, 10.0, 10000.0, verb, "--rate", "Hz");
    return o;
  }
};

struct Quantiles {
  double median = 0.0, p99 = 0.0;
};

Quantiles Summarise(std::vector<double> v) {
  Quantiles q;
  if (v.empty()) return q;
  std::sort(v.begin(), v.end());
  auto at = [&](double p) {
    const double pos = p * double(v.size() - 1);
    const size_t i = size_t(pos);
    return i + 1 < v.size() ? v[i] + (pos - double(i)) * (v[i + 1] - v[i]) : v.back();
  };
  q.median = at(0.5);
  q.p99 = at(0.99);
  return q;
}

nlohmann::ordered_json ToJson(const Quantiles& q) {
  return {{"median", q.median}, {"p99", q.p99}};
}

std::string CpuName() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const size_t colon = line.find(':');
      if (colon != std::string::npos) return line.substr(colon + 2);
    }
  }
  return "unknown";
}

double Ms(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

int RunBenchMpc(const BenchMpcOptions& o) {
  using Clock = std::chrono::steady_clock;
  using qp::DenseQpSolver;
  using qp::MpcQp;
  if (o.qps < 1 || o.horizon < 1 || o.horizon > 40 || o.repeats < 1) {
    throw std::invalid_argument("bench mpc: --qps " + std::to_string(o.qps) +
                                " (>= 1), --horizon " + std::to_string(o.horizon) +
                                " (1..40), --repeats " + std::to_string(o.repeats) + " (>= 1)");
  }
  PrepareRunFolder(o.out, {"summary.json"}, {});
  qp::JumpQpScenario scenario;
  scenario.horizon = o.horizon;
  const RobotParams robot = LoadVerbConfig("").robot;  // the robot of --robot
  const int h = o.horizon;
  MpcQp mpc(h);
  DenseQpSolver solver(MpcQp::kNu * h, 5 * MpcQp::kFeet * h);
  DenseQpSolver warm_solver(MpcQp::kNu * h, 5 * MpcQp::kFeet * h);

  // Phase 1: ours. Each QP R times cold (build + solve), then the next tick R times warm.
  std::mt19937 rng(o.seed);
  std::vector<double> ours, ours_cpu, build, solve, warm;
  std::vector<Eigen::VectorXd> solutions;
  std::vector<double> objectives;
  double max_kkt = 0.0, max_kkt_warm = 0.0, max_warm_diff = 0.0;
  int failures = 0, active_total = 0, iterations_total = 0, warm_iterations_total = 0;
  for (int i = 0; i < o.qps; ++i) {
    const MpcQp::StateVector x0 = qp::SampleJumpQp(scenario, robot, rng, &mpc);
    qp::QpInfo info;
    for (int r = 0; r < o.repeats; ++r) {
      const double c0 = ThreadCpuMs();
      const auto t0 = Clock::now();
      mpc.Build(x0, h, scenario.weights, scenario.mu, scenario.f_max);
      const auto t1 = Clock::now();
      info = solver.Solve(mpc.H(), mpc.g(), mpc.constraints(), mpc.lower(), mpc.upper());
      const auto t2 = Clock::now();
      ours_cpu.push_back(ThreadCpuMs() - c0);
      build.push_back(Ms(t1 - t0));
      solve.push_back(Ms(t2 - t1));
      ours.push_back(Ms(t2 - t0));
    }
    if (info.status != qp::QpStatus::kSolved) ++failures;
    max_kkt = std::max(max_kkt, info.kkt_residual);
    active_total += info.active_constraints;
    iterations_total += info.iterations;
    solutions.emplace_back(solver.solution());
    objectives.push_back(info.objective);

    // Next tick: the state has moved by 1 ms along its own velocities; warm start from the
    // active set of this tick.
    constexpr double kTick = 1e-3;  // s
    MpcQp::StateVector x1 = x0;
    x1.segment<3>(Srbm3d::kPos) += kTick * x0.segment<3>(Srbm3d::kVel);
    x1.segment<3>(Srbm3d::kTheta) += kTick * x0.segment<3>(Srbm3d::kOmega);
    qp::QpInfo winfo;
    for (int r = 0; r < o.repeats; ++r) {
      warm_solver.SetActiveSetGuess(solver.active_set());
      const auto t0 = Clock::now();
      mpc.Build(x1, h, scenario.weights, scenario.mu, scenario.f_max);
      winfo = warm_solver.Solve(mpc.H(), mpc.g(), mpc.constraints(), mpc.lower(), mpc.upper(),
                                /*warm_start=*/true);
      warm.push_back(Ms(Clock::now() - t0));
    }
    DenseQpSolver& check = solver;  // cold solve of the next tick, for the comparison
    const qp::QpInfo cinfo =
        check.Solve(mpc.H(), mpc.g(), mpc.constraints(), mpc.lower(), mpc.upper());
    if (winfo.status != qp::QpStatus::kSolved || cinfo.status != qp::QpStatus::kSolved) {
      ++failures;
    }
    max_kkt_warm = std::max(max_kkt_warm, winfo.kkt_residual);
    max_warm_diff = std::max(max_warm_diff,
                             (warm_solver.solution() - check.solution()).lpNorm<Eigen::Infinity>());
    warm_iterations_total += winfo.iterations;
  }

  // Phase 1b: ours in a control loop at rate_hz, as it will run: wait for the next tick
  // (sleep, then spin for the last 0.2 ms), build + solve, repeat. A controller that sleeps
  // between ticks wakes with a fresh scheduler slice, so back-to-back timing above is the
  // pessimistic case on a loaded machine (other processes preempt a busy loop).
  std::vector<double> paced;
  {
    const auto period =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / o.rate_hz));
    constexpr auto kSpin = std::chrono::microseconds(200);
    std::mt19937 paced_rng(o.seed);
    auto next = Clock::now() + period;
    for (int i = 0; i < o.qps; ++i) {
      const MpcQp::StateVector x0 = qp::SampleJumpQp(scenario, robot, paced_rng, &mpc);
      for (int r = 0; r < o.repeats; ++r) {
        std::this_thread::sleep_until(next - kSpin);
        while (Clock::now() < next) {
        }
        const auto t0 = Clock::now();
        mpc.Build(x0, h, scenario.weights, scenario.mu, scenario.f_max);
        const qp::QpInfo info =
            solver.Solve(mpc.H(), mpc.g(), mpc.constraints(), mpc.lower(), mpc.upper());
        paced.push_back(Ms(Clock::now() - t0));
        if (info.status != qp::QpStatus::kSolved) ++failures;
        next += period;
        if (next < Clock::now()) next = Clock::now() + period;  // overran: restart the grid
      }
    }
  }

  // Phase 2: the reference on the same QPs (same seed, same samples).
  qp::IpoptQpReference ipopt;
  rng.seed(o.seed);
  std::vector<double> reference;
  double max_diff = 0.0;
  int reference_failures = 0, objective_worse = 0;
  for (int i = 0; i < o.qps; ++i) {
    const MpcQp::StateVector x0 = qp::SampleJumpQp(scenario, robot, rng, &mpc);
    mpc.Build(x0, h, scenario.weights, scenario.mu, scenario.f_max);
    const Eigen::MatrixXd H = mpc.H(), C = mpc.DenseConstraints();
    const Eigen::VectorXd g = mpc.g(), l = mpc.lower(), u = mpc.upper();
    const auto t0 = Clock::now();
    const qp::IpoptQpResult ref = ipopt.Solve(H, g, C, l, u);
    reference.push_back(Ms(Clock::now() - t0));
    if (!ref.solved) {
      ++reference_failures;
      continue;
    }
    max_diff = std::max(max_diff, (solutions[i] - ref.z).lpNorm<Eigen::Infinity>());
    if (objectives[i] > ref.objective + 1e-9 * (1.0 + std::abs(ref.objective))) ++objective_worse;
  }

  // Headline (ours_ms): the paced 1 kHz loop, the condition the targets are stated for;
  // back-to-back wall and CPU times are reported beside it.
  const Quantiles q_ours = Summarise(paced), q_b2b = Summarise(ours), q_build = Summarise(build),
                  q_solve = Summarise(solve), q_warm = Summarise(warm),
                  q_ref = Summarise(reference), q_cpu = Summarise(ours_cpu);
  const double speedup = q_ref.median / q_ours.median;
  const int n = MpcQp::kNu * h, m = 5 * MpcQp::kFeet * h;

  std::printf(
      "bbq bench mpc: %d QPs, horizon %d (%d variables, %d rows), seed %u, %d timed "
      "solves per QP and mode\n",
      o.qps, h, n, m, o.seed, o.repeats);
  std::printf("  %-40s %10s %10s\n", "", "median ms", "p99 ms");
  std::printf("  %-40s %10.4f %10.4f\n", "ours: build + solve, paced loop (cold)", q_ours.median,
              q_ours.p99);
  std::printf("  %-40s %10.4f %10.4f\n", "  same, back to back", q_b2b.median, q_b2b.p99);
  std::printf("  %-40s %10.4f %10.4f\n", "  same, back to back, thread CPU time", q_cpu.median,
              q_cpu.p99);
  std::printf("  %-40s %10.4f %10.4f\n", "    condensing (MpcQp::Build)", q_build.median,
              q_build.p99);
  std::printf("  %-40s %10.4f %10.4f\n", "    dual active set (Solve)", q_solve.median,
              q_solve.p99);
  std::printf("  %-40s %10.4f %10.4f\n", "ours: next tick, warm start, back to back", q_warm.median,
              q_warm.p99);
  std::printf("  %-40s %10.4f %10.4f\n", "reference: IPOPT 3.11 (MUMPS)", q_ref.median, q_ref.p99);
  std::printf("  speedup (reference median / ours median): %.1fx\n", speedup);
  std::printf("  active constraints per QP: %.2f mean; iterations %.2f cold, %.2f warm (mean)\n",
              double(active_total) / o.qps, double(iterations_total) / o.qps,
              double(warm_iterations_total) / o.qps);
  std::printf(
      "  max KKT residual %.2e (warm %.2e); max |z - z_ipopt| %.2e (%.2e N); "
      "max |z_warm - z_cold| %.2e\n",
      max_kkt, max_kkt_warm, max_diff, max_diff * scenario.f_max, max_warm_diff);
  std::printf("  failures: ours %d, IPOPT %d; ours' objective above IPOPT's + 1e-9 rel: %d\n",
              failures, reference_failures, objective_worse);
  std::printf(
      "  targets (h = 10, paced loop): median <= 0.3 ms %s, p99 <= 1 ms %s, KKT <= 1e-6 %s, "
      "speedup >= 10x %s\n",
      q_ours.median <= 0.3 ? "met" : "MISSED", q_ours.p99 <= 1.0 ? "met" : "MISSED",
      max_kkt <= 1e-6 ? "met" : "MISSED", speedup >= 10.0 ? "met" : "MISSED");

  nlohmann::ordered_json j;
  j["horizon"] = h;
  j["qps"] = o.qps;
  j["variables"] = n;
  j["constraints"] = m;
  j["ours_ms"] = ToJson(q_ours);  // build + solve in the paced loop
  j["reference_ms"] = ToJson(q_ref);
  j["speedup"] = speedup;
  j["max_kkt_residual"] = max_kkt;
  j["max_solution_diff"] = max_diff;  // QP variables (force / f_max), infinity norm
  j["max_force_diff_N"] = max_diff * scenario.f_max;
  j["paced_rate_hz"] = o.rate_hz;
  j["ours_back_to_back_ms"] = ToJson(q_b2b);
  j["ours_back_to_back_cpu_ms"] = ToJson(q_cpu);
  j["ours_build_ms"] = ToJson(q_build);
  j["ours_solve_ms"] = ToJson(q_solve);
  j["ours_warm_ms"] = ToJson(q_warm);
  j["max_kkt_residual_warm"] = max_kkt_warm;
  j["max_warm_cold_diff"] = max_warm_diff;
  j["failures"] = failures;
  j["reference_failures"] = reference_failures;
  j["objective_worse_than_reference"] = objective_worse;
  j["mean_active_constraints"] = double(active_total) / o.qps;
  j["timed_solves_per_qp"] = o.repeats;
  j["seed"] = o.seed;
  j["reference"] = "IPOPT 3.11 (MUMPS), tol 1e-12, bound_relax_factor 0";
  j["machine"] = {{"cpu", CpuName()}, {"cores", std::thread::hardware_concurrency()}};
  const std::string path = (std::filesystem::path(o.out) / "summary.json").string();
  WriteFileAtomic(path, j.dump(2) + "\n");
  std::printf("  wrote %s\n", path.c_str());
  return kExitOk;  // a bench that ran exits 0; its failures are in the figures above
}

}  // namespace

void RegisterBenchMpc(CLI::App* bench) {
  auto o = std::make_shared<BenchMpcFlags>();
  CLI::App* cmd = bench->add_subcommand("mpc", "time the MPC QP solver against IPOPT");
  cmd->add_option("--out", o->out, "output directory (summary.json)");
  cmd->add_option("--qps", o->qps, "number of random jump-MPC QPs, [1, 100000] (default: 300)")
      ->type_name("N");
  cmd->add_option("--horizon", o->horizon, "MPC horizon, [1, 40] knots (default: 10)")
      ->type_name("KNOTS");
  cmd->add_option("--repeats", o->repeats, "timed cold solves of each QP, [1, 1000] (default: 20)")
      ->type_name("N");
  cmd->add_option("--seed", o->seed,
                  "random seed of the initial states, [0, 4294967295] (default: 1)")
      ->type_name("INT");
  cmd->add_option("--rate", o->rate_hz,
                  "control rate of the paced loop, [10, 10000] Hz (default: 1000)")
      ->type_name("HZ");
  Verbs().push_back({cmd, [o] { return RunBenchMpc(o->Resolve()); }});
}

}  // namespace bbq::app
