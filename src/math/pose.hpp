// Poses and rotations, in the conventions of the reference code (docs/conventions.md):
//   pose7 = [x y z qx qy qz qw]   (metres; unit quaternion in x, y, z, w order, as SciPy)
//   pose6 = [x y z rx ry rz]      (metres; radians, Euler angles of SciPy's lowercase "xyz" = extrinsic x, y, z)
// In code, orientations are Eigen types; the flat vectors exist for files and optimiser variables.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rekep::math {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
using Quat = Eigen::Quaterniond;
using Pose6 = Eigen::Matrix<double, 6, 1>;
using Pose7 = Eigen::Matrix<double, 7, 1>;

// A rigid transform: maps points of the child frame into the parent frame, p_parent = R p_child + t.
struct Pose {
  Vec3 position = Vec3::Zero();         // metres, in the parent frame
  Quat orientation = Quat::Identity();  // unit quaternion, child frame relative to parent

  static Pose identity() { return {}; }
  static Pose from_matrix(const Mat4& T);  // rotation block orthonormal; quaternion sign as SciPy's from_matrix
  static Pose from_pose7(const Pose7& p);  // quaternion normalised; throws std::invalid_argument if ~0 or NaN
  static Pose from_pose6(const Pose6& p);  // Euler "xyz" extrinsic, exactly as SciPy's from_euler

  Mat4 matrix() const;
  Mat3 rotation() const { return orientation.toRotationMatrix(); }
  Pose7 pose7() const;  // [x y z qx qy qz qw], the quaternion as stored
  Pose6 pose6() const;  // Euler angles as SciPy's as_euler("xyz")

  Pose inverse() const;
  Pose operator*(const Pose& child) const;  // composition: this ∘ child
  Vec3 operator*(const Vec3& p) const { return orientation * p + position; }
};

// SciPy Rotation.from_euler("xyz", e): R = Rz(e.z) · Ry(e.y) · Rx(e.x); quaternion as SciPy composes it.
Quat euler_xyz_to_quat(const Vec3& euler);
Mat3 euler_xyz_to_matrix(const Vec3& euler);
// SciPy Rotation.as_euler("xyz"): e.x, e.z ∈ (−π, π], e.y ∈ [−π/2, π/2]. In gimbal lock (|e.y| = π/2 within
// SciPy's threshold) the third angle is set to 0, as SciPy does (it warns; we do not).
Vec3 matrix_to_euler_xyz(const Mat3& R);
Vec3 quat_to_euler_xyz(const Quat& q);
// SciPy's as_matrix / from_matrix (the quaternion sign SciPy picks: the largest of m00, m11, m22, trace decides).
Mat3 quat_to_matrix(const Quat& q);
Quat matrix_to_quat(const Mat3& R);

// Rotation distance of the reference (angle_between_rotmat): arccos(clip((trace(P Qᵀ) − 1) / 2, −1, 1)), radians.
double rotation_distance(const Mat3& P, const Mat3& Q);
double rotation_distance(const Quat& p, const Quat& q);

// Pose interpolation: position lerp, orientation slerp (shortest arc), t ∈ [0, 1].
Pose interpolate(const Pose& a, const Pose& b, double t);

// The reference's get_linear_interpolation_steps: max(ceil(|pa − pb| / pos_step), ceil(angle / rot_step), 2).
// Only the end poses count. pos_step in metres, rot_step in radians.
int linear_interpolation_steps(const Pose& a, const Pose& b, double pos_step, double rot_step);
// The same from a segment's length (m) and angle (rad) computed elsewhere.
int interpolation_steps(double distance, double angle, double pos_step, double rot_step);

}  // namespace rekep::math
