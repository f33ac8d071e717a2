#include "math/pose.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace rekep::math {

Pose Pose::from_matrix(const Mat4& T) {
  Pose p;
  p.position = T.block<3, 1>(0, 3);
  p.orientation = matrix_to_quat(T.block<3, 3>(0, 0));
  return p;
}

Pose Pose::from_pose7(const Pose7& v) {
  const Eigen::Vector4d q = v.tail<4>();
  const double n = q.norm();
  if (!std::isfinite(n) || n < 1e-12 || !v.head<3>().allFinite()) {
    std::ostringstream msg;
    msg << "pose7 [" << v.transpose() << "]: expected finite values and a non-zero quaternion (x y z w)";
    throw std::invalid_argument(msg.str());
  }
  Pose p;
  p.position = v.head<3>();
  p.orientation = Quat(q[3] / n, q[0] / n, q[1] / n, q[2] / n);
  return p;
}

Pose Pose::from_pose6(const Pose6& v) {
  Pose p;
  p.position = v.head<3>();
  p.orientation = euler_xyz_to_quat(v.tail<3>());
  return p;
}

Mat4 Pose::matrix() const {
  Mat4 T = Mat4::Identity();
  T.block<3, 3>(0, 0) = rotation();
  T.block<3, 1>(0, 3) = position;
  return T;
}

Pose7 Pose::pose7() const {
  Pose7 v;
  v << position, orientation.x(), orientation.y(), orientation.z(), orientation.w();
  return v;
}

Pose6 Pose::pose6() const {
  Pose6 v;
  v << position, quat_to_euler_xyz(orientation);
  return v;
}

Pose Pose::inverse() const {
  Pose p;
  p.orientation = orientation.conjugate();
  p.position = -(p.orientation * position);
  return p;
}

Pose Pose::operator*(const Pose& child) const {
  Pose p;
  p.orientation = orientation * child.orientation;
  p.position = orientation * child.position + position;
  return p;
}

Quat euler_xyz_to_quat(const Vec3& e) {
  // Extrinsic x, then y, then z: q = qz ⊗ qy ⊗ qx, each an elementary rotation with w = cos(θ/2).
  const Quat qx(std::cos(e.x() / 2), std::sin(e.x() / 2), 0, 0);
  const Quat qy(std::cos(e.y() / 2), 0, std::sin(e.y() / 2), 0);
  const Quat qz(std::cos(e.z() / 2), 0, 0, std::sin(e.z() / 2));
  return (qz * (qy * qx)).normalized();
}

Mat3 euler_xyz_to_matrix(const Vec3& e) { return euler_xyz_to_quat(e).toRotationMatrix(); }

Vec3 quat_to_euler_xyz(const Quat& q) { return matrix_to_euler_xyz(quat_to_matrix(q)); }

Vec3 matrix_to_euler_xyz(const Mat3& R) {
  // SciPy 1.10's _compute_euler_from_matrix (Shuster & Markley's general Euler decomposition) specialised to
  // extrinsic "xyz". SciPy reverses an extrinsic sequence and decomposes it as intrinsic "zyx":
  // n1 = z, n2 = y, n3 = x, so lambda = atan2((n1 × n2)·n3, n1·n3) = atan2(−1, 0) = −π/2, and
  // T = C R Cᵀ Λ with C = [n2; n1 × n2; n1] and Λ = [[1, 0, 0], [0, cl, sl], [0, −sl, cl]].
  // The branches (eps on the middle angle, the gimbal-lock formulas, the final wrap) are SciPy's, so results
  // agree with it to rounding, including in and near gimbal lock.
  Mat3 C;
  C << 0, 1, 0, -1, 0, 0, 0, 0, 1;
  Mat3 L;
  L << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  const double offset = std::atan2(-1.0, 0.0);
  const Mat3 T = (C * R) * (C.transpose() * L);

  double a0, a1, a2;
  a1 = std::acos(std::clamp(T(2, 2), -1.0, 1.0));
  constexpr double eps = 1e-7;
  const bool safe1 = std::abs(a1) >= eps;
  const bool safe2 = std::abs(a1 - M_PI) >= eps;
  a1 += offset;
  if (safe1 && safe2) {
    a0 = std::atan2(T(0, 2), -T(1, 2));
    a2 = std::atan2(T(2, 0), T(2, 1));
    if (a1 < -M_PI / 2 || a1 > M_PI / 2) {
      a0 += M_PI;
      a1 = 2 * offset - a1;
      a2 -= M_PI;
    }
  } else {
    // Extrinsic: the first (reversed) angle is set to 0, so the third of the returned triple is 0.
    a0 = 0.0;
    a2 = !safe1 ? std::atan2(T(1, 0) - T(0, 1), T(0, 0) + T(1, 1)) : -std::atan2(T(1, 0) + T(0, 1), T(0, 0) - T(1, 1));
  }
  auto wrap = [](double a) { return a < -M_PI ? a + 2 * M_PI : (a > M_PI ? a - 2 * M_PI : a); };
  return {wrap(a2), wrap(a1), wrap(a0)};
}

Mat3 quat_to_matrix(const Quat& q_in) {
  // SciPy's as_matrix formula (w² + x² − y² − z² form) after SciPy's normalisation (x, y, z, w summed in that
  // order), so that Euler angles derived from it match SciPy's to rounding even near gimbal lock, where the
  // middle angle's arccos amplifies a one-ulp difference a millionfold.
  const double n = std::sqrt(q_in.x() * q_in.x() + q_in.y() * q_in.y() + q_in.z() * q_in.z() + q_in.w() * q_in.w());
  const double x = q_in.x() / n, y = q_in.y() / n, z = q_in.z() / n, w = q_in.w() / n;
  const double x2 = x * x, y2 = y * y, z2 = z * z, w2 = w * w;
  const double xy = x * y, zw = z * w, xz = x * z, yw = y * w, yz = y * z, xw = x * w;
  Mat3 m;
  m << x2 - y2 - z2 + w2, 2 * (xy - zw), 2 * (xz + yw), 2 * (xy + zw), -x2 + y2 - z2 + w2, 2 * (yz - xw), 2 * (xz - yw),
      2 * (yz + xw), -x2 - y2 + z2 + w2;
  return m;
}

Quat matrix_to_quat(const Mat3& m) {
  // SciPy's from_matrix (Markley 2008): the largest of (m00, m11, m22, trace) picks the formula, which fixes the
  // quaternion's sign the way SciPy does.
  const double tr = m.trace();
  const double d[4] = {m(0, 0), m(1, 1), m(2, 2), tr};
  const int choice = int(std::max_element(d, d + 4) - d);
  double q[4];  // x y z w
  if (choice == 3) {
    q[0] = m(2, 1) - m(1, 2);
    q[1] = m(0, 2) - m(2, 0);
    q[2] = m(1, 0) - m(0, 1);
    q[3] = 1 + tr;
  } else {
    const int i = choice, j = (i + 1) % 3, k = (j + 1) % 3;
    q[i] = 1 - tr + 2 * m(i, i);
    q[j] = m(j, i) + m(i, j);
    q[k] = m(k, i) + m(i, k);
    q[3] = m(k, j) - m(j, k);
  }
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  return Quat(q[3] / n, q[0] / n, q[1] / n, q[2] / n);
}

double rotation_distance(const Mat3& P, const Mat3& Q) {
  const double c = ((P * Q.transpose()).trace() - 1.0) / 2.0;
  return std::acos(std::clamp(c, -1.0, 1.0));
}

double rotation_distance(const Quat& p, const Quat& q) {
  return rotation_distance(p.toRotationMatrix(), q.toRotationMatrix());
}

Pose interpolate(const Pose& a, const Pose& b, double t) {
  Pose p;
  p.position = (1.0 - t) * a.position + t * b.position;
  p.orientation = a.orientation.slerp(t, b.orientation).normalized();
  return p;
}

int interpolation_steps(double distance, double angle, double pos_step, double rot_step) {
  const int n_pos = static_cast<int>(std::ceil(distance / pos_step));
  const int n_rot = static_cast<int>(std::ceil(angle / rot_step));
  return std::max({n_pos, n_rot, 2});
}

int linear_interpolation_steps(const Pose& a, const Pose& b, double pos_step, double rot_step) {
  return interpolation_steps((a.position - b.position).norm(), rotation_distance(a.orientation, b.orientation),
                             pos_step, rot_step);
}

}  // namespace rekep::math
