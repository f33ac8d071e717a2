// Offscreen rendering of a MuJoCo scene with no display: EGL surfaceless on Mesa (llvmpipe on CPU-only
// machines), RGB + metric z-depth + per-pixel object ids, as perception::CameraFrame (OpenCV camera frame:
// x right, y down, z forward; MuJoCo's cameras look along their −z with y up, converted here).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "perception/camera.hpp"

struct mjModel_;
struct mjData_;

namespace rekep::sim {

class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Renderer {
 public:
  // Creates the EGL context and MuJoCo's GL resources for `m`, whose offscreen buffer is raised to at least
  // max_width × max_height pixels (it edits m->vis.global.offwidth/offheight). `geom_object[g]` is the id
  // written to the segmentation for geom g (object id, perception::kRobotSegment, -1 = background/unknown).
  // Throws RenderError when EGL or the GL context cannot be created (the message says why).
  Renderer(mjModel_* m, int max_width, int max_height, std::vector<int> geom_object);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // One frame of camera `camera_id` at width × height (≤ the maximum): rgb, depth (m, 0 = no return) and,
  // when `segmentation`, the object ids. Throws RenderError on a bad camera id or size.
  perception::CameraFrame render(const mjData_* d, int camera_id, int width, int height, bool segmentation = true);
  // Intrinsics and extrinsics of a camera at a resolution, without rendering.
  static perception::Intrinsics intrinsics(const mjModel_* m, int camera_id, int width, int height);
  static Eigen::Isometry3d world_from_camera(const mjData_* d, int camera_id);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rekep::sim
