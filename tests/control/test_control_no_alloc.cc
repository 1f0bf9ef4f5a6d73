// The controllers' Compute does not touch the heap: a whole episode through the phase machine
// (stand, crouch, plan, ready, jump, flight, land, squat, rest), with the open-loop jump and
// with the MPC adapter. ReleaseBall (the planner) is not counted.
//
// This executable replaces malloc & co. (forwarding to glibc's __libc_* entry points, as
// tests/qp/test_qp_no_alloc.cc does) and counts calls while a flag is set; Eigen allocates with
// malloc and operator new ends in malloc, so every heap allocation is seen. Under
// AddressSanitizer (which owns malloc) only the global operator new is replaced.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <string>

#include "bbq/control/mpc_jump.h"
#include "bbq/control/phase_machine.h"
#include "bbq/control/plan_feedforward.h"
#include "bbq/plan/planner.h"
#include "states.h"

// The counter's symbols are weak: tests/alloc_counter.h (the MPC's no-allocation test includes
// it in this executable) defines the same ones strongly, and then the linker keeps those and
// both tests share one counter; without it these are used.
#define BBQ_WEAK __attribute__((weak))
namespace alloc_counter {
BBQ_WEAK std::atomic<bool> g_counting{false};
BBQ_WEAK std::atomic<long> g_allocations{0};
BBQ_WEAK int* volatile g_sink = nullptr;
BBQ_WEAK void Count() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
}  // namespace alloc_counter

#if defined(__SANITIZE_ADDRESS__)
BBQ_WEAK void* operator new(std::size_t n) {
  alloc_counter::Count();
  if (void* p = std::malloc(n)) return p;
  throw std::bad_alloc();
}
BBQ_WEAK void operator delete(void* p) noexcept {
  std::free(p);
}
BBQ_WEAK void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
#else
extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
BBQ_WEAK void* malloc(size_t n) noexcept {
  alloc_counter::Count();
  return __libc_malloc(n);
}
BBQ_WEAK void* calloc(size_t n, size_t s) noexcept {
  alloc_counter::Count();
  return __libc_calloc(n, s);
}
BBQ_WEAK void* realloc(void* p, size_t n) noexcept {
  alloc_counter::Count();
  return __libc_realloc(p, n);
}
BBQ_WEAK void* memalign(size_t a, size_t n) noexcept {
  alloc_counter::Count();
  return __libc_memalign(a, n);
}
BBQ_WEAK void* aligned_alloc(size_t a, size_t n) noexcept {
  alloc_counter::Count();
  return __libc_memalign(a, n);
}
BBQ_WEAK int posix_memalign(void** p, size_t a, size_t n) noexcept {
  alloc_counter::Count();
  *p = __libc_memalign(a, n);
  return *p != nullptr ? 0 : 12;  // ENOMEM
}
}
#endif

namespace {
using alloc_counter::g_allocations;
using alloc_counter::g_counting;
using alloc_counter::g_sink;
}  // namespace

namespace bbq {
namespace {

TEST(ControlNoAlloc, CounterSeesAllocations) {
  g_allocations = 0;
  g_counting = true;
  Eigen::VectorXd v(100);  // Eigen: malloc (not seen under AddressSanitizer)
  g_sink = new int(7);     // operator new
  g_counting = false;
  delete g_sink;
#if defined(__SANITIZE_ADDRESS__)
  EXPECT_GE(g_allocations.load(), 1);
#else
  EXPECT_GE(g_allocations.load(), 2);
#endif
  EXPECT_EQ(v.size(), 100);
}

// Runs an episode of synthetic states; returns the allocations counted in Compute, the number
// of distinct phases reached and the sum of the torque norms (the controllers did act).
long Episode(JumpController& jump, int* phases_seen, double* torque_sum, std::string* why) {
  ControlParams c;
  c.stand.rise_time = 0.2;
  c.stand.hold_time = 0.05;
  c.stand.lower_time = 0.2;
  c.phases.planning_clock = "cpu";
  // The solve time is not what this test is about: a late jump start (0.6 s after the
  // release, the ball released high enough for it) leaves room for a slow solve in a Debug +
  // sanitizer build (measured there: ~0.35 s), so the plan is never "late".
  c.phases.planning_budget = 0.55;  // s
  PlannerSetup setup;
  setup.planner.t_jump = 0.6;
  JumpPlanner planner{setup};
  PhaseMachine m(c, RobotParams{}, WorldParams{}, jump,
                 [&](const JumpRequest& r) { return planner.Solve(r); });
  const double t_release = 0.6;
  JumpRequest request;  // the showcase's target, the ball released from higher up
  request.ball_z = 6.0;
  request.target_x = 1.0;
  long allocations = 0;
  *torque_sum = 0.0;
  unsigned seen = 0;
  RobotState s = testing::PoseState(0.0, c.stand.crouch_height);
  for (int k = 0; k < 3200; ++k) {
    const double t = 1e-3 * k;
    if (k == 600) m.ReleaseBall(t_release, request);
    s.t = t;
    const double t_rel = t - t_release;
    const bool airborne =
        m.events().jumped && t_rel > m.plan().t_takeoff - 0.005 && t_rel < m.plan().t_hit + 0.2;
    s.contact.fill(!airborne);
    s.dq.setConstant(0.1 * std::sin(t));
    g_allocations = 0;
    g_counting = true;
    const JointCommand cmd = m.Compute(s);
    g_counting = false;
    allocations += g_allocations.load();
    seen |= 1u << static_cast<int>(m.phase());
    *torque_sum += cmd.tau.norm();
  }
  *phases_seen = __builtin_popcount(seen);
  *why = m.events().no_jump_reason;
  return allocations;
}

TEST(ControlNoAlloc, WholeEpisodeWithTheOpenLoopJump) {
  PlanFeedforwardJump jump{RobotParams{}};
  int phases = 0;
  double torque = 0.0;
  std::string why;
  EXPECT_EQ(Episode(jump, &phases, &torque, &why), 0);
  EXPECT_GT(torque, 0.0);
  EXPECT_EQ(phases, 9) << why;  // every phase but "hold" ran
}

TEST(ControlNoAlloc, WholeEpisodeWithTheMpc) {
  MpcJump jump(JumpMpcParams{}, RobotParams{}, WorldParams{});
  int phases = 0;
  double torque = 0.0;
  std::string why;
  EXPECT_EQ(Episode(jump, &phases, &torque, &why), 0);
  EXPECT_GT(torque, 0.0);
  EXPECT_EQ(phases, 9) << why;
}

}  // namespace
}  // namespace bbq
