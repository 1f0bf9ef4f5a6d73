// MpcQp::Build and DenseQpSolver::Solve do not touch the heap after construction.
//
// Allocations are counted by tests/alloc_counter.h (malloc & co. replaced in this executable).
#include <gtest/gtest.h>

#include <random>

#include "../alloc_counter.h"
#include "../test_setup.h"
#include "bbq/model/params.h"
#include "bbq/qp/dense_qp_solver.h"
#include "bbq/qp/mpc_qp.h"
#include "bbq/qp/mpc_scenario.h"

namespace bbq::qp {
namespace {

TEST(QpNoAlloc, CounterSeesAllocations) {
  alloc_counter::Start();
  Eigen::VectorXd v(100);               // Eigen: malloc
  alloc_counter::g_sink = new int[10];  // operator new
  const long n = alloc_counter::Stop();
  delete[] alloc_counter::g_sink;
#if defined(__SANITIZE_ADDRESS__)
  EXPECT_GE(n, 1);  // only operator new is seen under ASan
#else
  EXPECT_GE(n, 2);
#endif
  EXPECT_EQ(v.size(), 100);
}

TEST(QpNoAlloc, BuildAndSolveDoNotAllocate) {
  std::mt19937 rng(9);
  JumpQpScenario scenario;
  scenario.horizon = 12;
  MpcQp mpc(16);
  DenseQpSolver solver(MpcQp::kNu * 16, 20 * 16);
  int active = 0;
  for (int trial = 0; trial < 8; ++trial) {
    scenario.horizon = 10 + trial % 3;
    const MpcQp::StateVector x0 = SampleJumpQp(scenario, testing::Aliengo(), rng, &mpc);
    if (trial == 3) mpc.knot(2).contact[1] = false;  // a smaller QP in the same workspace
    alloc_counter::Start();
    mpc.Build(x0, scenario.horizon, scenario.weights, scenario.mu, 120.0);
    const QpInfo cold = solver.Solve(mpc.H(), mpc.g(), mpc.constraints(), mpc.lower(), mpc.upper());
    const QpInfo warm =
        solver.Solve(mpc.H(), mpc.g(), mpc.constraints(), mpc.lower(), mpc.upper(), true);
    const MpcQp::InputVector u0 = mpc.Force(solver.solution(), 0);
    EXPECT_EQ(alloc_counter::Stop(), 0) << "trial " << trial;
    ASSERT_EQ(cold.status, QpStatus::kSolved);
    ASSERT_EQ(warm.status, QpStatus::kSolved);
    EXPECT_GT(u0(2), 0.0);
    active += cold.active_constraints;
  }
  EXPECT_GT(active, 0);  // the limit 120 N makes constraints bind: the update paths ran
}

}  // namespace
}  // namespace bbq::qp
