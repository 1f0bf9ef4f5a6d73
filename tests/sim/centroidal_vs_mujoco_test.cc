// The centroidal estimate (model/centroidal.h, built from robot.yaml's bodies) against MuJoCo's
// own computation on the robot's MJCF, for each robot: at random base and joint states,
// subtree_com, subtree_linvel and subtree_angmom of the trunk body (mj_kinematics, mj_comPos,
// mj_comVel, mj_subtreeVel) and the composite inertia about the CoM (the sum of MuJoCo's cinert,
// com-based inertias about the trunk's subtree CoM). Also the Simulation's TrueState with a
// truth (its scaled bodies) against the MuJoCo model it simulates.
//
// MuJoCo does not keep an MJCF's fullinertia: it diagonalises it (body_inertia, body_iquat) by
// an iterative eigensolver that stops at ~5e-7 of the largest entry (Aliengo's trunk: I_xy
// 0.0016847757 in the MJCF and robot.yaml, 0.0016848986 in MuJoCo), so the MJCF's own inertia
// and MuJoCo's differ by ~1e-7 kg m^2 and the whole robot's L by ~1e-6 kg m^2/s. The comparison
// is therefore made in two parts: the module with every figure of robot.yaml but the inertias
// replaced by MuJoCo's compiled ones agrees with MuJoCo to 1e-9 in all four quantities (the
// tree, the masses, CoMs, joint origins and axes, and the computation); robot.yaml's inertias
// are the MJCF's compiled ones to MuJoCo's diagonalisation (as tests/sim/model_test.cc checks
// the lumping).
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <random>
#include <string>

#include "bbq/control/robot_state.h"
#include "bbq/model/centroidal.h"
#include "bbq/sim/mujoco_handles.h"
#include "bbq/sim/randomize.h"
#include "bbq/sim/simulation.h"
#include "bbq/system/config.h"
#include "bbq/system/setups.h"

namespace bbq {
namespace {

// What MuJoCo computes for the robot's tree at the state in `d` (qpos, qvel set).
CentroidalState MuJoCoCentroidal(const mjModel* m, mjData* d) {
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_comVel(m, d);
  mj_subtreeVel(m, d);
  const int trunk = mj_name2id(m, mjOBJ_BODY, "trunk");
  CentroidalState c;
  c.com_W = Eigen::Vector3d(d->subtree_com + 3 * trunk);
  c.vcom_W = Eigen::Vector3d(d->subtree_linvel + 3 * trunk);
  c.L_W = Eigen::Vector3d(d->subtree_angmom + 3 * trunk);
  c.Ic_W.setZero();
  for (int b = 0; b < m->nbody; ++b) {
    if (m->body_rootid[b] != trunk) continue;
    const double* ci = d->cinert + 10 * b;  // (xx, yy, zz, xy, xz, yz, m c, m) about com_W
    Eigen::Matrix3d I;
    I << ci[0], ci[3], ci[4], ci[3], ci[1], ci[5], ci[4], ci[5], ci[2];
    c.Ic_W += I;
  }
  return c;
}

// MuJoCo's qpos and qvel address of each of the 12 leg joints.
struct Addresses {
  std::array<int, 12> qpos{}, dof{};
  explicit Addresses(const mjModel* m) {
    for (int k = 0; k < 12; ++k) {
      const std::string name = std::string(kLegNames[k / 3]) + "_" + kJointNames[k % 3] + "_joint";
      const int j = mj_name2id(m, mjOBJ_JOINT, name.c_str());
      EXPECT_GE(j, 0) << name;
      qpos[k] = m->jnt_qposadr[j];
      dof[k] = m->jnt_dofadr[j];
    }
  }
};

// The free joint is the first joint of the robot's MJCF and of the scene (qpos 0..6, qvel 0..5):
// position, quaternion (w x y z); linear velocity of the trunk origin in W, angular in B.
void SetState(const mjModel* m, mjData* d, const Addresses& a, const BaseJointState& x) {
  ASSERT_EQ(m->jnt_type[0], mjJNT_FREE);
  for (int k = 0; k < 3; ++k) d->qpos[k] = x.p_WB[k];
  d->qpos[3] = x.q_WB.w(), d->qpos[4] = x.q_WB.x(), d->qpos[5] = x.q_WB.y();
  d->qpos[6] = x.q_WB.z();
  for (int k = 0; k < 3; ++k) d->qvel[k] = x.v_WB[k], d->qvel[3 + k] = x.w_B[k];
  for (int k = 0; k < 12; ++k) {
    d->qpos[a.qpos[k]] = x.q[k];
    d->qvel[a.dof[k]] = x.dq[k];
  }
}

// A random state: anywhere within 2 m, any attitude, 3 m/s and 10 rad/s of base motion, joints
// anywhere in [-pi, pi] (the tree does not care for the limits) at up to 20 rad/s.
BaseJointState RandomState(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  BaseJointState x;
  x.p_WB = 2.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
  x.q_WB = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
  x.v_WB = 3.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
  x.w_B = 10.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
  for (int k = 0; k < 12; ++k) {
    x.q[k] = M_PI * u(rng);
    x.dq[k] = 20.0 * u(rng);
  }
  return x;
}

struct Errors {
  double com = 0, vcom = 0, L = 0, Ic = 0;
  void Add(const CentroidalState& a, const CentroidalState& b) {
    com = std::max(com, (a.com_W - b.com_W).cwiseAbs().maxCoeff());
    vcom = std::max(vcom, (a.vcom_W - b.vcom_W).cwiseAbs().maxCoeff());
    L = std::max(L, (a.L_W - b.L_W).cwiseAbs().maxCoeff());
    Ic = std::max(Ic, (a.Ic_W - b.Ic_W).cwiseAbs().maxCoeff());
  }
};

constexpr double kTol = 1e-9;  // m, m/s, kg m^2/s, kg m^2

// A body's inertia as MuJoCo compiled it, R(iquat) diag(body_inertia) R(iquat)^T, body axes.
Eigen::Matrix3d CompiledInertia(const mjModel* m, int b) {
  const Eigen::Quaterniond q(m->body_iquat[4 * b], m->body_iquat[4 * b + 1],
                             m->body_iquat[4 * b + 2], m->body_iquat[4 * b + 3]);
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  return R * Eigen::Vector3d(m->body_inertia + 3 * b).asDiagonal() * R.transpose();
}

// MuJoCo's body of robot.yaml's body k (0 the trunk, 1 + 3 i + j the leg bodies).
int MuJoCoBody(const mjModel* m, int k) {
  const char* name = k == 0 ? "trunk" : RobotBodiesParams::kLinkNames[k - 1];
  const int b = mj_name2id(m, mjOBJ_BODY, name);
  EXPECT_GE(b, 0) << name;
  return b;
}

RobotBodyParams& BodyOf(RobotBodiesParams& p, int k) {
  return k == 0 ? p.trunk : p.links[k - 1].body;
}

class Centroidal : public testing::TestWithParam<std::string> {};

TEST_P(Centroidal, MatchesMuJoCoAtRandomStates) {
  const std::string robot = GetParam();
  const Config config = LoadConfigOrDefault("", robot);
  char err[1000] = "";
  const std::string path = ResolveSourcePath("models/" + robot + "/" + robot + ".xml");
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof(err));
  ASSERT_NE(m, nullptr) << err;
  // robot.yaml's bodies with MuJoCo's compiled inertias (the header comment).
  RobotBodiesParams bodies = config.robot.bodies;
  for (int k = 0; k < CentroidalModel::kNumBodies; ++k) {
    const Eigen::Matrix3d I = CompiledInertia(m, MuJoCoBody(m, k));
    BodyOf(bodies, k).inertia = {I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)};
  }
  const CentroidalModel model(bodies);
  mjData* d = mj_makeData(m);
  const Addresses a(m);
  EXPECT_NEAR(model.mass(), mj_getTotalmass(m), 1e-12);
  std::mt19937 rng(7);
  Errors e;
  double L_max = 0.0;
  for (int n = 0; n < 1000; ++n) {
    const BaseJointState x = RandomState(rng);
    SetState(m, d, a, x);
    const CentroidalState ref = MuJoCoCentroidal(m, d);
    e.Add(model.Compute(x), ref);
    L_max = std::max(L_max, ref.L_W.norm());
  }
  std::printf(
      "%s: max |error| com %.3g m, vcom %.3g m/s, L %.3g kg m^2/s (|L| up to %.3g), "
      "Ic %.3g kg m^2\n",
      robot.c_str(), e.com, e.vcom, e.L, L_max, e.Ic);
  EXPECT_LT(e.com, kTol);
  EXPECT_LT(e.vcom, kTol);
  EXPECT_LT(e.L, kTol);
  EXPECT_LT(e.Ic, kTol);
  EXPECT_GT(L_max, 1.0);  // the states move: the comparison is not of zeros
  mj_deleteData(d);
  mj_deleteModel(m);
}

// robot.yaml's inertias (the MJCF's, from the URDF) are MuJoCo's compiled ones to MuJoCo's
// diagonalisation, ~5e-7 of the largest entry (the tolerance of tests/sim/model_test.cc).
TEST_P(Centroidal, RobotYamlInertiasAreMuJoCosToItsDiagonalisation) {
  const std::string robot = GetParam();
  RobotBodiesParams bodies = LoadConfigOrDefault("", robot).robot.bodies;
  const CentroidalModel model(bodies);
  char err[1000] = "";
  const std::string path = ResolveSourcePath("models/" + robot + "/" + robot + ".xml");
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof(err));
  ASSERT_NE(m, nullptr) << err;
  double worst = 0.0;
  for (int k = 0; k < CentroidalModel::kNumBodies; ++k) {
    const int b = MuJoCoBody(m, k);
    const Eigen::Matrix3d& I = model.body(k).inertia;
    const double error = (I - CompiledInertia(m, b)).cwiseAbs().maxCoeff();
    EXPECT_LT(error, 1e-10 + 2e-6 * I.cwiseAbs().maxCoeff()) << mj_id2name(m, mjOBJ_BODY, b);
    worst = std::max(worst, error);
    EXPECT_EQ(model.body(k).mass, m->body_mass[b]);  // the other figures: the same doubles
  }
  std::printf("%s: robot.yaml's inertias vs MuJoCo's compiled ones: max |error| %.3g kg m^2\n",
              robot.c_str(), worst);
  mj_deleteModel(m);
}

// With a truth (mass, inertia and trunk-CoM changes), TrueState's centroidal fields are the
// MuJoCo model's it simulates, and the measurement's (FillCentroidal) the nominal one's.
TEST_P(Centroidal, TrueStateFollowsTheTruthsModel) {
  const std::string robot = GetParam();
  const Config config = LoadConfigOrDefault("", robot);
  EpisodeTruth t;
  t.mass_scale = 1.1;
  t.inertia_scale = 0.9;
  t.trunk_com_dx_m = 0.01;
  Simulation sim(SimSetupOf(config), t);
  const mjModel* m = sim.handles().m;
  mjData* d = mj_makeData(m);  // the scene's: robot and ball
  mju_copy(d->qpos, sim.handles().d->qpos, m->nq);
  const Addresses a(m);
  std::mt19937 rng(11);
  Errors e_true, e_nominal;
  for (int n = 0; n < 100; ++n) {
    const BaseJointState x = RandomState(rng);
    SetState(m, d, a, x);
    const CentroidalState ref = MuJoCoCentroidal(m, d);
    // The simulation in that state (TrueState reads qpos and qvel only).
    SetState(m, sim.handles().d, a, x);
    RobotState s = sim.TrueState();
    e_true.Add(CentroidalState{s.com_W, s.vcom_W, s.L_W, s.Ic_W}, ref);
    // The measurement's view of the same state: the nominal bodies, not the truth's.
    sim.FillCentroidal(&s);
    e_nominal.Add(CentroidalState{s.com_W, s.vcom_W, s.L_W, s.Ic_W}, ref);
  }
  // The inertias to MuJoCo's diagonalisation (the header comment); a truth's scale applied
  // wrongly would be ~0.1 kg m^2 off.
  EXPECT_LT(e_true.com, kTol);
  EXPECT_LT(e_true.vcom, kTol);
  EXPECT_LT(e_true.Ic, 1e-6);
  EXPECT_LT(e_true.L, 1e-5);
  // The nominal bodies are off the truth by the trunk's CoM shift and 10 % of mass: mm, not nm.
  EXPECT_GT(e_nominal.com, 1e-3);
  EXPECT_GT(e_nominal.Ic, 1e-3);
  mj_deleteData(d);
}

INSTANTIATE_TEST_SUITE_P(Robots, Centroidal, testing::Values("aliengo", "go2"),
                         [](const testing::TestParamInfo<std::string>& p) { return p.param; });

}  // namespace
}  // namespace bbq
