#include "bbq/sim/simulation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "bbq/io/digest.h"
#include "bbq/model/centroidal.h"
#include "bbq/model/cpu_clock.h"
#include "bbq/sim/camera_render.h"
#include "bbq/sim/mujoco_handles.h"

namespace bbq {
namespace {

void PrintMujocoWarning(const char* msg) {
  std::fprintf(stderr, "MuJoCo warning: %s\n", msg);
}

int Id(const mjModel* m, mjtObj type, const std::string& name) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw std::runtime_error("scene has no " + name);
  return id;
}

constexpr const char* kWarningNames[mjNWARNING] = {
    "INERTIA", "CONTACTFULL", "CNSTRFULL", "VGEOMFULL", "BADQPOS", "BADQVEL", "BADQACC", "BADCTRL"};

// Air (config section `air`; the model of model/ball_flight.h) by MuJoCo 2.2.2's own fluid
// model: no force is written by hand. MuJoCo applies fluid forces to every body with mass when
// opt.density or opt.viscosity is > 0, by one of two models (read in MuJoCo's source of July
// 2022, commit 3d77eb1 between 2.2.1 and 2.2.2: src/engine/engine_core_smooth.c, mj_passive,
// mj_inertiaBoxFluidModel, mj_ellipsoidFluidModel, mj_viscousForces; engine_passive.c later;
// tests/sim/air_test.cc checks the result with the 2.2.2 library we link):
//   - the legacy inertia-box model, for a body none of whose geoms has geom_fluid[0] > 0: a
//     quadratic drag ½ ρ A_i |v_i| v_i on the faces of the body's equivalent inertia box, plus
//     Stokes viscosity;
//   - the ellipsoid model (MJCF fluidshape="ellipsoid"), per geom with geom_fluid[0] > 0, the
//     geom's equivalent ellipsoid (a sphere: semi-axes r, r, r). geom_fluid (mjNFLUID = 12) =
//     [interaction 0/1, blunt drag C_b, slender drag C_s, angular drag C_a, Kutta lift C_K,
//     Magnus lift C_M, added mass ×3, added inertia ×3]. Its linear force (geom frame):
//       F = −(3π μ D + ρ |v| (A_proj C_b + C_s (A_max − A_proj))) v        (drag)
//           + C_M ρ V (ω × v) + C_K ρ cos α A_proj ((n × v) × v)           (lift)
//           + ρ (m_a ⊙ v) × ω                                              (added mass)
//     with D = ⅔ (a + b + c) the equivalent sphere's diameter, V the volume, A_max = π d_max
//     d_mid, A_proj the ellipsoid's area projected along v and n its non-unit normal.
// For a sphere of radius r: A_proj = π sqrt(r⁸|v|² / (r⁴|v|²)) = π r² = A_max, so the slender
// term vanishes; n = r⁴ v ∥ v, so the Kutta lift vanishes; D = 2r. Hence
//   F = −(6π μ r + ρ C_b π r² |v|) v,
// and the quadratic drag of drag coefficient C_d, F = −½ ρ C_d π r² |v| v, is C_b = C_d / 2.
// The Stokes part 6π μ r v is MuJoCo's, unconditional for an ellipsoid geom (0.3 % of the
// drag at 3 m/s, 1 % at 1 m/s for the tennis ball; BallFlight leaves it out). The ball flies
// without spin (released still, the ball–trunk pair is frictionless, condim 1), so the spin
// terms never act; their coefficients are 0 anyway (C_a, C_M; BallFlight has no Magnus lift).
// Added mass m_a = V/2 per axis and no added inertia: the potential-flow values of a sphere
// (MuJoCo's compiler gets the same: κ = 2/3, V κ / (2 − κ) = V/2); with ω = 0 they give no
// force (2.2.2 leaves out the added-mass acceleration term, and so buoyancy, 0.3 % of g).
// The robot: with air every robot body would get the inertia-box drag, which the planner and
// the MPC do not model. So each body's first geom switches it to the ellipsoid model with every
// coefficient 0 (its other geoms, interaction 0, are skipped): what remains is MuJoCo's
// unconditional Stokes term 3π μ D v of that geom, for the trunk (D = 0.30 m) 1.5e-4 N at
// 3 m/s, under 1e-6 of the robot's weight (tests/sim/air_test.cc measures it).
void ApplyAir(mjModel* m, const AirParams& air, int ball_body, int ball_geom) {
  m->opt.density = air.density;
  m->opt.viscosity = air.viscosity;
  for (int b = 1; b < m->nbody; ++b) {
    if (m->body_mass[b] < mjMINVAL) continue;  // MuJoCo applies no fluid force to it
    if (m->body_geomnum[b] == 0)
      throw std::runtime_error(std::string("air: body ") + mj_id2name(m, mjOBJ_BODY, b) +
                               " has mass but no geom: MuJoCo would give it inertia-box drag");
    for (int j = 0; j < m->body_geomnum[b]; ++j) {
      double* f = m->geom_fluid + mjNFLUID * (m->body_geomadr[b] + j);
      for (int k = 0; k < mjNFLUID; ++k) f[k] = 0.0;
    }
    double* f = m->geom_fluid + mjNFLUID * m->body_geomadr[b];
    f[0] = 1.0;  // the ellipsoid model for this body
    if (b != ball_body) continue;
    if (m->body_geomnum[b] != 1 || m->body_geomadr[b] != ball_geom ||
        m->geom_type[ball_geom] != mjGEOM_SPHERE)
      throw std::runtime_error("air: the ball body must have its one sphere geom");
    const double r = m->geom_size[3 * ball_geom];
    const double volume = 4.0 / 3.0 * M_PI * r * r * r;
    f[1] = 0.5 * air.drag_coefficient;                // blunt drag C_b = C_d / 2 (above)
    for (int k = 6; k < 9; ++k) f[k] = 0.5 * volume;  // added mass V/2
  }
}

}  // namespace

void InstallMujocoHandlers() {
  if (!mju_user_warning) mju_user_warning = PrintMujocoWarning;
}

int MujocoWarningCount(const mjData* d) {
  int n = 0;
  for (int i = 0; i < mjNWARNING; ++i) n += d->warning[i].number;
  return n;
}

std::string MujocoWarningText(const mjData* d) {
  std::string s;
  for (int i = 0; i < mjNWARNING; ++i) {
    if (d->warning[i].number == 0) continue;
    if (!s.empty()) s += "; ";
    s += std::string(kWarningNames[i]) + " x" + std::to_string(d->warning[i].number);
  }
  return s;
}

std::string ResolveSourcePath(const std::string& path) {
  std::filesystem::path p(path);
  if (p.is_absolute()) return path;
  return (std::filesystem::path(BBQ_SOURCE_DIR) / p).string();
}

struct Simulation::Impl {
  Handles h;
  int n_substeps = 2;
  // Indices into MuJoCo arrays.
  std::array<int, kNumJoints> qpos_adr{}, dof_adr{};
  int ball_qpos = 0, ball_dof = 0, ball_body = 0, ball_geom = 0, trunk_geom = 0, trunk_body = 0;
  std::array<int, kNumLegs> touch_adr{}, foot_geom{};
  std::array<double, kNumJoints> tau_max{}, speed_max{};
  int floor_geom = 0;
  // The truth (Simulation's header comment) and what the loop takes from it; without a truth
  // these are the nominal config's values (and the scales 1).
  std::optional<EpisodeTruth> truth;
  double latency_ms = 0.0, jitter_ms = 0.0;  // ms
  double joint_friction = 0.0;               // N m, amplitude of the harness friction torque
  double motor_strength = 1.0;               // -, delivered torque per motor command (gear)
  double joint_noise_scale = 1.0, imu_noise_scale = 1.0;
  // Loop state.
  BallRelease release;
  bool released = false;
  std::mt19937_64 rng{1};
  std::deque<std::pair<double, Vector12d>> queue;  // (activation time s, torques)
  double last_activation = -1e300;                 // s, of the newest queued command
  std::uint64_t ticks = 0;                         // since the reset (the jitter's index)
  Vector12d active_tau = Vector12d::Zero();
  Vector12d applied_tau = Vector12d::Zero();
  std::string fault;              // why the simulation stopped (empty: running)
  // The centroidal estimate's rigid-body models (model/centroidal.h): the nominal one of the
  // config's robot description (the measurement's, what the controllers assume), and the true
  // one (TrueState's: the description with the truth's scales, the MuJoCo model's figures).
  std::optional<CentroidalModel> nominal_bodies, true_bodies;
  std::vector<int> robot_bodies;  // the trunk's tree
  bool profile_on = false;
  TickProfile profile;
  std::vector<char> robot_geom;  // per geom: belongs to a body of the trunk's tree
  // The ball's release (ball.release) and sensor (ball.sensor; none for perfect).
  ReleaseMotion motion;
  std::optional<BallSensorModel> sensor;
  bool render_sensor = false;  // camera_render: frames go to `detector`
  bool camera_model = false;   // camera: the model of sim/ball_sensor.h
  Simulation::CameraDetector detector;
  long next_frame = 0;                  // the next frame to capture
  std::deque<BallMeasurement> pending;  // captured, not yet delivered (arrival order)
  mjData* cam = nullptr;                // scratch data of the camera's line of sight
  CameraParams camera;

  // Captures every frame due by now (sim/ball_sensor.h) from the state in `h.d`.
  void CaptureFrames();

  // Why the state after a step from t_step is invalid, or "" (Simulation's header comment).
  std::string StateFault(double t_step) const {
    const mjModel* m = h.m;
    const mjData* d = h.d;
    for (int w : {mjWARN_BADQPOS, mjWARN_BADQVEL, mjWARN_BADQACC})
      if (d->warning[w].number > 0)
        return std::string("MuJoCo ") + kWarningNames[w] + " at t = " + std::to_string(t_step) +
               " s: the simulation became unstable (MuJoCo reset the state)";
    if (d->time < t_step)
      return "simulation time went back from " + std::to_string(t_step) + " s to " +
             std::to_string(d->time) + " s (MuJoCo reset the state)";
    for (int i = 0; i < m->nq; ++i)
      if (!(std::abs(d->qpos[i]) <= kMaxStateMagnitude))
        return "qpos[" + std::to_string(i) + "] = " + std::to_string(d->qpos[i]) +
               " at t = " + std::to_string(d->time) + " s: the state diverged";
    for (int i = 0; i < m->nv; ++i)
      if (!(std::abs(d->qvel[i]) <= kMaxStateMagnitude))
        return "qvel[" + std::to_string(i) + "] = " + std::to_string(d->qvel[i]) +
               " at t = " + std::to_string(d->time) + " s: the state diverged";
    return "";
  }

  double Noise(double sigma) {
    if (sigma <= 0.0) return 0.0;
    return std::normal_distribution<double>(0.0, sigma)(rng);
  }

  void HoldOrReleaseBall() {
    mjData* d = h.d;
    if (released) return;
    double* qp = d->qpos + ball_qpos;
    double* qv = d->qvel + ball_dof;
    for (int k = 0; k < 3; ++k) qp[k] = release.p_W[k];
    qp[3] = 1.0, qp[4] = qp[5] = qp[6] = 0.0;
    for (int k = 0; k < 6; ++k) qv[k] = 0.0;
    if (motion.kind == ReleaseMotion::Kind::kHand) {  // on the hand's path
      const Eigen::Vector3d p = motion.HeldPosition(d->time), v = motion.HeldVelocity(d->time);
      for (int k = 0; k < 3; ++k) qp[k] = p[k], qv[k] = v[k];
    }
    if (d->time >= release.time - 1e-9) {
      for (int k = 0; k < 3; ++k) qv[k] = release.v_W[k];
      released = true;
    }
  }
};

class Simulation::Snapshot {
 public:
  explicit Snapshot(const mjModel* m) : d(mj_makeData(m)) {}
  ~Snapshot() { mj_deleteData(d); }
  Snapshot(const Snapshot&) = delete;
  Snapshot& operator=(const Snapshot&) = delete;

  mjData* d;
  int nq = 0, nv = 0, nbuffer = 0;
  double release_time = 0.0;
  std::mt19937_64 rng;
  std::uint64_t ticks = 0;
  std::deque<std::pair<double, Vector12d>> queue;
  Vector12d active_tau, applied_tau;
};

std::shared_ptr<const Simulation::Snapshot> Simulation::Save() const {
  const Impl& I = *impl_;
  if (I.released) throw std::logic_error("Simulation::Save after the ball's release");
  if (I.sensor || I.motion.kind != ReleaseMotion::Kind::kReleaser)
    throw std::logic_error("Simulation::Save needs ball.sensor perfect and ball.release releaser");
  if (!I.fault.empty()) throw std::logic_error("Simulation::Save after a fault (" + I.fault + ")");
  auto s = std::make_shared<Snapshot>(I.h.m);
  mj_copyData(s->d, I.h.m, I.h.d);
  s->nq = I.h.m->nq, s->nv = I.h.m->nv, s->nbuffer = I.h.m->nbuffer;
  s->release_time = I.release.time;
  s->rng = I.rng;
  s->ticks = I.ticks;
  s->queue = I.queue;
  s->active_tau = I.active_tau;
  s->applied_tau = I.applied_tau;
  return s;
}

void Simulation::Restore(const Snapshot& s, const BallRelease& release) {
  Impl& I = *impl_;
  const mjModel* m = I.h.m;
  if (s.nq != m->nq || s.nv != m->nv || s.nbuffer != m->nbuffer)
    throw std::logic_error("Simulation::Restore: the snapshot is of another model");
  if (s.release_time != release.time)
    throw std::logic_error("Simulation::Restore: the snapshot has another release time");
  if (s.d->time >= release.time - 1e-9)
    throw std::logic_error("Simulation::Restore: the snapshot is not before the release");
  Reset(release);  // checks the release state; the loop state is overwritten below
  mj_copyData(I.h.d, m, s.d);
  I.rng = s.rng;
  I.ticks = s.ticks;
  I.queue = s.queue;
  I.active_tau = s.active_tau;
  I.applied_tau = s.applied_tau;
  // Hold the ball at this release's position (no mj_forward: the sensor readings stay those of
  // the last step, as in the run that saved the snapshot; the ball's derived quantities are
  // recomputed by the next step).
  I.HoldOrReleaseBall();
}

uint64_t Simulation::ModelDigest() const {
  // The model's one buffer (every array of mjModel) and its options; the target marker's
  // position (SetTargetMarker, visual only) is left out: the hash runs over the buffer on
  // either side of it.
  const mjModel* m = impl_->h.m;
  const char* buf = static_cast<const char*>(m->buffer);
  const std::string_view all(buf, static_cast<size_t>(m->nbuffer));
  uint64_t h = kFnv1aBasis;
  const int site = mj_name2id(m, mjOBJ_SITE, "target");
  if (site >= 0) {
    const size_t at = reinterpret_cast<const char*>(m->site_pos + 3 * site) - buf;
    h = Fnv1a64(all.substr(0, at), h);
    h = Fnv1a64(all.substr(at + 3 * sizeof(mjtNum)), h);
  } else {
    h = Fnv1a64(all, h);
  }
  return Fnv1a64(std::string_view(reinterpret_cast<const char*>(&m->opt), sizeof(m->opt)), h);
}

Simulation::Simulation(const SimSetup& setup) : setup_(setup), impl_(std::make_unique<Impl>()) {
  Build(setup_.randomize.enabled ? std::optional<EpisodeTruth>(SampleEpisodeTruth(
                                       setup_.randomize, static_cast<uint64_t>(setup_.sim.seed)))
                                 : std::nullopt);
}

Simulation::Simulation(const SimSetup& setup, const EpisodeTruth& truth)
    : setup_(setup), impl_(std::make_unique<Impl>()) {
  Build(truth);
}

void Simulation::Build(const std::optional<EpisodeTruth>& truth) {
  InstallMujocoHandlers();
  const SimParams& sp = setup_.sim;
  const std::string path = ResolveSourcePath(setup_.scene);
  char err[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof(err));
  if (!m) throw std::runtime_error("cannot load " + path + ": " + err);
  impl_->h.m = m;
  impl_->h.d = mj_makeData(m);

  const double ratio = sp.control_dt / sp.timestep;
  impl_->n_substeps = static_cast<int>(std::lround(ratio));
  if (impl_->n_substeps < 1 || std::abs(ratio - impl_->n_substeps) > 1e-6)
    throw std::runtime_error("sim.control_dt must be a multiple of sim.timestep");

  m->opt.timestep = sp.timestep;
  m->opt.impratio = sp.impratio;
  m->opt.noslip_iterations = sp.noslip_iterations;
  m->opt.gravity[0] = m->opt.gravity[1] = 0.0;
  m->opt.gravity[2] = -setup_.world.gravity;

  Impl& I = *impl_;
  const RobotParams& rp = setup_.robot;
  for (int i = 0; i < kNumLegs; ++i) {
    for (int j = 0; j < 3; ++j) {
      const std::string name = std::string(kLegNames[i]) + "_" + kJointNames[j];
      const int jid = Id(m, mjOBJ_JOINT, name + "_joint");
      const int k = 3 * i + j;
      I.qpos_adr[k] = m->jnt_qposadr[jid];
      I.dof_adr[k] = m->jnt_dofadr[jid];
      m->dof_damping[I.dof_adr[k]] = sp.joint_damping;
      m->dof_frictionloss[I.dof_adr[k]] = 0.0;  // friction applied by the harness (params.h)
      m->dof_armature[I.dof_adr[k]] = j == 2 ? rp.armature_calf : rp.armature_hip_thigh;
      I.tau_max[k] = j == 2 ? rp.calf_torque_limit : rp.hip_thigh_torque_limit;
      I.speed_max[k] = j == 2 ? rp.calf_speed_limit : rp.hip_thigh_speed_limit;
      const int aid = Id(m, mjOBJ_ACTUATOR, name);
      if (m->actuator_trnid[2 * aid] != jid) throw std::runtime_error("actuator " + name);
      m->actuator_ctrlrange[2 * aid] = -I.tau_max[k];
      m->actuator_ctrlrange[2 * aid + 1] = I.tau_max[k];
      if (aid != k)
        throw std::runtime_error("actuators must be in FR FL RR RL hip thigh calf order");
    }
    const std::string leg = kLegNames[i];
    I.foot_geom[i] = Id(m, mjOBJ_GEOM, leg + "_foot");
    m->geom_solref[mjNREF * I.foot_geom[i]] = sp.foot_solref[0];
    m->geom_solref[mjNREF * I.foot_geom[i] + 1] = sp.foot_solref[1];
    I.touch_adr[i] = m->sensor_adr[Id(m, mjOBJ_SENSOR, leg + "_foot_touch")];
  }
  // Friction: MuJoCo takes the max of the two geoms; set every robot geom and the floor.
  for (int g = 0; g < m->ngeom; ++g) m->geom_friction[3 * g] = setup_.world.friction;
  I.floor_geom = Id(m, mjOBJ_GEOM, "floor");

  I.trunk_body = Id(m, mjOBJ_BODY, "trunk");
  for (int b = 0; b < m->nbody; ++b)
    if (m->body_rootid[b] == m->body_rootid[I.trunk_body]) I.robot_bodies.push_back(b);
  I.robot_geom.assign(m->ngeom, 0);
  for (int g = 0; g < m->ngeom; ++g)
    I.robot_geom[g] = m->body_rootid[m->geom_bodyid[g]] == m->body_rootid[I.trunk_body];
  I.trunk_geom = Id(m, mjOBJ_GEOM, "trunk");
  I.ball_body = Id(m, mjOBJ_BODY, "ball");
  I.ball_geom = Id(m, mjOBJ_GEOM, "ball");
  const int ball_joint = Id(m, mjOBJ_JOINT, "ball");
  I.ball_qpos = m->jnt_qposadr[ball_joint];
  I.ball_dof = m->jnt_dofadr[ball_joint];
  // Ball: mass, radius, thin-shell inertia 2/3 m r^2.
  const double r = setup_.ball.radius, mb = setup_.ball.mass;
  m->body_mass[I.ball_body] = mb;
  for (int k = 0; k < 3; ++k) m->body_inertia[3 * I.ball_body + k] = 2.0 / 3.0 * mb * r * r;
  m->geom_size[3 * I.ball_geom] = r;
  m->geom_rbound[I.ball_geom] = r;
  // Contact pairs.
  auto set_pair = [&](const char* name, const std::array<double, 2>& solref,
                      const std::array<double, 3>& solimp) {
    const int p = Id(m, mjOBJ_PAIR, name);
    for (int k = 0; k < 2; ++k) m->pair_solref[mjNREF * p + k] = solref[k];
    for (int k = 0; k < 3; ++k) m->pair_solimp[mjNIMP * p + k] = solimp[k];
  };
  set_pair("ball_trunk", sp.ball_trunk_solref, sp.ball_trunk_solimp);
  set_pair("ball_floor", sp.ball_floor_solref, sp.ball_floor_solimp);
  mj_setConst(m, impl_->h.d);
  I.latency_ms = sp.latency_ms;
  I.joint_friction = sp.joint_friction;

  // The controllers' measurement keeps the nominal bodies (FillCentroidal); TrueState's are
  // changed below as MuJoCo's are.
  RobotBodiesParams bodies = setup_.robot.bodies;
  I.nominal_bodies.emplace(bodies);
  if (truth) {
    const EpisodeTruth& t = *truth;
    I.truth = t;
    auto scale = [&](RobotBodyParams& b) {
      b.mass *= t.mass_scale;
      for (double& x : b.inertia) x *= t.mass_scale * t.inertia_scale;
    };
    scale(bodies.trunk);
    for (RobotLinkParams& l : bodies.links) scale(l.body);
    bodies.trunk.com[0] += t.trunk_com_dx_m;
    for (int b : I.robot_bodies) {
      m->body_mass[b] *= t.mass_scale;
      for (int k = 0; k < 3; ++k) m->body_inertia[3 * b + k] *= t.mass_scale * t.inertia_scale;
    }
    m->body_ipos[3 * I.trunk_body] += t.trunk_com_dx_m;
    I.motor_strength = t.motor_strength_scale;
    for (int k = 0; k < kNumJoints; ++k) {
      m->actuator_gear[6 * k] *= t.motor_strength_scale;  // (nu x 6); actuator k: joint k
      m->dof_damping[I.dof_adr[k]] = sp.joint_damping * t.joint_damping_scale;
    }
    I.joint_friction = sp.joint_friction * t.joint_friction_scale;
    for (int i = 0; i < kNumLegs; ++i) m->geom_friction[3 * I.foot_geom[i]] = t.foot_friction;
    m->geom_friction[3 * I.floor_geom] = t.foot_friction;
    const double rt = t.ball_radius_m, mt = t.ball_mass_kg;
    m->body_mass[I.ball_body] = mt;
    for (int k = 0; k < 3; ++k) m->body_inertia[3 * I.ball_body + k] = 2.0 / 3.0 * mt * rt * rt;
    m->geom_size[3 * I.ball_geom] = rt;
    m->geom_rbound[I.ball_geom] = rt;
    m->pair_solref[mjNREF * Id(m, mjOBJ_PAIR, "ball_trunk") + 1] =
        DampingRatioForRestitution(t.ball_restitution);
    I.latency_ms = t.latency_ms;
    I.jitter_ms = t.latency_jitter_ms;
    I.joint_noise_scale = t.joint_noise_scale;
    I.imu_noise_scale = t.imu_noise_scale;
    mj_setConst(m, impl_->h.d);
  }
  I.true_bodies.emplace(bodies);
  if (setup_.air.enabled) ApplyAir(m, setup_.air, I.ball_body, I.ball_geom);

  I.camera = setup_.sensors.camera;
  if (setup_.ball.sensor != "perfect") {
    I.sensor.emplace(setup_, setup_.ball.sensor);
    I.render_sensor = setup_.ball.sensor == "camera_render";
    if (I.render_sensor) I.detector = RenderedCameraDetector(setup_);  // sim/camera_render.h
    I.camera_model = setup_.ball.sensor == "camera";
    I.cam = mj_makeData(m);
  }
  Reset(BallRelease{});
}

void Simulation::Impl::CaptureFrames() {
  if (!sensor) return;
  const mjModel* m = h.m;
  const mjData* d = h.d;
  while (sensor->FrameTime(next_frame) <= d->time + 1e-9) {
    SensorCapture c;
    c.frame = next_frame++;
    c.t_capture = d->time;
    c.ball_W = Eigen::Map<const Eigen::Vector3d>(d->qpos + ball_qpos);
    c.visible = d->time >= motion.visible_from - 1e-9;
    const Eigen::Vector3d p_WB(d->qpos[0], d->qpos[1], d->qpos[2]);
    const Eigen::Quaterniond q_WB(d->qpos[3], d->qpos[4], d->qpos[5], d->qpos[6]);
    c.T_WC = bbq::CameraPoseW(camera, p_WB, q_WB);
    std::optional<BallMeasurement> meas;
    const bool is_camera = render_sensor || camera_model;
    if (is_camera) {
      // The line of sight, on the state now (h.d's kinematics lag its qpos by a step).
      mju_copy(cam->qpos, d->qpos, m->nq);
      cam->time = d->time;
      mj_kinematics(m, cam);
      const Eigen::Vector3d p_C = c.T_WC.inverse() * c.ball_W;
      if (CameraSees(camera, p_C) && p_C.z() >= camera.min_range) {
        const Eigen::Vector3d o = c.T_WC.translation(), dir = c.ball_W - o;
        int geom = -1;
        const double x = mj_ray(m, cam, o.data(), dir.data(), nullptr, 1, ball_body, &geom);
        c.occluded = x >= 0.0 && x < 1.0 && geom >= 0 && robot_geom[geom];
      }
    }
    if (render_sensor) {
      if (!detector)
        throw std::logic_error(
            "ball.sensor camera_render: no camera detector installed "
            "(Simulation::SetCameraDetector)");
      mj_camlight(m, cam);
      Simulation::Handles view{const_cast<mjModel*>(m), cam};
      Simulation::CameraFrame f;
      f.frame = c.frame;
      f.t_capture = c.t_capture;
      f.T_WC = c.T_WC;
      f.ball_W = c.ball_W;
      f.visible = c.visible;
      f.state = &view;
      if (c.visible) meas = detector(f);  // a ball still in the thrower's hand is never seen
      if (meas) {
        meas->t_capture = c.t_capture;
        meas->t_arrival = c.t_capture + sensor->latency();
      }
    } else {
      meas = sensor->Measure(c);
    }
    if (meas) pending.push_back(*meas);
  }
}

Simulation::~Simulation() {
  if (impl_->cam) mj_deleteData(impl_->cam);
  mj_deleteData(impl_->h.d);
  mj_deleteModel(impl_->h.m);
}

const Simulation::Handles& Simulation::handles() const {
  return impl_->h;
}

void Simulation::Reset(const BallRelease& release) {
  Impl& I = *impl_;
  mjModel* m = I.h.m;
  mjData* d = I.h.d;
  auto finite_and_bounded = [](const Eigen::Vector3d& v) {
    return v.allFinite() && v.cwiseAbs().maxCoeff() <= kMaxStateMagnitude;
  };
  if (!finite_and_bounded(release.p_W) || !finite_and_bounded(release.v_W) ||
      !std::isfinite(release.time))
    throw std::invalid_argument(
        "Simulation::Reset: the ball's release state is not finite or "
        "beyond " +
        std::to_string(kMaxStateMagnitude));
  mj_resetData(m, d);
  I.profile = TickProfile{};
  I.fault.clear();
  I.release = release;
  if (I.truth)
    for (int k = 0; k < 3; ++k) {
      I.release.p_W[k] += I.truth->release_dp_m[k];
      I.release.v_W[k] += I.truth->release_dv_mps[k];
    }
  I.motion = MakeReleaseMotion(setup_, I.release);
  I.release = I.motion.release;
  I.next_frame = 0;
  I.pending.clear();
  if (I.sensor) I.sensor->Reset();
  I.released = false;
  I.rng.seed(static_cast<uint64_t>(setup_.sim.seed));
  I.queue.clear();
  I.last_activation = -1e300;
  I.ticks = 0;
  I.active_tau.setZero();
  I.applied_tau.setZero();
  Vector12d q;
  for (int i = 0; i < kNumLegs; ++i)
    for (int j = 0; j < 3; ++j) q[3 * i + j] = setup_.sim.init_joints[j];
  // Trunk level at a provisional height, then lowered so the lowest foot clears the floor.
  SetRobotPose(Eigen::Vector3d(0, 0, 1.0), Eigen::Quaterniond::Identity(), q);
  double z_min = 1e9;
  for (int i = 0; i < kNumLegs; ++i)
    z_min =
        std::min(z_min, d->geom_xpos[3 * I.foot_geom[i] + 2] - m->geom_size[3 * I.foot_geom[i]]);
  // Put the robot's CoM above the origin (DESIGN.md §2: the CoM starts at x = 0, y = 0).
  const Eigen::Vector3d com = RobotCoM();
  SetRobotPose(Eigen::Vector3d(-com.x(), -com.y(), 1.0 - z_min + setup_.sim.init_clearance),
               Eigen::Quaterniond::Identity(), q);
}

void Simulation::SetRobotPose(const Eigen::Vector3d& p_WB, const Eigen::Quaterniond& q_WB,
                              const Vector12d& q) {
  Impl& I = *impl_;
  mjData* d = I.h.d;
  for (int k = 0; k < 3; ++k) d->qpos[k] = p_WB[k];
  d->qpos[3] = q_WB.w(), d->qpos[4] = q_WB.x(), d->qpos[5] = q_WB.y(), d->qpos[6] = q_WB.z();
  for (int k = 0; k < 6; ++k) d->qvel[k] = 0.0;
  for (int k = 0; k < kNumJoints; ++k) {
    d->qpos[I.qpos_adr[k]] = q[k];
    d->qvel[I.dof_adr[k]] = 0.0;
  }
  I.HoldOrReleaseBall();
  mj_forward(I.h.m, d);
}

const ReleaseMotion& Simulation::release_motion() const {
  return impl_->motion;
}

ReleaseMotion Simulation::MotionFor(const BallRelease& case_release) const {
  BallRelease r = case_release;
  if (impl_->truth)
    for (int k = 0; k < 3; ++k) {
      r.p_W[k] += impl_->truth->release_dp_m[k];
      r.v_W[k] += impl_->truth->release_dv_mps[k];
    }
  return MakeReleaseMotion(setup_, r);
}

Eigen::Isometry3d Simulation::CameraPoseW() const {
  const mjData* d = impl_->h.d;
  return bbq::CameraPoseW(impl_->camera, Eigen::Vector3d(d->qpos[0], d->qpos[1], d->qpos[2]),
                          Eigen::Quaterniond(d->qpos[3], d->qpos[4], d->qpos[5], d->qpos[6]));
}

void Simulation::SetCameraDetector(CameraDetector detector) {
  impl_->detector = std::move(detector);
}

void Simulation::SetTargetMarker(const Eigen::Vector3d& p_W) {
  mjModel* m = impl_->h.m;
  const int site = mj_name2id(m, mjOBJ_SITE, "target");
  if (site < 0) return;
  for (int k = 0; k < 3; ++k) m->site_pos[3 * site + k] = p_W[k];
  mj_kinematics(m, impl_->h.d);
}

TickInfo Simulation::Tick(Controller& controller) {
  Impl& I = *impl_;
  const mjModel* m = I.h.m;
  mjData* d = I.h.d;
  const SimParams& sp = setup_.sim;

  const double cpu0 = I.profile_on ? ThreadCpuSeconds() : 0.0;
  // 0. Ball frames due by now (a frame due at t with no latency arrives in this tick).
  if (I.sensor && I.fault.empty()) {
    I.HoldOrReleaseBall();
    I.CaptureFrames();
  }
  // 1. Measure (the centroidal fields once, from the noisy measurement below).
  RobotState s = TrueState(false);
  const double imu = I.imu_noise_scale, joint = I.joint_noise_scale;
  const double noise_base_rot = imu * sp.noise_base_rot;
  for (int k = 0; k < 3; ++k) {
    s.p_WB[k] += I.Noise(imu * sp.noise_base_pos);
    s.v_WB[k] += I.Noise(imu * sp.noise_base_vel);
    s.w_B[k] += I.Noise(imu * sp.noise_gyro);
  }
  if (noise_base_rot > 0) {
    const Eigen::Vector3d dr(I.Noise(noise_base_rot), I.Noise(noise_base_rot),
                             I.Noise(noise_base_rot));
    const double a = dr.norm();
    if (a > 0) s.q_WB = (s.q_WB * Eigen::Quaterniond(Eigen::AngleAxisd(a, dr / a))).normalized();
  }
  for (int k = 0; k < kNumJoints; ++k) {
    s.q[k] += I.Noise(joint * sp.noise_joint_pos);
    s.dq[k] += I.Noise(joint * sp.noise_joint_vel);
  }
  FillCentroidal(&s);  // from the noisy measurement with the nominal model, as an estimator would
  // The ball detections that have arrived (sim/ball_sensor.h): t_arrival in (t − control_dt, t].
  while (!I.pending.empty() && I.pending.front().t_arrival <= s.t + 1e-9) {
    if (s.num_ball < RobotState::kMaxBallMeasurements) s.ball[s.num_ball++] = I.pending.front();
    I.pending.pop_front();
  }

  // 2. Compute, 3. queue (a non-finite torque is never sent: the simulation stops).
  if (!I.fault.empty())
    throw std::logic_error("Simulation::Tick after a fault (" + I.fault + "); Reset first");
  TickInfo info;
  info.num_ball = s.num_ball;
  info.ball = s.ball;
  const double cpu1 = I.profile_on ? ThreadCpuSeconds() : 0.0;
  info.command = controller.Compute(s);
  const double cpu2 = I.profile_on ? ThreadCpuSeconds() : 0.0;
  if (I.profile_on) {
    I.profile.measure_s += cpu1 - cpu0;
    I.profile.control_s += cpu2 - cpu1;
    ++I.profile.ticks;
  }
  const double t0 = d->time;
  for (int k = 0; k < kNumJoints; ++k) {
    if (std::isfinite(info.command.tau[k])) continue;
    I.fault = "controller commanded a non-finite torque (" + std::to_string(info.command.tau[k]) +
              " N m) on " + kLegNames[k / 3] + "_" + kJointNames[k % 3] +
              " at t = " + std::to_string(t0) + " s; not sent";
    info.fault = I.fault;
    info.tau_applied = I.motor_strength * I.applied_tau;
    info.ball_released = I.released;
    return info;
  }
  double latency_ms = I.latency_ms;
  if (I.jitter_ms > 0.0)
    latency_ms +=
        I.jitter_ms * EpisodeUniform(static_cast<uint64_t>(sp.seed), "latency_jitter", I.ticks);
  ++I.ticks;
  I.last_activation = std::max(I.last_activation, t0 + latency_ms * 1e-3);
  I.queue.emplace_back(I.last_activation, info.command.tau);

  // 4. Physics.
  for (int n = 0; n < I.n_substeps; ++n) {
    while (!I.queue.empty() && I.queue.front().first <= d->time + 1e-9) {
      I.active_tau = I.queue.front().second;
      I.queue.pop_front();
    }
    for (int k = 0; k < kNumJoints; ++k) {
      const double tau = I.active_tau[k];  // finite: checked before it was queued
      double lim = I.tau_max[k];
      const double w = d->qvel[I.dof_adr[k]];
      if (sp.motor_speed_limit && tau * w > 0.0) {
        const double w_max = I.speed_max[k], w_knee = sp.motor_knee_fraction * w_max;
        lim *= std::clamp((w_max - std::abs(w)) / (w_max - w_knee), 0.0, 1.0);
      }
      I.applied_tau[k] = std::clamp(tau, -lim, lim);
      d->ctrl[k] = I.applied_tau[k];
      // Joint friction (internal to the joint, not an external force).
      d->qfrc_applied[I.dof_adr[k]] = -I.joint_friction * std::tanh(w / sp.joint_friction_speed);
    }
    I.HoldOrReleaseBall();
    I.CaptureFrames();
    const double t_step = d->time;
    mj_step(m, d);
    if (I.profile_on) {
      ++I.profile.steps;
      I.profile.contacts += d->ncon;
      I.profile.constraints += d->nefc;
    }
    I.fault = I.StateFault(t_step);
    if (!I.fault.empty()) {
      info.fault = I.fault;
      break;
    }
    for (int c = 0; c < d->ncon; ++c) {
      const mjContact& con = d->contact[c];
      if (con.dist >= 0.0 || (con.geom1 != I.ball_geom && con.geom2 != I.ball_geom)) continue;
      const int other = con.geom1 == I.ball_geom ? con.geom2 : con.geom1;
      if (!I.robot_geom[other]) continue;
      info.ball_trunk_contact |= other == I.trunk_geom;
      if (!info.ball_robot_contact) info.ball_contact_geom = mj_id2name(m, mjOBJ_GEOM, other);
      info.ball_robot_contact = true;
    }
  }
  info.tau_applied = I.motor_strength * I.applied_tau;  // delivered: gear times the command
  info.ball_released = I.released;
  if (I.profile_on) I.profile.physics_s += ThreadCpuSeconds() - cpu2;
  return info;
}

void Simulation::EnableProfile(bool on) {
  impl_->profile_on = on;
}

const Simulation::TickProfile& Simulation::Profile() const {
  return impl_->profile;
}

double Simulation::time() const {
  return impl_->h.d->time;
}

RobotState Simulation::TrueState(bool centroidal) const {
  const Impl& I = *impl_;
  const mjData* d = I.h.d;
  RobotState s;
  s.t = d->time;
  s.p_WB = Eigen::Vector3d(d->qpos[0], d->qpos[1], d->qpos[2]);
  s.q_WB = Eigen::Quaterniond(d->qpos[3], d->qpos[4], d->qpos[5], d->qpos[6]).normalized();
  s.v_WB = Eigen::Vector3d(d->qvel[0], d->qvel[1], d->qvel[2]);  // MuJoCo free joint: world
  s.w_B = Eigen::Vector3d(d->qvel[3], d->qvel[4], d->qvel[5]);   // MuJoCo free joint: body
  for (int k = 0; k < kNumJoints; ++k) {
    s.q[k] = d->qpos[I.qpos_adr[k]];
    s.dq[k] = d->qvel[I.dof_adr[k]];
  }
  for (int i = 0; i < kNumLegs; ++i)
    s.contact[i] = d->sensordata[I.touch_adr[i]] > setup_.sim.foot_contact_force;
  if (centroidal) bbq::FillCentroidal(*I.true_bodies, &s);  // the true model
  return s;
}

void Simulation::FillCentroidal(RobotState* s) const {
  bbq::FillCentroidal(*impl_->nominal_bodies, s);
}

const std::optional<EpisodeTruth>& Simulation::truth() const {
  return impl_->truth;
}

BallState Simulation::Ball() const {
  const Impl& I = *impl_;
  BallState b;
  for (int k = 0; k < 3; ++k) {
    b.p_W[k] = I.h.d->qpos[I.ball_qpos + k];
    b.v_W[k] = I.h.d->qvel[I.ball_dof + k];
  }
  return b;
}

bool Simulation::BallReleased() const {
  return impl_->released;
}

std::array<Eigen::Vector3d, kNumLegs> Simulation::FootPositions() const {
  std::array<Eigen::Vector3d, kNumLegs> p;
  for (int i = 0; i < kNumLegs; ++i)
    p[i] = Eigen::Map<const Eigen::Vector3d>(impl_->h.d->geom_xpos + 3 * impl_->foot_geom[i]);
  return p;
}

Eigen::Vector3d Simulation::RobotCoM() const {
  // subtree_com of the trunk: the whole robot (the ball is a separate tree).
  return Eigen::Map<const Eigen::Vector3d>(impl_->h.d->subtree_com + 3 * impl_->trunk_body);
}

const std::string& Simulation::Fault() const {
  return impl_->fault;
}

int Simulation::WarningCount() const {
  return MujocoWarningCount(impl_->h.d);
}
std::string Simulation::WarningText() const {
  return MujocoWarningText(impl_->h.d);
}

bool Simulation::PositionLimits(int joint, double* lower, double* upper) const {
  const mjModel* m = impl_->h.m;
  for (int j = 0; j < m->njnt; ++j) {
    if (m->jnt_qposadr[j] != impl_->qpos_adr.at(joint)) continue;
    if (!m->jnt_limited[j]) return false;
    *lower = m->jnt_range[2 * j];
    *upper = m->jnt_range[2 * j + 1];
    return true;
  }
  return false;
}

double Simulation::TorqueLimit(int joint) const {
  return impl_->tau_max.at(joint);
}

}  // namespace bbq
