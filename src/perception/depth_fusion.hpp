// Depth fusion for the scene ESDF (A.8 "Scene Collision Avoidance"; the paper uses nvblox): depth frames of all
// cameras → occupancy grid over the workspace → exact signed distance transform (scene::Esdf::from_occupancy).
//
// A voxel is occupied when a measured surface point falls in it, or (carve) when it lies behind a measured
// surface in some camera and no camera sees through it (free = its centre projects in front of the measured
// depth by more than surface_band). Pixels of excluded ids (the robot, the grasped object) neither occupy nor
// hide space, but do carve what lies in front of them. Pixels without a return say nothing. With remember_free, a
// voxel that was free in an earlier fuse and is now hidden by excluded pixels (the arm over it) stays free until a
// surface is measured in it; forget() drops that memory (a new scene).
#pragma once

#include <vector>

#include "perception/camera.hpp"
#include "perception/config.hpp"
#include "scene/esdf.hpp"

namespace rekep::perception {

class DepthFusion {
 public:
  // `grid`: the ESDF's voxels (e.g. GridSpec::covering(bounds_min, bounds_max, sdf_voxel_size)).
  explicit DepthFusion(scene::GridSpec grid, FusionConfig config = {});
  // Occupancy (1 = obstacle, grid order of scene::GridSpec) fused from the frames. Throws
  // std::invalid_argument naming a malformed frame. No allocation after the first call with the same sizes.
  const std::vector<unsigned char>& fuse(const std::vector<const CameraFrame*>& frames,
                                         const std::vector<int>& excluded_ids = {});
  // fuse() followed by the exact distance transform: inside positive, metres.
  scene::Esdf esdf(const std::vector<const CameraFrame*>& frames, const std::vector<int>& excluded_ids = {});
  void forget() { seen_free_.clear(); }
  const scene::GridSpec& grid() const { return grid_; }

 private:
  scene::GridSpec grid_;
  FusionConfig config_;
  std::vector<unsigned char> state_, occupied_, excluded_pixels_;
  std::vector<unsigned char> seen_free_;  // per voxel: free in the last fuse, or since then hidden by excluded pixels
};

}  // namespace rekep::perception
