// Every MuJoCo warning fails the test that raised it (issue #10 §3): the test binaries that run
// MuJoCo (tests/sim, tests/cli, tests/report) use tests/mujoco_warnings_main.cc as their main,
// which installs a MuJoCo warning handler reporting each warning as a failure of the running
// test (MuJoCo raises a warning of a kind the first time it happens in an mjData), and a
// listener that clears the expectation below at every test's start.
#pragma once

namespace bbq::testing {

// In scope, MuJoCo warnings are expected (a test that provokes one on purpose) and fail nothing.
class ScopedMujocoWarningsExpected {
 public:
  ScopedMujocoWarningsExpected();
  ~ScopedMujocoWarningsExpected();
  ScopedMujocoWarningsExpected(const ScopedMujocoWarningsExpected&) = delete;
  ScopedMujocoWarningsExpected& operator=(const ScopedMujocoWarningsExpected&) = delete;
};

// Warnings seen since the running test started (expected ones included).
int MujocoWarningsThisTest();

}  // namespace bbq::testing
