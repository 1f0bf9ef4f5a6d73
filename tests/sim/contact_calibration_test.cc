// Ball-trunk contact calibration (DESIGN.md §3.1, §6): the ball is thrown at a fixed box with the
// trunk's size at several speeds and angles, with the contact parameters and the step of the
// shipped config, and the measured restitution e and tangential keep k_t are compared with the
// planner's collision law
//   v+_n = -e v-_n + (1 + e) v_p,n,      v+_t = v_p,t + k_t (v-_t - v_p,t)
// (here v_p = 0: the trunk is fixed, i.e. infinitely heavier than the ball; the law is Galilean,
// so this is the same as any trunk velocity). Gravity is off so that only the impact acts: the
// planner's law is instantaneous.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "bbq/sim/mujoco_handles.h"
#include "bbq/sim/simulation.h"
#include "bbq/system/config.h"
#include "bbq/system/setups.h"

namespace bbq {
namespace {

// The inline scene: a static trunk-sized box and the ball, with the config's parameters.
std::string CalibrationMjcf(const Config& c) {
  const SimParams& s = c.sim;
  char buf[4096];
  std::snprintf(buf, sizeof(buf),
                R"(<mujoco>
  <option timestep="%.9g" gravity="0 0 0" cone="elliptic" impratio="%.9g" noslip_iterations="%d"/>
  <worldbody>
    <geom name="trunk" type="box" size="%.9g %.9g %.9g" contype="0" conaffinity="0"/>
    <body name="ball" pos="0 0 1">
      <freejoint/>
      <inertial pos="0 0 0" mass="%.9g" diaginertia="1e-5 1e-5 1e-5"/>
      <geom name="ball" type="sphere" size="%.9g" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
  <contact>
    <pair geom1="ball" geom2="trunk" condim="1" solref="%.9g %.9g" solimp="%.9g %.9g %.9g"/>
  </contact>
</mujoco>)",
                s.timestep, s.impratio, s.noslip_iterations, c.robot.trunk_length / 2,
                c.robot.trunk_width / 2, c.robot.trunk_height / 2, c.ball.mass, c.ball.radius,
                s.ball_trunk_solref[0], s.ball_trunk_solref[1], s.ball_trunk_solimp[0],
                s.ball_trunk_solimp[1], s.ball_trunk_solimp[2]);
  return buf;
}

struct Bounce {
  double e = 0.0, k_t = 0.0;
  double max_penetration = 0.0;  // m
  int warnings = 0;
};

// Ball centre starts 2 mm above contact on the top face, moving at `speed` with the incoming
// direction `angle` from the downward normal, in the x-z plane.
Bounce Throw(const mjModel* m, double speed, double angle) {
  mjData* d = mj_makeData(m);
  const double r = m->geom_size[3 * mj_name2id(m, mjOBJ_GEOM, "ball")];
  const double top = m->geom_size[3 * mj_name2id(m, mjOBJ_GEOM, "trunk") + 2];
  const double vn = -speed * std::cos(angle), vt = speed * std::sin(angle);
  d->qpos[0] = -0.05;  // x: slide along the face, stay on the top face
  d->qpos[2] = top + r + 0.002;
  d->qvel[0] = vt;
  d->qvel[2] = vn;
  mj_forward(m, d);
  Bounce b;
  bool touched = false;
  for (int k = 0; k < 20000; ++k) {
    mj_step(m, d);
    const double pen = top + r - d->qpos[2];
    b.max_penetration = std::max(b.max_penetration, pen);
    if (d->ncon > 0) touched = true;
    if (touched && d->ncon == 0) break;  // separated
  }
  b.e = -d->qvel[2] / vn;
  b.k_t = std::abs(vt) > 1e-9 ? d->qvel[0] / vt : 1.0;
  b.warnings = MujocoWarningCount(d);
  mj_deleteData(d);
  return b;
}

// Per robot (its trunk box and its config: a robot's tuning.yaml may change the contact).
class ContactCalibration : public ::testing::TestWithParam<const char*> {};

TEST_P(ContactCalibration, BallTrunkMatchesPlannerCollisionLaw) {
  InstallMujocoHandlers();
  const Config config = LoadConfigOrDefault("", GetParam());
  char err[1000] = "";
  mjModel* m = nullptr;
  {
    mjVFS vfs;
    mj_defaultVFS(&vfs);
    const std::string xml = CalibrationMjcf(config);
    ASSERT_EQ(mj_makeEmptyFileVFS(&vfs, "calib.xml", static_cast<int>(xml.size())), 0);
    std::memcpy(vfs.filedata[vfs.nfile - 1], xml.data(), xml.size());
    m = mj_loadXML("calib.xml", &vfs, err, sizeof(err));
    mj_deleteVFS(&vfs);
  }
  ASSERT_NE(m, nullptr) << err;
  const double e_cfg = config.collision.restitution, kt_cfg = config.collision.tangential_keep;
  double e_min = 1e9, e_max = -1e9;
  std::vector<double> es;
  for (double speed : {1.0, 2.0, 3.0, 4.0, 5.0, 6.0}) {
    for (double angle_deg : {0.0, 30.0, 60.0}) {
      const Bounce b = Throw(m, speed, angle_deg * M_PI / 180.0);
      std::printf("speed %.1f m/s angle %2.0f deg: e %.4f k_t %.4f penetration %.1f mm\n", speed,
                  angle_deg, b.e, b.k_t, 1e3 * b.max_penetration);
      // The step quantises the ~4-8 ms impact: single throws scatter up to +0.021 above the
      // mode (e.g. 4 m/s at 30 deg); the config is the mode, checked by the median below.
      EXPECT_NEAR(b.e, e_cfg, 0.025) << "speed " << speed << " angle " << angle_deg;
      es.push_back(b.e);
      EXPECT_NEAR(b.k_t, kt_cfg, 0.02) << "speed " << speed << " angle " << angle_deg;
      EXPECT_LT(b.max_penetration, config.ball.radius / 2);
      EXPECT_EQ(b.warnings, 0);
      e_min = std::min(e_min, b.e);
      e_max = std::max(e_max, b.e);
    }
  }
  std::sort(es.begin(), es.end());
  const double median = es[es.size() / 2];
  std::printf("e in [%.4f, %.4f], median %.4f, config %.4f\n", e_min, e_max, median, e_cfg);
  EXPECT_NEAR(median, e_cfg, 0.003);
  mj_deleteModel(m);
}

// The calibration scene uses what the harness applies to the robot's scene.xml: same pair
// values.
TEST_P(ContactCalibration, SceneUsesTheCalibratedPair) {
  const Config config = LoadConfigOrDefault("", GetParam());
  Simulation sim(SimSetupOf(config));
  const mjModel* m = sim.handles().m;
  const int p = mj_name2id(m, mjOBJ_PAIR, "ball_trunk");
  ASSERT_GE(p, 0);
  EXPECT_EQ(m->pair_dim[p], 1);  // frictionless: tangential velocity kept
  EXPECT_DOUBLE_EQ(m->pair_solref[mjNREF * p], config.sim.ball_trunk_solref[0]);
  EXPECT_DOUBLE_EQ(m->pair_solref[mjNREF * p + 1], config.sim.ball_trunk_solref[1]);
  for (int k = 0; k < 3; ++k)
    EXPECT_DOUBLE_EQ(m->pair_solimp[mjNIMP * p + k], config.sim.ball_trunk_solimp[k]);
  EXPECT_DOUBLE_EQ(m->opt.timestep, config.sim.timestep);
  // The trunk geometry is the one calibrated.
  const int g = mj_name2id(m, mjOBJ_GEOM, "trunk");
  EXPECT_DOUBLE_EQ(2 * m->geom_size[3 * g + 2], config.robot.trunk_height);
  EXPECT_DOUBLE_EQ(2 * m->geom_size[3 * g], config.robot.trunk_length);
}

INSTANTIATE_TEST_SUITE_P(Robots, ContactCalibration, ::testing::Values("aliengo", "go2"),
                         [](const ::testing::TestParamInfo<const char*>& param_info) {
                           return std::string(param_info.param);
                         });

}  // namespace
}  // namespace bbq
