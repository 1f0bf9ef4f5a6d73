// Standing and waiting crouched (the figures of issue #3): once in the crouch, trunk height
// within 1 cm of that pose and |roll|, |pitch| < 0.02 rad for 10 s of simulated time, feet do
// not creep; with 0, 8, 16 and 20 ms loop latency (known to the controller), sensor noise on;
// no MuJoCo warning.
#include <gtest/gtest.h>

#include <cmath>

#include "bbq/control/stand.h"
#include "bbq/sim/simulation.h"
#include "bbq/system/config.h"
#include "bbq/system/setups.h"

namespace bbq {
namespace {

Eigen::Vector3d RollPitchYaw(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.toRotationMatrix();
  return Eigen::Vector3d(std::atan2(R(2, 1), R(2, 2)), std::asin(-std::clamp(R(2, 0), -1.0, 1.0)),
                         std::atan2(R(1, 0), R(0, 0)));
}

class StandingTest : public testing::TestWithParam<double> {};

TEST_P(StandingTest, HoldsCrouchTenSeconds) {
  Config config = LoadConfigOrDefault("");
  config.sim.latency_ms = GetParam();
  Simulation sim(SimSetupOf(config));
  BallRelease far;  // the ball stays held far away, never released
  far.time = 1e9;
  far.p_W = Eigen::Vector3d(5, 5, 1);
  sim.Reset(far);
  StandController stand(config.control.stand, config.robot, config.world, 1e-3 * GetParam());
  ControllerRef<StandController> ctl(stand);

  // Rise, hold, lower, then 0.5 s to settle into the crouch.
  sim.Tick(ctl);
  const double t_pose = stand.CrouchTime() + 0.5;
  while (sim.time() < t_pose - 1e-9) sim.Tick(ctl);
  EXPECT_EQ(stand.Phase(), "wait");
  const RobotState s0 = sim.TrueState();
  const auto feet0 = sim.FootPositions();
  const Eigen::Vector3d com0 = sim.RobotCoM();

  double max_dz = 0, max_tilt = 0, max_creep = 0, late_creep = 0;
  std::array<Eigen::Vector3d, kNumLegs> feet5 = feet0;
  while (sim.time() < t_pose + 10.0 - 1e-9) {
    sim.Tick(ctl);
    const RobotState s = sim.TrueState();
    max_dz = std::max(max_dz, std::abs(s.p_WB.z() - s0.p_WB.z()));
    const Eigen::Vector3d rpy = RollPitchYaw(s.q_WB);
    max_tilt = std::max({max_tilt, std::abs(rpy.x()), std::abs(rpy.y())});
    const auto feet = sim.FootPositions();
    if (s.t < t_pose + 5.0) feet5 = feet;
    for (int i = 0; i < kNumLegs; ++i) {
      max_creep = std::max(max_creep, (feet[i] - feet0[i]).head<2>().norm());
      if (s.t >= t_pose + 5.0)
        late_creep = std::max(late_creep, (feet[i] - feet5[i]).head<2>().norm());
    }
    for (int i = 0; i < kNumLegs; ++i) ASSERT_TRUE(s.contact[i]) << "foot " << i << " t " << s.t;
  }
  RecordProperty("trunk_z", std::to_string(s0.p_WB.z()));
  std::printf(
      "latency %.0f ms: trunk z %.4f m, CoM z %.4f m, max |dz| %.2e m, max tilt %.2e rad, "
      "max foot creep %.2e m (%.2e m in the last 5 s)\n",
      GetParam(), s0.p_WB.z(), com0.z(), max_dz, max_tilt, max_creep, late_creep);
  EXPECT_LT(max_dz, 0.01);
  EXPECT_LT(max_tilt, 0.02);
  // Feet stay put (without the noslip solver they creep ~0.2 mm/s; see sim/params.h).
  EXPECT_LT(max_creep, 0.001);
  EXPECT_LT(late_creep, 0.0002);
  EXPECT_EQ(sim.WarningCount(), 0) << sim.WarningText();
  // The crouch reached is the configured one: hip-to-foot height within 1 cm.
  const double hip_to_foot = s0.p_WB.z() - config.robot.foot_radius;
  EXPECT_NEAR(hip_to_foot, config.control.stand.CrouchHeight(config.robot), 0.01);
}

INSTANTIATE_TEST_SUITE_P(Latency, StandingTest, testing::Values(0.0, 8.0, 16.0, 20.0),
                         [](const testing::TestParamInfo<double>& i) {
                           return "latency_" + std::to_string(static_cast<int>(i.param)) + "ms";
                         });

}  // namespace
}  // namespace bbq
