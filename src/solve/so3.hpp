// Rotation calculus the solvers' analytic gradients chain through (internal to solve). Perturbations are in the
// body frame: R ← R · Exp(δ). Written here because Eigen has the exponential/log map (AngleAxis) but not
// their Jacobians.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace rekep::solve::so3 {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

inline Mat3 hat(const Vec3& w) {
  Mat3 m;
  m << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return m;
}

inline Mat3 exp(const Vec3& w) {
  const double t = w.norm();
  if (t < 1e-12) return Mat3::Identity() + hat(w);
  return Eigen::AngleAxisd(t, w / t).toRotationMatrix();
}

// Rotation vector of R, angle in [0, π].
inline Vec3 log(const Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

// Right Jacobian: Exp(φ + δ) ≈ Exp(φ) Exp(Jr(φ) δ).
inline Mat3 right_jacobian(const Vec3& phi) {
  const double t = phi.norm();
  const Mat3 K = hat(phi);
  if (t < 1e-6) return Mat3::Identity() - 0.5 * K + K * K / 6.0;
  return Mat3::Identity() - (1.0 - std::cos(t)) / (t * t) * K + (t - std::sin(t)) / (t * t * t) * K * K;
}

// Inverse of the right Jacobian: Log(Exp(φ) Exp(δ)) ≈ φ + Jr⁻¹(φ) δ. Left versions: J_l(φ) = J_r(−φ).
inline Mat3 right_jacobian_inverse(const Vec3& phi) {
  const double t = phi.norm();
  const Mat3 K = hat(phi);
  if (t < 1e-6) return Mat3::Identity() + 0.5 * K + K * K / 12.0;
  const double c = 1.0 / (t * t) - (1.0 + std::cos(t)) / (2.0 * t * std::sin(t));
  return Mat3::Identity() + 0.5 * K + c * K * K;
}

// SciPy's extrinsic "xyz" Euler map R(e) = Rz(e.z) Ry(e.y) Rx(e.x), and its body Jacobian E(e):
// R(e + de) ≈ R(e) Exp(E(e) de), so ∂f/∂e = E(e)ᵀ ∂f/∂δ. Columns: x̂, Rxᵀ ŷ, (Ry Rx)ᵀ ẑ.
struct EulerMap {
  Mat3 R;
  Mat3 E;
  explicit EulerMap(const Vec3& e) {
    const double ca = std::cos(e.x()), sa = std::sin(e.x()), cb = std::cos(e.y()), sb = std::sin(e.y());
    const double cc = std::cos(e.z()), sc = std::sin(e.z());
    Mat3 Rx, Ry, Rz;
    Rx << 1, 0, 0, 0, ca, -sa, 0, sa, ca;
    Ry << cb, 0, sb, 0, 1, 0, -sb, 0, cb;
    Rz << cc, -sc, 0, sc, cc, 0, 0, 0, 1;
    const Mat3 RyRx = Ry * Rx;
    R = Rz * RyRx;
    E.col(0) = Vec3::UnitX();
    E.col(1) = Rx.row(1).transpose();
    E.col(2) = RyRx.row(2).transpose();
  }
};

// angle(P, Q) = |Log(Qᵀ P)| (the reference's angle_between_rotmat) and its gradient w.r.t. a body perturbation
// of P. Zero gradient at angle 0 where the function has a kink.
inline double angle_and_gradient(const Mat3& P, const Mat3& Q, Vec3* d_body) {
  const Vec3 phi = log(Q.transpose() * P);
  const double a = phi.norm();
  if (d_body) *d_body = a > 1e-12 ? Vec3(phi / a) : Vec3::Zero();
  return a;
}

// The angle (rad) of a direction from the world's +z (the tilt of an object whose up is v), in [0, π].
inline double tilt(const Vec3& v) { return std::atan2(v.head<2>().norm(), v.z()); }

}  // namespace rekep::solve::so3
