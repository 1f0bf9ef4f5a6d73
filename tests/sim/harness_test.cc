// The MuJoCo harness: latency, torque clamping, the ball releaser, seeded noise, contact
// flags, and that MuJoCo warnings are caught (the check itself can fail).
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cstring>
#include <string>

#include "../mujoco_warnings.h"
#include "bbq/control/stand.h"
#include "bbq/sim/mujoco_handles.h"
#include "bbq/sim/simulation.h"
#include "bbq/system/config.h"
#include "bbq/system/setups.h"

namespace bbq {
namespace {

Config Defaults() {
  return LoadConfigOrDefault("");
}

BallRelease FarAway() {
  BallRelease r;
  r.time = 1e9;
  r.p_W = Eigen::Vector3d(5, 5, 1);
  return r;
}

// A deliberately broken model: 10 spheres resting on a plane with room for 2 contacts.
TEST(Harness, WarningCheckCatchesContactBufferFull) {
  InstallMujocoHandlers();
  std::string xml =
      "<mujoco><size nconmax=\"2\"/><worldbody><geom type=\"plane\" size=\"1 1 .1\"/>";
  for (int i = 0; i < 10; ++i)
    xml += "<body pos=\"" + std::to_string(0.1 * i) +
           " 0 0.05\"><freejoint/><geom type=\"sphere\" size=\"0.05\"/></body>";
  xml += "</worldbody></mujoco>";
  const std::string path = ::testing::TempDir() + "/contactfull.xml";
  FILE* f = std::fopen(path.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fputs(xml.c_str(), f);
  std::fclose(f);
  char err[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof(err));
  ASSERT_NE(m, nullptr) << err;
  mjData* d = mj_makeData(m);
  {
    const testing::ScopedMujocoWarningsExpected expected;  // provoked: the check must see it
    for (int k = 0; k < 10; ++k) mj_step(m, d);
  }
  EXPECT_GT(testing::MujocoWarningsThisTest(), 0);  // the tests' handler saw it too
  EXPECT_GT(MujocoWarningCount(d), 0);
  EXPECT_NE(MujocoWarningText(d).find("CONTACTFULL"), std::string::npos);
  mj_deleteData(d);
  mj_deleteModel(m);
}

TEST(Harness, LatencyDelaysTheCommandAndTorquesAreClamped) {
  Config c = Defaults();
  c.sim.latency_ms = 8.0;
  c.sim.motor_speed_limit = false;
  Simulation sim(SimSetupOf(c));
  sim.Reset(FarAway());
  // From t = 0.1 s ask 100 N m on every joint (above every limit); zero before.
  auto f = [](const RobotState& s) {
    JointCommand cmd;
    if (s.t >= 0.1 - 1e-9) cmd.tau.setConstant(100.0);
    return cmd;
  };
  FunctionController<decltype(f)> ctl(f, "test");
  double t_first = -1.0;
  while (sim.time() < 0.15) {
    const double t = sim.time();
    const TickInfo info = sim.Tick(ctl);
    if (t_first < 0 && info.tau_applied.cwiseAbs().maxCoeff() > 0) {
      t_first = t;
      for (int k = 0; k < kNumJoints; ++k)
        EXPECT_DOUBLE_EQ(info.tau_applied[k], sim.TorqueLimit(k));
    }
  }
  // The command computed at 0.100 s acts from the physics step at 0.108 s, i.e. in the tick
  // that starts at 0.108 s, not earlier.
  EXPECT_NEAR(t_first, 0.108, 1e-6);
  EXPECT_DOUBLE_EQ(sim.TorqueLimit(0), c.robot.hip_thigh_torque_limit);
  EXPECT_DOUBLE_EQ(sim.TorqueLimit(2), c.robot.calf_torque_limit);
}

TEST(Harness, TorqueSpeedLimitCutsMotoringTorque) {
  Config c = Defaults();
  c.sim.motor_speed_limit = true;
  c.sim.noise_joint_vel = 0.0;
  Simulation sim(SimSetupOf(c));
  sim.Reset(FarAway());
  // Lift the robot high so the legs swing freely; drive the calf hard one way.
  Vector12d q = Vector12d::Zero();
  for (int i = 0; i < kNumLegs; ++i) q[3 * i + 2] = -1.6;
  sim.SetRobotPose(Eigen::Vector3d(0, 0, 3.0), Eigen::Quaterniond::Identity(), q);
  auto f = [](const RobotState&) {
    JointCommand cmd;
    cmd.tau[2] = 44.4;  // FR calf: extend
    return cmd;
  };
  FunctionController<decltype(f)> ctl(f, "test");
  double max_w = 0.0;
  bool cut = false;
  for (int k = 0; k < 60; ++k) {
    const TickInfo info = sim.Tick(ctl);
    const double w = sim.TrueState().dq[2];
    max_w = std::max(max_w, w);
    if (w > 0.8 * c.robot.calf_speed_limit && info.tau_applied[2] < 0.9 * 44.4) cut = true;
    if (sim.TrueState().q[2] > -0.8) break;  // before the joint limit
  }
  EXPECT_TRUE(cut) << "max calf speed " << max_w;
  EXPECT_LT(max_w, c.robot.calf_speed_limit * 1.05);
}

TEST(Harness, BallHeldUntilReleaseThenFree) {
  Config c = Defaults();
  Simulation sim(SimSetupOf(c));
  BallRelease r;
  r.time = 0.2;
  r.p_W = Eigen::Vector3d(1.0, 0.5, 1.5);
  r.v_W = Eigen::Vector3d(0.3, 0.0, 2.0);
  sim.Reset(r);
  StandController stand(c.control.stand, c.robot, c.world);
  ControllerRef<StandController> ctl(stand);
  while (sim.time() < 0.2 - 1e-9) {
    sim.Tick(ctl);
    EXPECT_LT((sim.Ball().p_W - r.p_W).norm(), 1e-5);
    EXPECT_FALSE(sim.BallReleased());
  }
  sim.Tick(ctl);
  EXPECT_TRUE(sim.BallReleased());
  // After release: ballistic (no drag): v = v0 - g t.
  while (sim.time() < 0.5 - 1e-9) sim.Tick(ctl);
  const double dt = sim.time() - 0.2;
  EXPECT_NEAR(sim.Ball().v_W.z(), r.v_W.z() - c.world.gravity * dt, 1e-3);
  EXPECT_NEAR(sim.Ball().v_W.x(), r.v_W.x(), 1e-9);
  EXPECT_NEAR(sim.Ball().p_W.x(), r.p_W.x() + r.v_W.x() * dt, 1e-3);
}

TEST(Harness, NoiseIsSeededAndReproducible) {
  Config c = Defaults();
  auto first_measurements = [&](int seed) {
    c.sim.seed = seed;
    Simulation sim(SimSetupOf(c));
    sim.Reset(FarAway());
    std::vector<double> seen;
    auto f = [&](const RobotState& s) {
      seen.push_back(s.q[1]);
      return JointCommand{};
    };
    FunctionController<decltype(f)> ctl(f, "test");
    for (int k = 0; k < 5; ++k) sim.Tick(ctl);
    return seen;
  };
  EXPECT_EQ(first_measurements(7), first_measurements(7));
  EXPECT_NE(first_measurements(7), first_measurements(8));
}

// A whole waiting episode with a ball dropped on the trunk: the stand holds, the ball bounces
// off the trunk with the calibrated restitution, and MuJoCo raises no warning.
TEST(Harness, BallOnCrouchedRobotNoWarnings) {
  Config c = Defaults();
  Simulation sim(SimSetupOf(c));
  BallRelease r;
  r.time = 2.6;  // crouched by then
  r.p_W = Eigen::Vector3d(0.05, 0.0, 1.3);
  sim.Reset(r);
  StandController stand(c.control.stand, c.robot, c.world);
  ControllerRef<StandController> ctl(stand);
  bool hit = false;
  double vz_before = 0.0, vz_after = 0.0;
  while (sim.time() < 3.5) {
    const double vz = sim.Ball().v_W.z();
    const TickInfo info = sim.Tick(ctl);
    if (info.ball_trunk_contact && !hit) {
      hit = true;
      vz_before = vz;
    }
    if (hit && vz_after == 0.0 && !info.ball_trunk_contact) vz_after = sim.Ball().v_W.z();
    for (int i = 0; i < kNumLegs; ++i) ASSERT_TRUE(sim.TrueState().contact[i]);
  }
  ASSERT_TRUE(hit);
  EXPECT_LT(vz_before, -3.0);
  // The trunk moves a little under the hit, so allow a bit more than the calibration's 0.02.
  EXPECT_NEAR(-vz_after / vz_before, c.collision.restitution, 0.04);
  EXPECT_EQ(sim.WarningCount(), 0) << sim.WarningText();
}

}  // namespace
}  // namespace bbq
