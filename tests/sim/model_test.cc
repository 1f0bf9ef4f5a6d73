// models/aliengo/aliengo.xml against the URDF it was written from
// (models/aliengo/urdf/aliengo.urdf).
//
// The URDF is loaded by MuJoCo itself with fusestatic off, so every URDF link is its own body;
// this test then lumps the links hanging by fixed joints (rotors, feet, imu, base) into the
// body that owns them, independently of models/gen_robot.py, and compares mass, CoM and full
// inertia tensor of each of our bodies, plus joint axes, offsets, limits and motors.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <Eigen/Dense>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "bbq/io/config.h"
#include "bbq/model/params.h"
#include "bbq/sim/mujoco_handles.h"
#include "bbq/sim/simulation.h"

namespace bbq {
namespace {

struct Lumped {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      // in the owner body's frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about com, owner frame axes
};

Eigen::Matrix3d Mat(const double* x) {
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(x);
}

// Lumps the bodies of `m` into their owners (first ancestor with a joint; the root chain is
// named "trunk"), evaluated at qpos0.
std::map<std::string, Lumped> LumpBodies(const mjModel* m) {
  mjData* d = mj_makeData(m);
  mj_forward(m, d);
  auto owner = [&](int b) {
    while (m->body_jntnum[b] == 0 && m->body_parentid[b] != 0) b = m->body_parentid[b];
    return b;
  };
  auto owner_name = [&](int b) {
    const int o = owner(b);
    if (m->body_jntnum[o] == 0 || m->jnt_type[m->body_jntadr[o]] == mjJNT_FREE)
      return std::string("trunk");
    return std::string(mj_id2name(m, mjOBJ_BODY, o));
  };
  // Frame of each owner: the body that carries the joint, or the trunk body for the root.
  std::map<std::string, int> frame;
  for (int b = 1; b < m->nbody; ++b) {
    const std::string name = mj_id2name(m, mjOBJ_BODY, b);
    const std::string o = owner_name(b);
    if (name == o) frame[o] = b;
  }
  std::map<std::string, std::vector<int>> members;
  for (int b = 1; b < m->nbody; ++b) members[owner_name(b)].push_back(b);
  std::map<std::string, Lumped> out;
  for (auto& [o, bodies] : members) {
    const int f = frame.at(o);
    const Eigen::Vector3d p_f(d->xpos + 3 * f);
    const Eigen::Matrix3d R_f = Mat(d->xmat + 9 * f);
    Lumped L;
    for (int b : bodies) L.mass += m->body_mass[b];
    for (int b : bodies)
      L.com +=
          m->body_mass[b] / L.mass * (R_f.transpose() * (Eigen::Vector3d(d->xipos + 3 * b) - p_f));
    for (int b : bodies) {
      const Eigen::Matrix3d R = R_f.transpose() * Mat(d->ximat + 9 * b);
      const Eigen::Matrix3d I_b =
          R * Eigen::Vector3d(m->body_inertia + 3 * b).asDiagonal() * R.transpose();
      const Eigen::Vector3d c = R_f.transpose() * (Eigen::Vector3d(d->xipos + 3 * b) - p_f) - L.com;
      L.inertia += I_b + m->body_mass[b] *
                             (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    }
    out[o] = L;
  }
  mj_deleteData(d);
  return out;
}

mjModel* LoadUrdfUnfused() {
  std::ifstream in(ResolveSourcePath("models/aliengo/urdf/aliengo.urdf"));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string urdf = ss.str();
  const std::string tag = "<robot name=\"aliengo\">";
  const size_t at = urdf.find(tag);
  EXPECT_NE(at, std::string::npos);
  urdf.insert(at + tag.size(),
              "<mujoco><compiler fusestatic=\"false\" discardvisual=\"true\"/></mujoco>");
  const std::string path = testing::TempDir() + "/aliengo_unfused.urdf";
  std::ofstream(path) << urdf;
  char err[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof(err));
  EXPECT_NE(m, nullptr) << err;
  return m;
}

mjModel* LoadOurs() {
  char err[1000] = "";
  mjModel* m = mj_loadXML(ResolveSourcePath("models/aliengo/aliengo.xml").c_str(), nullptr, err,
                          sizeof(err));
  EXPECT_NE(m, nullptr) << err;
  return m;
}

TEST(AliengoModel, BodiesMatchUrdfWithRotorsLumped) {
  mjModel* urdf = LoadUrdfUnfused();
  mjModel* ours = LoadOurs();
  ASSERT_TRUE(urdf && ours);
  EXPECT_EQ(urdf->nbody,
            1 + 3 + 4 * 7);  // world, base, trunk, imu; per leg 3 links + 3 rotors + foot
  const auto ref = LumpBodies(urdf);
  const auto got = LumpBodies(ours);
  ASSERT_EQ(ref.size(), 13u);
  ASSERT_EQ(got.size(), 13u);
  double total = 0.0;
  for (const auto& [name, r] : ref) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(got.count(name));
    const Lumped& g = got.at(name);
    EXPECT_NEAR(g.mass, r.mass, 1e-9);
    EXPECT_LT((g.com - r.com).norm(), 1e-8);
    // MuJoCo diagonalises each inertia iteratively (and stores principal axes), so the
    // round trip is exact to ~5e-7 relative, not to machine precision (a lumping
    // error, e.g. a rotor 1 cm off, would be ~1e-5 absolute).
    const double tol = 1e-10 + 2e-6 * r.inertia.cwiseAbs().maxCoeff();
    EXPECT_LT((g.inertia - r.inertia).cwiseAbs().maxCoeff(), tol) << g.inertia << "\nvs\n"
                                                                  << r.inertia;
    total += g.mass;
  }
  EXPECT_NEAR(total, 24.937, 1e-9);
  EXPECT_NEAR(mj_getTotalmass(ours), 24.937, 1e-9);
  EXPECT_NEAR(RobotParams{}.mass, mj_getTotalmass(ours), 1e-9);
  mj_deleteModel(urdf);
  mj_deleteModel(ours);
}

TEST(AliengoModel, JointsLimitsAndLegGeometryMatchUrdf) {
  mjModel* urdf = LoadUrdfUnfused();
  mjModel* ours = LoadOurs();
  ASSERT_TRUE(urdf && ours);
  const RobotParams rp;
  mjData* du = mj_makeData(urdf);
  mjData* dm = mj_makeData(ours);
  mj_forward(urdf, du);
  mj_forward(ours, dm);
  EXPECT_EQ(ours->njnt, 13);  // free + 12
  EXPECT_EQ(ours->nu, 12);
  const char* legs[] = {"FR", "FL", "RR", "RL"};
  const char* joints[] = {"hip", "thigh", "calf"};
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 3; ++j) {
      const std::string name = std::string(legs[i]) + "_" + joints[j] + "_joint";
      SCOPED_TRACE(name);
      const int ju = mj_name2id(urdf, mjOBJ_JOINT, name.c_str());
      const int jm = mj_name2id(ours, mjOBJ_JOINT, name.c_str());
      ASSERT_GE(ju, 0);
      ASSERT_GE(jm, 0);
      // Controller joint index 3 i + j is MuJoCo dof 6 + 3 i + j and actuator 3 i + j.
      EXPECT_EQ(ours->jnt_dofadr[jm], 6 + 3 * i + j);
      EXPECT_EQ(ours->actuator_trnid[2 * (3 * i + j)], jm);
      EXPECT_EQ(ours->jnt_limited[jm], urdf->jnt_limited[ju]);
      EXPECT_EQ(ours->jnt_limited[jm], j != 1);  // thigh continuous in the URDF
      if (ours->jnt_limited[jm]) {
        EXPECT_NEAR(ours->jnt_range[2 * jm], urdf->jnt_range[2 * ju], 1e-8);
        EXPECT_NEAR(ours->jnt_range[2 * jm + 1], urdf->jnt_range[2 * ju + 1], 1e-8);
      }
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(ours->jnt_axis[3 * jm + k], urdf->jnt_axis[3 * ju + k], 1e-12);
      // Joint offsets from the parent joint (or trunk origin), in the trunk frame at q = 0.
      const int bu = urdf->jnt_bodyid[ju], bm = ours->jnt_bodyid[jm];
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(ours->body_pos[3 * bm + k], urdf->body_pos[3 * bu + k], 1e-12);
      const double limit = j == 2 ? rp.calf_torque_limit : rp.hip_thigh_torque_limit;
      EXPECT_NEAR(ours->actuator_ctrlrange[2 * (3 * i + j)], -limit, 1e-12);
      EXPECT_NEAR(ours->actuator_ctrlrange[2 * (3 * i + j) + 1], limit, 1e-12);
    }
    // Leg lengths and offsets against RobotParams (what planner and kinematics use).
    const std::string leg = legs[i];
    const int hip = mj_name2id(ours, mjOBJ_BODY, (leg + "_hip").c_str());
    const int thigh = mj_name2id(ours, mjOBJ_BODY, (leg + "_thigh").c_str());
    const int calf = mj_name2id(ours, mjOBJ_BODY, (leg + "_calf").c_str());
    const int foot = mj_name2id(ours, mjOBJ_GEOM, (leg + "_foot").c_str());
    EXPECT_NEAR(std::abs(ours->body_pos[3 * hip]), rp.hip_x, 1e-12);
    EXPECT_NEAR(std::abs(ours->body_pos[3 * hip + 1]), rp.hip_y, 1e-12);
    EXPECT_NEAR(std::abs(ours->body_pos[3 * thigh + 1]), rp.thigh_offset_y, 1e-12);
    EXPECT_NEAR(Eigen::Vector3d(ours->body_pos + 3 * calf).norm(), rp.thigh_length, 1e-12);
    EXPECT_NEAR(Eigen::Vector3d(ours->geom_pos + 3 * foot).norm(), rp.calf_length, 1e-12);
    EXPECT_NEAR(ours->geom_size[3 * foot], rp.foot_radius, 1e-12);
    // Foot position at q = 0 equals the URDF foot link's.
    const int foot_u = mj_name2id(urdf, mjOBJ_BODY, (leg + "_foot").c_str());
    const int trunk_u = mj_name2id(urdf, mjOBJ_BODY, "trunk");
    const int trunk_m = mj_name2id(ours, mjOBJ_BODY, "trunk");
    const Eigen::Vector3d pu =
        Eigen::Vector3d(du->xpos + 3 * foot_u) - Eigen::Vector3d(du->xpos + 3 * trunk_u);
    const Eigen::Vector3d pm =
        Eigen::Vector3d(dm->geom_xpos + 3 * foot) - Eigen::Vector3d(dm->xpos + 3 * trunk_m);
    EXPECT_LT((pu - pm).norm(), 1e-12);
  }
  const int trunk_geom = mj_name2id(ours, mjOBJ_GEOM, "trunk");
  EXPECT_NEAR(2 * ours->geom_size[3 * trunk_geom], rp.trunk_length, 1e-12);
  EXPECT_NEAR(2 * ours->geom_size[3 * trunk_geom + 1], rp.trunk_width, 1e-12);
  EXPECT_NEAR(2 * ours->geom_size[3 * trunk_geom + 2], rp.trunk_height, 1e-12);
  EXPECT_NEAR(ours->geom_size[3 * trunk_geom + 2], rp.contact_height, 1e-12);
  mj_deleteData(du);
  mj_deleteData(dm);
  mj_deleteModel(urdf);
  mj_deleteModel(ours);
}

TEST(AliengoModel, SceneHasSensorsBallAndContactOptions) {
  const Config config = LoadConfigOrDefault("");
  Simulation sim(config);
  const mjModel* m = sim.handles().m;
  EXPECT_EQ(m->opt.cone, mjCONE_ELLIPTIC);
  EXPECT_DOUBLE_EQ(m->opt.impratio, config.sim.impratio);
  EXPECT_DOUBLE_EQ(m->opt.timestep, config.sim.timestep);
  for (const char* s : {"imu_quat", "imu_gyro", "imu_acc", "FR_foot_touch", "FL_foot_touch",
                        "RR_foot_touch", "RL_foot_touch"})
    EXPECT_GE(mj_name2id(m, mjOBJ_SENSOR, s), 0) << s;
  const int ball = mj_name2id(m, mjOBJ_BODY, "ball");
  ASSERT_GE(ball, 0);
  EXPECT_NEAR(m->body_mass[ball], 0.057, 1e-12);
  EXPECT_NEAR(m->geom_size[3 * mj_name2id(m, mjOBJ_GEOM, "ball")], 0.0335, 1e-12);
  EXPECT_GE(mj_name2id(m, mjOBJ_PAIR, "ball_trunk"), 0);
  // Robot total mass unchanged by the scene (ball is a separate tree).
  EXPECT_NEAR(m->body_subtreemass[mj_name2id(m, mjOBJ_BODY, "trunk")], 24.937, 1e-9);
}

}  // namespace
}  // namespace bbq
