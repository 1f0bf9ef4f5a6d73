#include "bbq/qp/mpc_scenario.h"

#include <stdexcept>
#include <string>

#include "bbq/model/srbm3d.h"

namespace bbq::qp {

MpcQp::Weights JumpQpScenario::DefaultWeights() {
  MpcQp::Weights w;
  w.Q << 20, 20, 5, 50, 50, 100, 1, 1, 1, 5, 5, 10, 0;
  w.Q_terminal = 5.0 * w.Q;
  w.W.setConstant(1e-6);
  return w;
}

MpcQp::StateVector SampleJumpQp(const JumpQpScenario& s, const RobotParams& robot,
                                std::mt19937& rng, MpcQp* mpc) {
  if (mpc->max_horizon() < s.horizon) {
    throw std::invalid_argument("SampleJumpQp: MPC max horizon " +
                                std::to_string(mpc->max_horizon()) + " < scenario horizon " +
                                std::to_string(s.horizon));
  }
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const int h = s.horizon;
  const double yaw = s.yaw_range * unit(rng);
  const double T = s.push_duration;
  // t_now such that dt = (T − t_now) / h ≥ dt_min.
  const double t_latest = T - h * s.dt_min;
  const double t_now = t_latest > 0.0 ? 0.5 * (1.0 + unit(rng)) * t_latest : 0.0;
  const double dt = (T - t_now) / h;
  const double ax = s.vx_takeoff / T, az = s.vz_takeoff / T;  // m/s², along the heading
  const Eigen::Matrix3d R_z = Srbm3d::RotZ(yaw);

  // Reference state at time t (heading = yaw; forward motion along the heading).
  auto reference = [&](double t) {
    MpcQp::StateVector x = MpcQp::StateVector::Zero();
    x(Srbm3d::kTheta + 2) = yaw;
    x.segment<3>(Srbm3d::kPos) = R_z * Eigen::Vector3d(0.5 * ax * t * t, 0.0, 0.0);
    x(Srbm3d::kPos + 2) = s.z0 + 0.5 * az * t * t;
    x.segment<3>(Srbm3d::kVel) = R_z * Eigen::Vector3d(ax * t, 0.0, 0.0);
    x(Srbm3d::kVel + 2) = az * t;
    x(Srbm3d::kGravity) = 9.81;
    return x;
  };
  // Feet on the ground under the hips of the crouched pose (in W), fixed during the push.
  Srbm3d::FootVectors feet_W;
  for (int i = 0; i < 4; ++i) {
    const double sx = (i == 0 || i == 1) ? 1.0 : -1.0;  // FR FL front
    const double sy = (i == 1 || i == 3) ? 1.0 : -1.0;  // FL RL left
    feet_W[i] =
        R_z * Eigen::Vector3d(sx * robot.hip_x, sy * (robot.hip_y + robot.thigh_offset_y), 0.0);
  }

  const Srbm3d model(robot, robot.mass);
  for (int k = 0; k < h; ++k) {
    const MpcQp::StateVector xk = reference(t_now + k * dt);
    Srbm3d::FootVectors r_W;
    for (int i = 0; i < 4; ++i) r_W[i] = feet_W[i] - xk.segment<3>(Srbm3d::kPos);
    Srbm3d::StateMatrix A;
    Srbm3d::InputMatrix B;
    model.Continuous(yaw, r_W, &A, &B);
    MpcQp::Knot& knot = mpc->knot(k);
    Srbm3d::DiscretizeZoh(A, B, dt, &knot.A, &knot.B);
    knot.x_ref = reference(t_now + (k + 1) * dt);
    knot.contact = {true, true, true, true};
  }

  MpcQp::StateVector x0 = reference(t_now);
  for (int i = 0; i < 3; ++i) {
    x0(Srbm3d::kTheta + i) += s.angle_noise * unit(rng);
    x0(Srbm3d::kPos + i) += s.position_noise * unit(rng);
    x0(Srbm3d::kOmega + i) += s.angular_velocity_noise * unit(rng);
    x0(Srbm3d::kVel + i) += s.velocity_noise * unit(rng);
  }
  return x0;
}

}  // namespace bbq::qp
