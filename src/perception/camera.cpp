#include "perception/camera.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rekep::perception {

Intrinsics Intrinsics::from_fovy(int width, int height, double fovy) {
  if (width < 1 || height < 1 || !(fovy > 0.0 && fovy < M_PI))
    throw std::invalid_argument("Intrinsics::from_fovy: need width, height ≥ 1 and fovy in (0, π), got " +
                                std::to_string(width) + "x" + std::to_string(height) + ", " + std::to_string(fovy));
  Intrinsics k;
  k.width = width;
  k.height = height;
  k.fy = 0.5 * height / std::tan(0.5 * fovy);
  k.fx = k.fy;
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  return k;
}

void CameraFrame::validate() const {
  const std::string where = "camera frame '" + camera + "': ";
  const Intrinsics& k = intrinsics;
  if (k.width < 1 || k.height < 1 || !(k.fx > 0) || !(k.fy > 0) || !std::isfinite(k.cx) || !std::isfinite(k.cy))
    throw std::invalid_argument(where + "intrinsics need width, height ≥ 1 and fx, fy > 0, got " +
                                std::to_string(k.width) + "x" + std::to_string(k.height) + " fx " +
                                std::to_string(k.fx) + " fy " + std::to_string(k.fy));
  auto check = [&](const cv::Mat& m, int type, const char* field, const char* type_name) {
    if (m.empty()) throw std::invalid_argument(where + field + " is empty");
    if (m.rows != k.height || m.cols != k.width || m.type() != type)
      throw std::invalid_argument(where + field + " must be " + std::to_string(k.height) + "x" +
                                  std::to_string(k.width) + " " + type_name + ", got " + std::to_string(m.rows) + "x" +
                                  std::to_string(m.cols) + " of OpenCV type " + std::to_string(m.type()));
  };
  check(rgb, CV_8UC3, "rgb", "CV_8UC3");
  check(depth, CV_32FC1, "depth", "CV_32FC1");
  if (!segmentation.empty()) check(segmentation, CV_32SC1, "segmentation", "CV_32SC1");
  if (!world_from_camera.matrix().allFinite()) throw std::invalid_argument(where + "world_from_camera is not finite");
}

Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(up);  // image right = forward × up (y down)
  if (x.norm() < 1e-9) x = z.unitOrthogonal();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

}  // namespace rekep::perception
