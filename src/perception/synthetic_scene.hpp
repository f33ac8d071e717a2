// Scenes of analytic primitives (boxes, spheres, capped cylinders) ray-cast into camera frames with exact depth,
// segmentation and signed distance: the ground truth that tests and `rekep bench perception` measure
// proposal, tracking and depth fusion against, independent of the simulator.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "perception/camera.hpp"
#include "scene/primitive.hpp"

namespace rekep::perception {

struct Primitive {
  enum class Shape { box, sphere, cylinder };
  Shape shape = Shape::box;
  int object = 0;  // segmentation id written for its pixels (several primitives may share one)
  Eigen::Isometry3d world_from_local = Eigen::Isometry3d::Identity();
  Eigen::Vector3d size{0.05, 0.05, 0.05};  // m; box: half extents; sphere: x = radius; cylinder: x = radius,
                                           // z = half length along local z
  cv::Vec3b colour{200, 200, 200};         // RGB
  cv::Vec3b stripe_colour{0, 0, 0};        // RGB of stripes across local z (texture), when stripe_period > 0
  double stripe_period = 0.0;              // m

  // The shape as scene::Primitive (MuJoCo's size semantics), and the signed distance of a world point to it (m),
  // POSITIVE INSIDE (the ESDF convention), exact for each shape.
  scene::Primitive geometry() const;
  double signed_distance(const Eigen::Vector3d& p) const;
};

struct RenderedView {
  CameraFrame frame;     // rgb (headlight-shaded), z-depth, segmentation (-1 = nothing hit)
  cv::Mat local_points;  // CV_32FC3, the hit in its primitive's local frame (m); NaN where nothing is hit
  cv::Mat primitive;     // CV_32SC1, index into SyntheticScene::primitives, -1 where nothing is hit
};

struct SyntheticScene {
  std::vector<Primitive> primitives;

  // Ray-casts every pixel centre; nearest hit wins.
  RenderedView render(const std::string& camera, const Intrinsics& k, const Eigen::Isometry3d& world_from_camera,
                      double time = 0.0) const;
  // Union of the primitives whose object id is not in `excluded` (positive inside; −1e3 with none left).
  double signed_distance(const Eigen::Vector3d& p, const std::vector<int>& excluded = {}) const;
};

}  // namespace rekep::perception
