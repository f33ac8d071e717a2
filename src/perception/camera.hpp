// A camera frame as every producer (simulator, real RGB-D camera, recorded files) hands it to perception.
// Camera frame convention: OpenCV (x right, y down, z forward along the optical axis), metres.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>

namespace rekep::perception {

struct Intrinsics {
  int width = 0, height = 0;  // pixels
  double fx = 0, fy = 0;      // pixels
  double cx = 0, cy = 0;      // pixels; OpenCV convention: pixel (u, v)'s centre is at (u, v), so a centred
                              // principal point is ((width − 1)/2, (height − 1)/2)
  // Direction (z = 1) in the camera frame of the centre of pixel (u, v): ((u − cx)/fx, (v − cy)/fy, 1).
  Eigen::Vector3d pixel_ray(double u, double v) const { return {(u - cx) / fx, (v - cy) / fy, 1.0}; }
  // Pinhole intrinsics of a width × height image with vertical field of view `fovy` (rad), centred.
  static Intrinsics from_fovy(int width, int height, double fovy);
};

constexpr int kRobotSegment = -2;  // segmentation id of robot pixels (arms, grippers)

struct CameraFrame {
  std::string camera;  // name, unique in the scene
  Intrinsics intrinsics;
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();  // extrinsics: camera → world
  cv::Mat rgb;                                                          // CV_8UC3, RGB order, height × width
  cv::Mat depth;         // CV_32FC1, metres along the optical axis (z-depth); 0 or NaN = no return
  cv::Mat segmentation;  // CV_32SC1, object id per pixel (-1 = background/unknown, kRobotSegment =
                         // the robot); may be empty
  double time = 0.0;     // s, capture time

  // World point of pixel (u, v) with depth z (metres): world_from_camera · (z · pixel_ray(u, v)).
  Eigen::Vector3d back_project(int u, int v, double z) const {
    return world_from_camera * (z * intrinsics.pixel_ray(u, v));
  }
  // Metric depth of pixel (u, v), or 0 when it has no return (0, NaN, negative or infinite).
  float depth_at(int u, int v) const {
    const float z = depth.at<float>(v, u);
    return (z > 0.0f && z < 1e30f) ? z : 0.0f;
  }
  // Throws std::invalid_argument naming the camera and the field when the images do not match the intrinsics
  // (sizes, types) or the intrinsics are not usable.
  void validate() const;
};

// A camera pose looking from `eye` at `target` (world, m) with image "up" as close to `up` as possible,
// OpenCV convention (z forward, y down).
Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                          const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

}  // namespace rekep::perception
