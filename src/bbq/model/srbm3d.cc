#include "bbq/model/srbm3d.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>

namespace bbq {
namespace {

// Skew-symmetric matrix [r]x with [r]x f = r × f.
Eigen::Matrix3d Skew(const Eigen::Vector3d& r) {
  Eigen::Matrix3d S;
  S << 0.0, -r(2), r(1),  //
      r(2), 0.0, -r(0),   //
      -r(1), r(0), 0.0;
  return S;
}

}  // namespace

Srbm3d::Srbm3d(double mass, const Eigen::Matrix3d& inertia_B) : mass_(mass), inertia_B_(inertia_B) {
  if (!(mass > 0.0)) {
    throw std::invalid_argument("Srbm3d: mass " + std::to_string(mass) + " kg must be > 0");
  }
  // Relative symmetry tolerance: inertias come from config as exact numbers, so anything
  // beyond rounding is a caller error.
  constexpr double kSymmetryTol = 1e-9;
  const Eigen::LLT<Eigen::Matrix3d> llt(inertia_B);
  if ((inertia_B - inertia_B.transpose()).norm() > kSymmetryTol * inertia_B.norm() ||
      llt.info() != Eigen::Success) {
    throw std::invalid_argument("Srbm3d: body inertia must be symmetric positive definite");
  }
  inertia_B_inv_ = llt.solve(Eigen::Matrix3d::Identity());
}

Srbm3d::Srbm3d(const RobotParams& robot, double mass)
    : Srbm3d(mass, Eigen::Vector3d(robot.inertia_xx, robot.inertia_yy, robot.inertia_zz)
                       .asDiagonal()
                       .toDenseMatrix()) {}

Eigen::Matrix3d Srbm3d::RotZ(double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  Eigen::Matrix3d R;
  R << c, -s, 0.0,  //
      s, c, 0.0,    //
      0.0, 0.0, 1.0;
  return R;
}

void Srbm3d::Continuous(double yaw, const FootVectors& r_W, StateMatrix* A, InputMatrix* B) const {
  const Eigen::Matrix3d R_z = RotZ(yaw);
  // I_W^-1 = R_z I_B^-1 R_z^T.
  const Eigen::Matrix3d inertia_W_inv = R_z * inertia_B_inv_ * R_z.transpose();

  A->setZero();
  A->block<3, 3>(kTheta, kOmega) = R_z.transpose();          // Θ̇ = R_z^T ω
  A->block<3, 3>(kPos, kVel) = Eigen::Matrix3d::Identity();  // ṗ = ṗ
  (*A)(kVel + 2, kGravity) = -1.0;                           // z̈ = ... - g

  B->setZero();
  for (int i = 0; i < 4; ++i) {
    B->block<3, 3>(kOmega, 3 * i) = inertia_W_inv * Skew(r_W[i]);       // ω̇ = I_W^-1 r_i × f_i
    B->block<3, 3>(kVel, 3 * i) = Eigen::Matrix3d::Identity() / mass_;  // p̈ = f_i / m
  }
}

Srbm3d::State Srbm3d::Derivative(double yaw, const FootVectors& r_W, const State& x,
                                 const Input& u) const {
  StateMatrix A;
  InputMatrix B;
  Continuous(yaw, r_W, &A, &B);
  return A * x + B * u;
}

void Srbm3d::DiscretizeZoh(const StateMatrix& A, const InputMatrix& B, double dt, StateMatrix* Ad,
                           InputMatrix* Bd) {
  constexpr int kN = kNx + kNu;
  Eigen::Matrix<double, kN, kN> M = Eigen::Matrix<double, kN, kN>::Zero();
  M.topLeftCorner<kNx, kNx>() = A * dt;
  M.topRightCorner<kNx, kNu>() = B * dt;
  const Eigen::Matrix<double, kN, kN> E = M.exp();
  *Ad = E.topLeftCorner<kNx, kNx>();
  *Bd = E.topRightCorner<kNx, kNu>();
}

void Srbm3d::DiscretizeEuler(const StateMatrix& A, const InputMatrix& B, double dt, StateMatrix* Ad,
                             InputMatrix* Bd) {
  *Ad = StateMatrix::Identity() + A * dt;
  *Bd = B * dt;
}

}  // namespace bbq
