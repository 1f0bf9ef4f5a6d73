// main() of the test binaries that run MuJoCo: see tests/mujoco_warnings.h.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <atomic>

#include "mujoco_warnings.h"

namespace bbq::testing {
namespace {

std::atomic<int> expected_depth{0};
std::atomic<int> warnings_this_test{0};

void FailOnWarning(const char* msg) {
  ++warnings_this_test;
  if (expected_depth.load() == 0) ADD_FAILURE() << "MuJoCo warning: " << msg;
}

class MujocoWarningListener : public ::testing::EmptyTestEventListener {
  void OnTestStart(const ::testing::TestInfo&) override {
    expected_depth = 0;
    warnings_this_test = 0;
  }
};

}  // namespace

ScopedMujocoWarningsExpected::ScopedMujocoWarningsExpected() {
  ++expected_depth;
}
ScopedMujocoWarningsExpected::~ScopedMujocoWarningsExpected() {
  --expected_depth;
}
int MujocoWarningsThisTest() {
  return warnings_this_test.load();
}

}  // namespace bbq::testing

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  // Before any Simulation: InstallMujocoHandlers (sim/mujoco_handles.h) keeps a handler the
  // program installed.
  mju_user_warning = bbq::testing::FailOnWarning;
  ::testing::UnitTest::GetInstance()->listeners().Append(new bbq::testing::MujocoWarningListener);
  return RUN_ALL_TESTS();
}
