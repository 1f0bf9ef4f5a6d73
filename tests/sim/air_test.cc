// Air (config section `air`, issue #11 §4): the ball's drag in the simulation comes from
// MuJoCo's own fluid model (Simulation::Build, ApplyAir in sim/simulation.cc, derives the
// coefficient), and it is a tennis ball's.
//
// Reference: a new tennis ball has a drag coefficient C_d ≈ 0.55 (R. Mehta and J. Pallis,
// "Sports ball aerodynamics: effects of velocity, spin and surface roughness", in Materials and
// Science in Sports, TMS 2001, pp. 185–197: 0.55 over the subcritical range of wind-tunnel
// Reynolds numbers, the fuzz keeping it above the smooth sphere's ~0.47). The issue asks for
// 0.5–0.6; the check here is 0.55 within 10 %.
//
// The ball flies alone: released 3 m in front of the robot (which lies limp, zero torques, and
// never comes near it). Its drag coefficient is measured from the simulated motion two ways:
// (1) a least-squares fit of the deceleration: per control tick, a = Δv/Δt + g ẑ = −k |v̄| v̄
// (v̄ the tick's mean velocity), C_d = 2 m k / (ρ π r²); (2) the C_d whose
// PropagateBall(BallFlight::FromAir(...)) gives the drag's effect (air minus vacuum) closest to
// the simulated one (RMS, C_d on a 0.005 grid). The trajectory of the configured C_d must then
// agree with MuJoCo's within 3 mm; MuJoCo's semi-implicit Euler at 0.5 ms alone is ~1.3 mm off
// the exact flight after 0.55 s (½ g h t), so the comparison is also made on the difference
// air − vacuum, where that integration error cancels.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "bbq/model/ball_flight.h"
#include "bbq/sim/controller.h"
#include "bbq/sim/mujoco_handles.h"
#include "bbq/sim/simulation.h"
#include "bbq/system/config.h"
#include "bbq/system/setups.h"

namespace bbq {
namespace {

struct Sample {
  double t;  // s, since the release
  Eigen::Vector3d p, v;
};

Config AirConfig(bool on) {
  Config c = LoadConfigOrDefault("");
  c.air.enabled = on;
  return c;
}

// The ball's flight in the simulation from `p0`, `v0` (released at t = 0), one sample per
// control tick, until `duration` s.
std::vector<Sample> SimulatedFlight(const Config& c, const Eigen::Vector3d& p0,
                                    const Eigen::Vector3d& v0, double duration) {
  Simulation sim(SimSetupOf(c));
  BallRelease rel;
  rel.time = 0.0;
  rel.p_W = p0;
  rel.v_W = v0;
  sim.Reset(rel);
  auto limp = [](const RobotState&) { return JointCommand{}; };
  FunctionController<decltype(limp)> ctl(limp, "limp");
  std::vector<Sample> out;
  out.push_back({0.0, sim.Ball().p_W, sim.Ball().v_W});
  while (sim.time() < duration - 1e-9) {
    const TickInfo info = sim.Tick(ctl);
    EXPECT_TRUE(info.fault.empty()) << info.fault;
    EXPECT_FALSE(info.ball_robot_contact);
    out.push_back({sim.time(), sim.Ball().p_W, sim.Ball().v_W});
  }
  return out;
}

BallFlight Air(const Config& c, double drag_coefficient) {
  return BallFlight::FromAir(c.world.gravity, c.air.density, drag_coefficient, c.ball.radius,
                             c.ball.mass);
}

// C_d by the least-squares fit of the deceleration (header comment, (1)).
double FittedDragCoefficient(const Config& c, const std::vector<Sample>& s) {
  double num = 0.0, den = 0.0;
  for (size_t i = 0; i + 1 < s.size(); ++i) {
    const double dt = s[i + 1].t - s[i].t;
    const Eigen::Vector3d a =
        (s[i + 1].v - s[i].v) / dt + Eigen::Vector3d(0.0, 0.0, c.world.gravity);
    const Eigen::Vector3d v = 0.5 * (s[i].v + s[i + 1].v);
    const Eigen::Vector3d q = v.norm() * v;  // a = −k q
    num -= a.dot(q);
    den += q.squaredNorm();
  }
  const double k = num / den;
  return 2.0 * c.ball.mass * k / (c.air.density * M_PI * c.ball.radius * c.ball.radius);
}

// RMS and largest distance between the simulated positions and PropagateBall's under `f`.
void CompareWithModel(const BallFlight& f, const std::vector<Sample>& s, double* rms, double* max) {
  Eigen::Vector3d p = s[0].p, v = s[0].v;
  double sum = 0.0;
  *max = 0.0;
  for (size_t i = 1; i < s.size(); ++i) {
    PropagateBall(f, s[i].t - s[i - 1].t, &p, &v);
    const double e = (p - s[i].p).norm();
    sum += e * e;
    *max = std::max(*max, e);
  }
  *rms = std::sqrt(sum / (s.size() - 1));
}

// C_d by the closest PropagateBall trajectory (header comment, (2)), on the drag's effect:
// simulated air minus simulated vacuum against modelled drag minus modelled vacuum, so that
// MuJoCo's integration error (common to both runs) cancels.
double BestMatchingDragCoefficient(const Config& c, const std::vector<Sample>& air,
                                   const std::vector<Sample>& vacuum) {
  const BallFlight none{c.world.gravity, 0.0};
  double best = 0.0, best_rms = 1e9;
  for (double cd = 0.30; cd <= 0.80 + 1e-9; cd += 0.005) {
    const BallFlight f = Air(c, cd);
    Eigen::Vector3d p = air[0].p, v = air[0].v, pv = air[0].p, vv = air[0].v;
    double sum = 0.0;
    for (size_t i = 1; i < air.size(); ++i) {
      const double dt = air[i].t - air[i - 1].t;
      PropagateBall(f, dt, &p, &v);
      PropagateBall(none, dt, &pv, &vv);
      sum += ((air[i].p - vacuum[i].p) - (p - pv)).squaredNorm();
    }
    const double rms = std::sqrt(sum / (air.size() - 1));
    if (rms < best_rms) best_rms = rms, best = cd;
  }
  return best;
}

struct Throw {
  const char* name;
  Eigen::Vector3d p0, v0;
  double duration;  // s
};

// A 1.5 m fall (z 2.0 -> 0.5 m in ~0.55 s) and a 3 m/s lob (45°-ish, back to its start height
// in ~0.49 s), both 3 m in front of the robot.
const Throw kThrows[] = {
    {"fall", {3.0, 0.0, 2.0}, {0.0, 0.0, 0.0}, 0.55},
    {"lob", {3.0, 0.0, 1.0}, {1.8, 0.3, 2.38}, 0.48},
};

constexpr double kTennisBallDragCoefficient = 0.55;  // Mehta & Pallis 2001 (header comment)

TEST(Air, SimulatedDragCoefficientIsATennisBalls) {
  const Config c = AirConfig(true);
  ASSERT_EQ(c.air.drag_coefficient, kTennisBallDragCoefficient);  // the shipped default
  for (const Throw& th : kThrows) {
    SCOPED_TRACE(th.name);
    const std::vector<Sample> s = SimulatedFlight(c, th.p0, th.v0, th.duration);
    const std::vector<Sample> s0 = SimulatedFlight(AirConfig(false), th.p0, th.v0, th.duration);
    ASSERT_EQ(s.size(), s0.size());
    const double fitted = FittedDragCoefficient(c, s);
    const double matched = BestMatchingDragCoefficient(c, s, s0);
    std::printf("%s: C_d fitted from the deceleration %.4f, best-matching trajectory %.3f\n",
                th.name, fitted, matched);
    EXPECT_NEAR(fitted, kTennisBallDragCoefficient, 0.10 * kTennisBallDragCoefficient);
    EXPECT_NEAR(matched, kTennisBallDragCoefficient, 0.10 * kTennisBallDragCoefficient);
    // Tighter: the fluid model gives the configured drag (the Stokes part adds ~0.5 %).
    EXPECT_NEAR(fitted, c.air.drag_coefficient, 0.02 * c.air.drag_coefficient);
  }
}

TEST(Air, VacuumHasNoDrag) {
  const Config c = AirConfig(false);
  for (const Throw& th : kThrows) {
    SCOPED_TRACE(th.name);
    const std::vector<Sample> s = SimulatedFlight(c, th.p0, th.v0, th.duration);
    EXPECT_LT(std::abs(FittedDragCoefficient(AirConfig(true), s)), 0.005);
  }
}

TEST(Air, SimulatedFlightAgreesWithPropagateBall) {
  const Config air = AirConfig(true), vacuum = AirConfig(false);
  const BallFlight model = Air(air, air.air.drag_coefficient);
  const BallFlight none{air.world.gravity, 0.0};
  for (const Throw& th : kThrows) {
    SCOPED_TRACE(th.name);
    const std::vector<Sample> s = SimulatedFlight(air, th.p0, th.v0, th.duration);
    const std::vector<Sample> s0 = SimulatedFlight(vacuum, th.p0, th.v0, th.duration);
    ASSERT_EQ(s.size(), s0.size());
    double rms, max, rms_vac, max_vac;
    CompareWithModel(model, s, &rms, &max);
    CompareWithModel(none, s, &rms_vac, &max_vac);
    // Drag minus vacuum: simulated and modelled, sample by sample.
    double max_diff = 0.0, drag_effect = 0.0;
    Eigen::Vector3d p = th.p0, v = th.v0, pv = th.p0, vv = th.v0;
    for (size_t i = 1; i < s.size(); ++i) {
      const double dt = s[i].t - s[i - 1].t;
      PropagateBall(model, dt, &p, &v);
      PropagateBall(none, dt, &pv, &vv);
      const Eigen::Vector3d sim_effect = s[i].p - s0[i].p, model_effect = p - pv;
      max_diff = std::max(max_diff, (sim_effect - model_effect).norm());
      drag_effect = std::max(drag_effect, model_effect.norm());
    }
    std::printf(
        "%s: simulation vs PropagateBall with drag: max %.2f mm (rms %.2f mm); vs vacuum model "
        "max %.2f mm; drag's effect %.2f mm, simulated vs modelled %.3f mm\n",
        th.name, 1e3 * max, 1e3 * rms, 1e3 * max_vac, 1e3 * drag_effect, 1e3 * max_diff);
    EXPECT_LT(max, 3e-3);
    EXPECT_GT(max_vac, 3.0 * max);  // the drag is seen: vacuum is much further off
    EXPECT_GT(drag_effect, 5e-3);   // m: the comparison can tell drag from none
    EXPECT_LT(max_diff, 0.05 * drag_effect + 2e-4);
  }
}

// The force MuJoCo applies, read from qfrc_passive (air on minus air off at the same state):
// on the ball exactly the derivation's −(6π μ r + ½ ρ C_d π r² |v|) v; on the robot only the
// Stokes remainder (ApplyAir's comment), far below anything the controllers would notice.
TEST(Air, FluidForceIsTheDerivedDragOnTheBallAndNegligibleOnTheRobot) {
  const Config con = AirConfig(true), coff = AirConfig(false);
  Simulation on(SimSetupOf(con)), off(SimSetupOf(coff));
  const Simulation::Handles& a = on.handles();
  const Simulation::Handles& b = off.handles();
  ASSERT_EQ(a.m->nv, b.m->nv);
  const int ball_joint = mj_name2id(a.m, mjOBJ_JOINT, "ball");
  const int ball_dof = a.m->jnt_dofadr[ball_joint];
  const int ball_qpos = a.m->jnt_qposadr[ball_joint];
  for (const Simulation::Handles* h : {&a, &b}) {
    // The robot moving fast (trunk 3 m/s, joints 10 rad/s), the ball far away at 4 m/s.
    for (int i = 0; i < h->m->nv; ++i) h->d->qvel[i] = 10.0 * std::sin(1.0 + i);
    h->d->qvel[0] = 3.0, h->d->qvel[1] = -1.0, h->d->qvel[2] = 2.0;
    h->d->qpos[ball_qpos] = 3.0, h->d->qpos[ball_qpos + 2] = 1.5;
    const double vb[3] = {2.0, -1.0, -3.3};
    for (int k = 0; k < 3; ++k) h->d->qvel[ball_dof + k] = vb[k];
    for (int k = 3; k < 6; ++k) h->d->qvel[ball_dof + k] = 0.0;
    mj_forward(h->m, h->d);
  }
  const Eigen::Vector3d v(2.0, -1.0, -3.3);
  const double r = con.ball.radius, rho = con.air.density, mu = con.air.viscosity;
  const Eigen::Vector3d expected =
      -(6.0 * M_PI * mu * r + 0.5 * rho * con.air.drag_coefficient * M_PI * r * r * v.norm()) * v;
  Eigen::Vector3d got;
  for (int k = 0; k < 3; ++k)
    got[k] = a.d->qfrc_passive[ball_dof + k] - b.d->qfrc_passive[ball_dof + k];
  std::printf("ball: fluid force (%.6f, %.6f, %.6f) N, derived (%.6f, %.6f, %.6f) N\n", got[0],
              got[1], got[2], expected[0], expected[1], expected[2]);
  EXPECT_LT((got - expected).norm(), 1e-9 * expected.norm() + 1e-12);
  for (int k = 3; k < 6; ++k)
    EXPECT_EQ(a.d->qfrc_passive[ball_dof + k], b.d->qfrc_passive[ball_dof + k]);  // no torque
  double robot_max = 0.0;
  for (int i = 0; i < a.m->nv; ++i) {
    if (i >= ball_dof && i < ball_dof + 6) continue;
    robot_max = std::max(robot_max, std::abs(a.d->qfrc_passive[i] - b.d->qfrc_passive[i]));
  }
  std::printf("robot: largest fluid generalised force %.3g (N or N m)\n", robot_max);
  EXPECT_GT(robot_max, 0.0);   // MuJoCo's Stokes remainder is there...
  EXPECT_LT(robot_max, 2e-3);  // ...and < 1e-5 of the robot's weight (245 N)
}

// Air off: the model is exactly today's whatever the air section says; on, it differs.
TEST(Air, OffLeavesTheModelUntouched) {
  Config c = AirConfig(false);
  const uint64_t today = Simulation(SimSetupOf(c)).ModelDigest();
  c.air.density = 2.0, c.air.viscosity = 1e-3, c.air.drag_coefficient = 1.0;
  Simulation off(SimSetupOf(c));
  EXPECT_EQ(off.ModelDigest(), today);
  EXPECT_EQ(off.handles().m->opt.density, 0.0);
  EXPECT_EQ(off.handles().m->opt.viscosity, 0.0);
  for (int g = 0; g < off.handles().m->ngeom; ++g)
    EXPECT_EQ(off.handles().m->geom_fluid[mjNFLUID * g], 0.0);  // no geom on the fluid model
  c.air.enabled = true;
  EXPECT_NE(Simulation(SimSetupOf(c)).ModelDigest(), today);
}

}  // namespace
}  // namespace bbq
