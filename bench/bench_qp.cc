// Micro-benchmarks of the MPC QP path (bbq::qp): condensing, cold and warm dual active-set
// solves of jump-MPC QPs (qp/mpc_scenario.h), per horizon. The headline comparison against
// IPOPT is `bbq bench mpc`.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "bbq/control/jump_mpc.h"
#include "bbq/model/leg_kinematics.h"
#include "bbq/model/params.h"
#include "bbq/qp/dense_qp_solver.h"
#include "bbq/qp/mpc_qp.h"
#include "bbq/qp/mpc_scenario.h"
#include "bbq/system/config.h"

namespace bbq::qp {
namespace {

constexpr int kSamples = 32;  // distinct QPs cycled through, so that timings are not of one QP

struct Fixture {
  explicit Fixture(int horizon) : mpc(horizon), solver(MpcQp::kNu * horizon, 20 * horizon) {
    scenario.horizon = horizon;
    std::mt19937 rng(1);
    const RobotParams robot = LoadConfigOrDefault("").robot;  // the default robot
    for (int i = 0; i < kSamples; ++i) {
      x0.push_back(SampleJumpQp(scenario, robot, rng, &mpc));
      std::vector<MpcQp::Knot> k(horizon);
      for (int j = 0; j < horizon; ++j) k[j] = mpc.knot(j);
      knots.push_back(k);
    }
  }
  void Load(int i) {
    for (int j = 0; j < scenario.horizon; ++j) mpc.knot(j) = knots[i][j];
  }
  void Build(int i) {
    mpc.Build(x0[i], scenario.horizon, scenario.weights, scenario.mu, scenario.f_max);
  }
  QpInfo Solve(bool warm = false) {
    return solver.Solve(mpc.H(), mpc.g(), mpc.constraints(), mpc.lower(), mpc.upper(), warm);
  }

  JumpQpScenario scenario;
  MpcQp mpc;
  DenseQpSolver solver;
  std::vector<MpcQp::StateVector> x0;
  std::vector<std::vector<MpcQp::Knot>> knots;
};

void BM_MpcQpBuild(benchmark::State& state) {
  Fixture f(int(state.range(0)));
  int i = 0;
  for (auto _ : state) {
    state.PauseTiming();
    f.Load(i);
    state.ResumeTiming();
    f.Build(i);
    benchmark::DoNotOptimize(f.mpc.H().data());
    i = (i + 1) % kSamples;
  }
}
BENCHMARK(BM_MpcQpBuild)->Arg(6)->Arg(10)->Arg(16)->Unit(benchmark::kMicrosecond);

void BM_MpcQpSolveCold(benchmark::State& state) {
  Fixture f(int(state.range(0)));
  int i = 0;
  double active = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    f.Load(i);
    f.Build(i);
    state.ResumeTiming();
    const QpInfo info = f.Solve();
    active += info.active_constraints;
    if (info.status != QpStatus::kSolved) state.SkipWithError("QP not solved");
    i = (i + 1) % kSamples;
  }
  state.counters["active"] = benchmark::Counter(active, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_MpcQpSolveCold)->Arg(6)->Arg(10)->Arg(16)->Unit(benchmark::kMicrosecond);

// The same QP re-solved from its own active set (the best case of a 1 kHz re-solve).
void BM_MpcQpSolveWarm(benchmark::State& state) {
  Fixture f(int(state.range(0)));
  int i = 0;
  for (auto _ : state) {
    state.PauseTiming();
    f.Load(i);
    f.Build(i);
    f.Solve();
    state.ResumeTiming();
    if (f.Solve(true).status != QpStatus::kSolved) state.SkipWithError("QP not solved");
    i = (i + 1) % kSamples;
  }
}
BENCHMARK(BM_MpcQpSolveWarm)->Arg(10)->Unit(benchmark::kMicrosecond);

// The whole jump-MPC tick (state, 10 knots of SRBM dynamics, condensing, QP, torques) on a
// crouched robot tracking a push from z = 0.30 m to ż = 1.6 m/s in 0.2 s.
void BM_JumpMpcCompute(benchmark::State& state) {
  const RobotParams robot = LoadConfigOrDefault("").robot;  // the default robot
  JumpMpc mpc(JumpMpcParams{}, robot, WorldParams{});
  const LegKinematics kin(robot);
  RobotState s;
  const double crouch = 0.25;  // m, hip-to-foot height
  const Eigen::Vector3d q_leg = kin.StandJoints(crouch);
  for (int i = 0; i < kNumLegs; ++i) s.q.segment<3>(3 * i) = q_leg;
  s.p_WB = Eigen::Vector3d(0.0, 0.0, crouch + robot.foot_radius);
  s.contact = {true, true, true, true};
  JumpReference ref;
  constexpr double kPush = 0.2, kVz = 1.6;  // s, m/s
  for (int k = 0; k <= 20; ++k) {
    const double t = kPush * k / 20;
    Srbm3d::State x = mpc.MeasuredState(s);
    x(Srbm3d::kPos + 2) += 0.5 * kVz / kPush * t * t;
    x(Srbm3d::kVel + 2) = kVz / kPush * t;
    ref.t.push_back(t);
    ref.x.push_back(x);
  }
  ref.t_takeoff = kPush;
  int i = 0;
  for (auto _ : state) {
    const JointCommand cmd = mpc.Compute(s, ref, 0.005 * (i % 20));
    benchmark::DoNotOptimize(cmd.tau.data());
    if (mpc.last().qp.status != QpStatus::kSolved) state.SkipWithError("QP not solved");
    ++i;
  }
}
BENCHMARK(BM_JumpMpcCompute)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace bbq::qp
