// MpcQp::Build and DenseQpSolver::Solve do not touch the heap after construction.
//
// This executable replaces malloc & co. (forwarding to glibc's __libc_* entry points) and
// counts calls while a flag is set; Eigen allocates with malloc and operator new ends in
// malloc, so every heap allocation is seen. Under AddressSanitizer (which owns malloc) only
// the global operator new is replaced.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "bbq/model/params.h"
#include "bbq/qp/dense_qp_solver.h"
#include "bbq/qp/mpc_qp.h"
#include "bbq/qp/mpc_scenario.h"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
int* volatile g_sink = nullptr;  // keeps the test allocation from being optimised away
void Count() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
}  // namespace

#if defined(__SANITIZE_ADDRESS__)
void* operator new(std::size_t n) {
  Count();
  if (void* p = std::malloc(n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
#else
extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
void* malloc(size_t n) {
  Count();
  return __libc_malloc(n);
}
void* calloc(size_t n, size_t s) {
  Count();
  return __libc_calloc(n, s);
}
void* realloc(void* p, size_t n) {
  Count();
  return __libc_realloc(p, n);
}
void* memalign(size_t a, size_t n) {
  Count();
  return __libc_memalign(a, n);
}
void* aligned_alloc(size_t a, size_t n) {
  Count();
  return __libc_memalign(a, n);
}
int posix_memalign(void** p, size_t a, size_t n) {
  Count();
  *p = __libc_memalign(a, n);
  return *p != nullptr ? 0 : 12;  // ENOMEM
}
}
#endif

namespace bbq::qp {
namespace {

TEST(QpNoAlloc, CounterSeesAllocations) {
  g_allocations = 0;
  g_counting = true;
  Eigen::VectorXd v(100);  // Eigen: malloc
  g_sink = new int[10];    // operator new
  g_counting = false;
  delete[] g_sink;
  EXPECT_GE(g_allocations.load(), 2);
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
    const MpcQp::StateVector x0 = SampleJumpQp(scenario, RobotParams{}, rng, &mpc);
    if (trial == 3) mpc.knot(2).contact[1] = false;  // a smaller QP in the same workspace
    g_allocations = 0;
    g_counting = true;
    mpc.Build(x0, scenario.horizon, scenario.weights, scenario.mu, 120.0);
    const QpInfo cold = solver.Solve(mpc.H(), mpc.g(), mpc.constraints(), mpc.lower(), mpc.upper());
    const QpInfo warm =
        solver.Solve(mpc.H(), mpc.g(), mpc.constraints(), mpc.lower(), mpc.upper(), true);
    const MpcQp::InputVector u0 = mpc.Force(solver.solution(), 0);
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << "trial " << trial;
    ASSERT_EQ(cold.status, QpStatus::kSolved);
    ASSERT_EQ(warm.status, QpStatus::kSolved);
    EXPECT_GT(u0(2), 0.0);
    active += cold.active_constraints;
  }
  EXPECT_GT(active, 0);  // the limit 120 N makes constraints bind: the update paths ran
}

}  // namespace
}  // namespace bbq::qp
