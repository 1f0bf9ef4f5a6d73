#include "bbq/model/centroidal.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace bbq {
namespace {

template <class A>
std::string List(const A& a) {
  std::ostringstream os;
  os.precision(17);
  os << "[";
  for (size_t i = 0; i < a.size(); ++i) os << (i ? ", " : "") << a[i];
  os << "]";
  return os.str();
}

[[noreturn]] void Refuse(const std::string& body, const std::string& what) {
  throw std::invalid_argument("CentroidalModel: body " + body + ": " + what);
}

template <class A>
void CheckFinite(const std::string& body, const char* name, const A& a) {
  for (double x : a)
    if (!std::isfinite(x)) Refuse(body, std::string(name) + " = " + List(a) + " is not finite");
}

CentroidalModel::Body MakeBody(const std::string& name, const RobotBodyParams& p, int parent) {
  CheckFinite(name, "mass", std::array<double, 1>{p.mass});
  CheckFinite(name, "com", p.com);
  CheckFinite(name, "inertia", p.inertia);
  if (p.mass < 0.0) Refuse(name, "mass = " + List(std::array<double, 1>{p.mass}) + " < 0");
  CentroidalModel::Body b;
  b.parent = parent;
  b.mass = p.mass;
  b.com = Eigen::Vector3d(p.com[0], p.com[1], p.com[2]);
  const auto& i = p.inertia;  // xx yy zz xy xz yz
  b.inertia << i[0], i[3], i[4], i[3], i[1], i[5], i[4], i[5], i[2];
  const double scale = b.inertia.cwiseAbs().maxCoeff();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(b.inertia, Eigen::EigenvaluesOnly);
  if (eig.eigenvalues().minCoeff() < -1e-12 * scale)
    Refuse(name, "inertia = " + List(p.inertia) + " is not positive semi-definite");
  return b;
}

}  // namespace

CentroidalModel::CentroidalModel(const RobotBodiesParams& bodies) {
  bodies_[0] = MakeBody("trunk", bodies.trunk, -1);
  for (int k = 0; k < RobotBodiesParams::kNumLinks; ++k) {
    const RobotLinkParams& l = bodies.links[k];
    const std::string name = RobotBodiesParams::kLinkNames[k];
    // Leg i's hip hangs from the trunk, its thigh from the hip, its calf from the thigh.
    Body& b = bodies_[1 + k] = MakeBody(name, l.body, k % 3 == 0 ? 0 : k);
    CheckFinite(name, "origin", l.origin);
    CheckFinite(name, "axis", l.axis);
    b.origin = Eigen::Vector3d(l.origin[0], l.origin[1], l.origin[2]);
    b.axis = Eigen::Vector3d(l.axis[0], l.axis[1], l.axis[2]);
    if (std::abs(b.axis.norm() - 1.0) > 1e-9)
      Refuse(name, "axis = " + List(l.axis) + " is not of unit length");
  }
  for (const Body& b : bodies_) mass_ += b.mass;
  if (!(mass_ > 0.0)) Refuse("(all)", "the total mass is not positive");
}

CentroidalState CentroidalModel::Compute(const BaseJointState& x) const {
  // Forward pass: each body's rotation, origin, CoM, angular velocity and CoM velocity in W.
  std::array<Eigen::Matrix3d, kNumBodies> R;
  std::array<Eigen::Vector3d, kNumBodies> p, w, v, c, vc;
  R[0] = x.q_WB.normalized().toRotationMatrix();
  p[0] = x.p_WB;
  w[0] = R[0] * x.w_B;
  v[0] = x.v_WB;
  for (int k = 1; k < kNumBodies; ++k) {
    const Body& b = bodies_[k];
    const int P = b.parent;
    p[k] = p[P] + R[P] * b.origin;
    R[k] = R[P] * Eigen::AngleAxisd(x.q[k - 1], b.axis).toRotationMatrix();
    w[k] = w[P] + R[k] * b.axis * x.dq[k - 1];
    v[k] = v[P] + w[P].cross(p[k] - p[P]);
  }
  CentroidalState out;
  Eigen::Vector3d mc = Eigen::Vector3d::Zero(), mvc = Eigen::Vector3d::Zero();
  for (int k = 0; k < kNumBodies; ++k) {
    const Eigen::Vector3d r = R[k] * bodies_[k].com;
    c[k] = p[k] + r;
    vc[k] = v[k] + w[k].cross(r);
    mc += bodies_[k].mass * c[k];
    mvc += bodies_[k].mass * vc[k];
  }
  out.com_W = mc / mass_;
  out.vcom_W = mvc / mass_;
  // Sums about the CoM.
  out.L_W.setZero();
  out.Ic_W.setZero();
  for (int k = 0; k < kNumBodies; ++k) {
    const Body& b = bodies_[k];
    const Eigen::Matrix3d I_W = R[k] * b.inertia * R[k].transpose();
    const Eigen::Vector3d r = c[k] - out.com_W;
    out.L_W += I_W * w[k] + b.mass * r.cross(vc[k] - out.vcom_W);
    out.Ic_W += I_W + b.mass * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
  }
  return out;
}

}  // namespace bbq
