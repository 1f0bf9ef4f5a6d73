// The per-tick centroidal estimate: model/centroidal.h (what sim/ calls now, and a hardware
// driver would) against the MuJoCo path it replaced in sim/simulation.cc (a scratch mjData of
// the scene: mj_kinematics, mj_comPos, mj_comVel, mj_subtreeVel, then the composite inertia
// summed over the robot's bodies). Both on the default robot's scene, cycling through
// kSamples random states; compare the medians of --benchmark_repetitions.
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <random>
#include <string>
#include <vector>

#include "bbq/control/robot_state.h"
#include "bbq/model/centroidal.h"
#include "bbq/sim/simulation.h"
#include "bbq/system/config.h"

namespace bbq {
namespace {

constexpr int kSamples = 64;

std::vector<RobotState> States() {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<RobotState> out(kSamples);
  for (RobotState& s : out) {
    s.p_WB = Eigen::Vector3d(u(rng), u(rng), 0.5 + u(rng));
    s.q_WB = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
    s.v_WB = Eigen::Vector3d(u(rng), u(rng), u(rng));
    s.w_B = Eigen::Vector3d(u(rng), u(rng), u(rng));
    for (int k = 0; k < kNumJoints; ++k) s.q[k] = u(rng), s.dq[k] = 10 * u(rng);
  }
  return out;
}

void BM_CentroidalModule(benchmark::State& state) {
  const Config config = LoadConfigOrDefault("");
  const CentroidalModel model(config.robot.bodies);
  std::vector<RobotState> s = States();
  int i = 0;
  for (auto _ : state) {
    FillCentroidal(model, &s[i]);
    benchmark::DoNotOptimize(s[i].L_W.data());
    i = (i + 1) % kSamples;
  }
}
BENCHMARK(BM_CentroidalModule);

// The replaced code, as it was (simulation.cc before the module).
void BM_CentroidalMuJoCo(benchmark::State& state) {
  const Config config = LoadConfigOrDefault("");
  const std::string path = ResolveSourcePath(SceneOf(config));
  char err[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof(err));
  if (!m) {
    state.SkipWithError(err);
    return;
  }
  mjData* e = mj_makeData(m);
  std::array<int, kNumJoints> qpos_adr{}, dof_adr{};
  for (int k = 0; k < kNumJoints; ++k) {
    const std::string name = std::string(kLegNames[k / 3]) + "_" + kJointNames[k % 3] + "_joint";
    const int j = mj_name2id(m, mjOBJ_JOINT, name.c_str());
    qpos_adr[k] = m->jnt_qposadr[j];
    dof_adr[k] = m->jnt_dofadr[j];
  }
  const int t = mj_name2id(m, mjOBJ_BODY, "trunk");
  std::vector<int> robot_bodies;
  for (int b = 0; b < m->nbody; ++b)
    if (m->body_rootid[b] == m->body_rootid[t]) robot_bodies.push_back(b);
  std::vector<RobotState> states = States();
  int i = 0;
  for (auto _ : state) {
    RobotState* s = &states[i];
    for (int k = 0; k < 3; ++k) e->qpos[k] = s->p_WB[k];
    e->qpos[3] = s->q_WB.w(), e->qpos[4] = s->q_WB.x(), e->qpos[5] = s->q_WB.y();
    e->qpos[6] = s->q_WB.z();
    for (int k = 0; k < 3; ++k) e->qvel[k] = s->v_WB[k], e->qvel[3 + k] = s->w_B[k];
    for (int k = 0; k < kNumJoints; ++k) {
      e->qpos[qpos_adr[k]] = s->q[k];
      e->qvel[dof_adr[k]] = s->dq[k];
    }
    mj_kinematics(m, e);
    mj_comPos(m, e);
    mj_comVel(m, e);
    mj_subtreeVel(m, e);
    s->com_W = Eigen::Map<const Eigen::Vector3d>(e->subtree_com + 3 * t);
    s->vcom_W = Eigen::Map<const Eigen::Vector3d>(e->subtree_linvel + 3 * t);
    s->L_W = Eigen::Map<const Eigen::Vector3d>(e->subtree_angmom + 3 * t);
    Eigen::Matrix3d Ic = Eigen::Matrix3d::Zero();
    for (int b : robot_bodies) {
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(e->ximat + 9 * b);
      const Eigen::Vector3d diag(m->body_inertia[3 * b], m->body_inertia[3 * b + 1],
                                 m->body_inertia[3 * b + 2]);
      const Eigen::Vector3d r = Eigen::Map<const Eigen::Vector3d>(e->xipos + 3 * b) - s->com_W;
      Ic += R * diag.asDiagonal() * R.transpose() +
            m->body_mass[b] * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
    }
    s->Ic_W = Ic;
    s->has_centroidal = true;
    benchmark::DoNotOptimize(s->L_W.data());
    i = (i + 1) % kSamples;
  }
  mj_deleteData(e);
  mj_deleteModel(m);
}
BENCHMARK(BM_CentroidalMuJoCo);

}  // namespace
}  // namespace bbq
