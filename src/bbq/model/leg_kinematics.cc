#include "bbq/model/leg_kinematics.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace bbq {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

void CheckLeg(int leg) {
  if (leg < 0 || leg > 3) {
    throw std::out_of_range("LegKinematics: leg index " + std::to_string(leg) +
                            " not in 0..3 (FR, FL, RR, RL)");
  }
}

// Wraps `a` into [lo, lo + 2π).
double WrapFrom(double a, double lo) {
  double w = std::fmod(a - lo, kTwoPi);
  if (w < 0.0) w += kTwoPi;
  return lo + w;
}

// Wraps `a` into [-π, π).
double WrapPi(double a) {
  return WrapFrom(a, -std::numbers::pi);
}

}  // namespace

LegJointLimits::LegJointLimits(const RobotParams& robot) {
  constexpr double kThighWindow[2] = {-1.0, 3.5};  // rad
  lower = {robot.hip_range[0],
           std::max({kThighWindow[0], robot.thigh_front_range[0], robot.thigh_rear_range[0]}),
           robot.calf_range[0]};
  upper = {robot.hip_range[1],
           std::min({kThighWindow[1], robot.thigh_front_range[1], robot.thigh_rear_range[1]}),
           robot.calf_range[1]};
}

LegKinematics::LegKinematics(const RobotParams& robot) : robot_(robot), limits_(robot) {}

double LegKinematics::SignX(int leg) {
  CheckLeg(leg);
  return leg < 2 ? 1.0 : -1.0;  // FR, FL front; RR, RL rear
}

double LegKinematics::SignY(int leg) {
  CheckLeg(leg);
  return (leg % 2 == 0) ? -1.0 : 1.0;  // FR, RR right (-y); FL, RL left (+y)
}

Eigen::Vector3d LegKinematics::HipPosition(int leg) const {
  return {SignX(leg) * robot_.hip_x, SignY(leg) * robot_.hip_y, 0.0};
}

LegKinematics::LegChain LegKinematics::Chain(int leg, const Eigen::Vector3d& q) const {
  LegChain c;
  c.y_H = SignY(leg) * robot_.thigh_offset_y;
  c.s12 = std::sin(q(1) + q(2));
  c.c12 = std::cos(q(1) + q(2));
  c.x_H = -robot_.thigh_length * std::sin(q(1)) - robot_.calf_length * c.s12;
  c.z_H = -robot_.thigh_length * std::cos(q(1)) - robot_.calf_length * c.c12;
  c.s0 = std::sin(q(0));
  c.c0 = std::cos(q(0));
  return c;
}

Eigen::Vector3d LegKinematics::FootPosition(int leg, const Eigen::Vector3d& q) const {
  const LegChain c = Chain(leg, q);
  // p_B = p_hip + R_x(q_hip) (x_H, y_H, z_H).
  return HipPosition(leg) +
         Eigen::Vector3d(c.x_H, c.c0 * c.y_H - c.s0 * c.z_H, c.s0 * c.y_H + c.c0 * c.z_H);
}

Eigen::Matrix3d LegKinematics::FootJacobian(int leg, const Eigen::Vector3d& q) const {
  const LegChain c = Chain(leg, q);
  const double l2 = robot_.calf_length;
  const double y_H = c.y_H, x_H = c.x_H, z_H = c.z_H, s0 = c.s0, c0 = c.c0;
  const double s12 = c.s12, c12 = c.c12;

  Eigen::Matrix3d J_B;
  // Hip: d/dq_hip R_x v = e_x x (R_x v) = (0, -z, y) of the rotated vector.
  J_B.col(0) << 0.0, -(s0 * y_H + c0 * z_H), c0 * y_H - s0 * z_H;
  // Thigh: d(x_H, z_H)/dq_thigh = (z_H, -x_H); calf: (-l2 c12, l2 s12); both rotated by R_x.
  const double dx1 = z_H, dz1 = -x_H;
  const double dx2 = -l2 * c12, dz2 = l2 * s12;
  J_B.col(1) << dx1, -s0 * dz1, c0 * dz1;
  J_B.col(2) << dx2, -s0 * dz2, c0 * dz2;
  return J_B;
}

Eigen::Vector3d LegKinematics::LinkPoint(int leg, int link, const Eigen::Vector3d& q,
                                         const Eigen::Vector3d& offset, Eigen::Matrix3d* J) const {
  CheckLeg(leg);
  if (link != 1 && link != 2) throw std::out_of_range("LegKinematics: link must be 1 or 2");
  const Eigen::Vector3d ex = Eigen::Vector3d::UnitX(), ey = Eigen::Vector3d::UnitY();
  const Eigen::Matrix3d Rx = Eigen::AngleAxisd(q(0), ex).toRotationMatrix();
  const Eigen::Matrix3d Ry1 = Eigen::AngleAxisd(q(1), ey).toRotationMatrix();
  const Eigen::Matrix3d Ry2 = Eigen::AngleAxisd(q(2), ey).toRotationMatrix();
  const Eigen::Vector3d thigh_joint(0.0, SignY(leg) * robot_.thigh_offset_y, 0.0);
  // In the hip frame H (before R_x): v = thigh_joint + R_y1 w, w in the thigh frame.
  const Eigen::Vector3d w_calf = Ry2 * offset;  // the point relative to the knee, thigh frame
  const Eigen::Vector3d w =
      link == 1 ? offset
                : Eigen::Vector3d(Eigen::Vector3d(0.0, 0.0, -robot_.thigh_length) + w_calf);
  const Eigen::Vector3d v = thigh_joint + Ry1 * w;
  const Eigen::Vector3d p = HipPosition(leg) + Rx * v;
  if (J) {
    J->col(0) = ex.cross(Rx * v);        // about the hip axis (x, in B)
    J->col(1) = Rx * ey.cross(Ry1 * w);  // about the thigh axis (y of H)
    J->col(2) = link == 2 ? Eigen::Vector3d(Rx * Ry1 * ey.cross(w_calf))  // about the knee
                          : Eigen::Vector3d::Zero();
  }
  return p;
}

bool LegKinematics::InverseKinematics(int leg, const Eigen::Vector3d& p_B,
                                      Eigen::Vector3d* q) const {
  const double l1 = robot_.thigh_length;
  const double l2 = robot_.calf_length;
  const double y_H = SignY(leg) * robot_.thigh_offset_y;
  const Eigen::Vector3d rel_B = p_B - HipPosition(leg);

  // Hip: (rel_y, rel_z) = R(q_hip) (y_H, z_H) in the y-z plane, so |z_H| follows from the
  // distance, and q_hip from the angle difference.
  const double z_sq = rel_B(1) * rel_B(1) + rel_B(2) * rel_B(2) - y_H * y_H;
  if (z_sq < 0.0) return false;  // inside the cylinder of radius thigh_offset_y about hip axis
  const double z_abs = std::sqrt(z_sq);

  // Sagittal plane: the knee angle from the thigh-to-foot distance (law of cosines).
  const double x_H = rel_B(0);
  const double c2 = (x_H * x_H + z_sq - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
  if (c2 < -1.0 || c2 > 1.0) return false;  // too far or too close to the thigh joint
  const double q_calf = -std::acos(c2);     // knee backward: q_calf in [-π, 0]
  const double a = l1 + l2 * std::cos(q_calf);
  const double b = l2 * std::sin(q_calf);

  // Two hip solutions (z_H = -|z| or +|z|); the robot's is foot below the thigh joint
  // (z_H < 0). The other is returned only if the first violates the limits.
  for (const double z_H : {-z_abs, z_abs}) {
    const double q_hip = WrapPi(std::atan2(rel_B(2), rel_B(1)) - std::atan2(z_H, y_H));
    // (-z_H, -x_H) = Rot(q_thigh) (a, b).
    const double q_thigh = WrapFrom(std::atan2(-x_H, -z_H) - std::atan2(b, a), limits_.lower(1));
    const Eigen::Vector3d q_sol(q_hip, q_thigh, q_calf);
    if (limits_.Contains(q_sol)) {
      *q = q_sol;
      return true;
    }
    if (z_abs == 0.0) break;  // both branches coincide
  }
  return false;
}

Eigen::Vector3d LegKinematics::StandJoints(double hip_to_foot_height) const {
  const double l1 = robot_.thigh_length;
  const double l2 = robot_.calf_length;
  const double h = hip_to_foot_height;
  const double c2 = (h * h - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
  const double q_calf = (c2 >= -1.0 && c2 <= 1.0) ? -std::acos(c2) : 0.0;
  if (!(h > 0.0) || c2 < -1.0 || c2 > 1.0 || q_calf < limits_.lower(2) ||
      q_calf > limits_.upper(2)) {
    throw std::invalid_argument("LegKinematics::StandJoints: height " + std::to_string(h) +
                                " m not reachable with the calf in [" +
                                std::to_string(limits_.lower(2)) + ", " +
                                std::to_string(limits_.upper(2)) + "] rad");
  }
  // Foot at (x_H, z_H) = (0, -h): q_thigh = atan2(0, h) - atan2(b, a).
  const double q_thigh = -std::atan2(l2 * std::sin(q_calf), l1 + l2 * std::cos(q_calf));
  return {0.0, q_thigh, q_calf};
}

}  // namespace bbq
