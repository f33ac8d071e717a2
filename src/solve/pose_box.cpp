#include "solve/pose_box.hpp"

#include <cmath>

#include "solve/so3.hpp"

namespace rekep::solve {

PoseBox::PoseBox(const Eigen::Vector3d& bounds_min, const Eigen::Vector3d& bounds_max) {
  Vec6 hi;
  lo << bounds_min, -M_PI, -M_PI, -M_PI;
  hi << bounds_max, M_PI, M_PI, M_PI;
  scale = (hi - lo) / 2;
}

math::Pose PoseBox::pose(const double* u) const {
  const Vec6 v = value(u);
  math::Pose out;
  out.position = v.head<3>();
  out.orientation = math::Quat(so3::EulerMap(v.tail<3>()).R);
  return out;
}

Vec6 PoseBox::normalise(const math::Pose& p) const {
  Vec6 v;
  v << p.position, math::quat_to_euler_xyz(p.orientation);
  return ((v - lo).cwiseQuotient(scale).array() - 1.0).cwiseMax(-1.0).cwiseMin(1.0).matrix();
}

}  // namespace rekep::solve
