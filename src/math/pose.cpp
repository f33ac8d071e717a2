#include "math/pose.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace rekep::math {

Pose Pose::from_matrix(const Mat4& T) {
  Pose p;
  p.position = T.block<3, 1>(0, 3);
  p.orientation = Quat(Mat3(T.block<3, 3>(0, 0))).normalized();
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

Vec3 quat_to_euler_xyz(const Quat& q) { return matrix_to_euler_xyz(q.normalized().toRotationMatrix()); }

Vec3 matrix_to_euler_xyz(const Mat3& R) {
  // R = Rz(c) Ry(b) Rx(a): R(2,0) = −sin b, R(2,1) = cos b sin a, R(2,2) = cos b cos a,
  // R(1,0) = cos b sin c, R(0,0) = cos b cos c.
  const double sb = std::clamp(-R(2, 0), -1.0, 1.0);
  const double b = std::asin(sb);
  double a, c;
  if (std::abs(std::abs(sb) - 1.0) < 1e-7) {
    c = 0.0;
    // Gimbal lock: only a ∓ c is determined; with c = 0, a from the remaining block.
    a = sb > 0 ? std::atan2(R(0, 1), R(1, 1)) : std::atan2(-R(0, 1), R(1, 1));
  } else {
    a = std::atan2(R(2, 1), R(2, 2));
    c = std::atan2(R(1, 0), R(0, 0));
  }
  return {a, b, c};
}

double rotation_distance(const Mat3& P, const Mat3& Q) {
  const double c = ((P * Q.transpose()).trace() - 1.0) / 2.0;
  return std::acos(std::clamp(c, -1.0, 1.0));
}

double rotation_distance(const Quat& p, const Quat& q) { return rotation_distance(p.toRotationMatrix(), q.toRotationMatrix()); }

Pose interpolate(const Pose& a, const Pose& b, double t) {
  Pose p;
  p.position = (1.0 - t) * a.position + t * b.position;
  p.orientation = a.orientation.slerp(t, b.orientation).normalized();
  return p;
}

int linear_interpolation_steps(const Pose& a, const Pose& b, double pos_step, double rot_step) {
  const double dpos = (a.position - b.position).norm();
  const double drot = rotation_distance(a.orientation, b.orientation);
  const int n_pos = static_cast<int>(std::ceil(dpos / pos_step));
  const int n_rot = static_cast<int>(std::ceil(drot / rot_step));
  return std::max({n_pos, n_rot, 2});
}

}  // namespace rekep::math
