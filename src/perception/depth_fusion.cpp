#include "perception/depth_fusion.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rekep::perception {

namespace {
// Per voxel and fuse: seen free, hidden behind a surface, hidden behind excluded pixels, a surface in it.
enum : unsigned char { kFree = 1, kBehind = 2, kHit = 4, kOccluded = 8 };
}  // namespace

DepthFusion::DepthFusion(scene::GridSpec grid, FusionConfig config) : grid_(std::move(grid)), config_(config) {
  if (grid_.shape.minCoeff() < 1 || !(grid_.spacing.minCoeff() > 0))
    throw std::invalid_argument("depth fusion: the grid needs a positive shape and spacing");
  if (!(config_.surface_band >= 0) || !(config_.max_depth >= 0))
    throw std::invalid_argument("depth_fusion.surface_band and max_depth must be ≥ 0");
}

const std::vector<unsigned char>& DepthFusion::fuse(const std::vector<const CameraFrame*>& frames,
                                                    const std::vector<int>& excluded_ids) {
  state_.assign(std::size_t(grid_.size()), 0);
  const int nx = grid_.shape.x(), ny = grid_.shape.y(), nz = grid_.shape.z();
  const float band = float(config_.surface_band);
  const float max_depth = config_.max_depth > 0 ? float(config_.max_depth) : INFINITY;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    if (!frames[f]) throw std::invalid_argument("depth fusion: frame " + std::to_string(f) + " is null");
    const CameraFrame& fr = *frames[f];
    if (fr.depth.empty() || fr.depth.type() != CV_32FC1 || fr.depth.rows != fr.intrinsics.height ||
        fr.depth.cols != fr.intrinsics.width || !(fr.intrinsics.fx > 0) || !(fr.intrinsics.fy > 0))
      throw std::invalid_argument("depth fusion: camera frame '" + fr.camera +
                                  "' needs a CV_32FC1 depth image of its intrinsics' size and fx, fy > 0");
    const bool has_seg = !fr.segmentation.empty() && !excluded_ids.empty();
    if (has_seg && (fr.segmentation.type() != CV_32SC1 || fr.segmentation.size() != fr.depth.size()))
      throw std::invalid_argument("depth fusion: camera frame '" + fr.camera +
                                  "': segmentation must be CV_32SC1 of the depth image's size");
    const int W = fr.intrinsics.width, H = fr.intrinsics.height;
    excluded_pixels_.assign(std::size_t(W) * H, 0);
    if (has_seg)
      for (int v = 0; v < H; ++v) {
        const int* seg = fr.segmentation.ptr<int>(v);
        for (int u = 0; u < W; ++u)
          if (std::find(excluded_ids.begin(), excluded_ids.end(), seg[u]) != excluded_ids.end())
            excluded_pixels_[std::size_t(v) * W + u] = 1;
      }
    // Voxel centres in the camera frame, incrementally: c(i, j, k) = base + i·ax + j·ay + k·az.
    const Eigen::Isometry3d cam_from_world = fr.world_from_camera.inverse();
    const Eigen::Matrix3d R = cam_from_world.linear();
    const Eigen::Vector3f base = (cam_from_world * grid_.origin).cast<float>();
    const Eigen::Vector3f ax = (R.col(0) * grid_.spacing.x()).cast<float>(),
                          ay = (R.col(1) * grid_.spacing.y()).cast<float>(),
                          az = (R.col(2) * grid_.spacing.z()).cast<float>();
    const float fx = float(fr.intrinsics.fx), fy = float(fr.intrinsics.fy), cx = float(fr.intrinsics.cx),
                cy = float(fr.intrinsics.cy);
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < ny; ++j) {
        const Eigen::Vector3f row = base + float(i) * ax + float(j) * ay;
        unsigned char* st = state_.data() + grid_.index(i, j, 0);
        for (int k = 0; k < nz; ++k) {
          const Eigen::Vector3f c = row + float(k) * az;
          if (c.z() <= 1e-4f) continue;
          const float iz = 1.0f / c.z();
          const int u = int(std::lround(fx * c.x() * iz + cx)), v = int(std::lround(fy * c.y() * iz + cy));
          if (u < 0 || v < 0 || u >= W || v >= H) continue;
          const float d = fr.depth.ptr<float>(v)[u];
          if (!(d > 0.0f && d <= max_depth)) continue;  // no return: unknown
          if (c.z() < d - band)
            st[k] |= kFree;
          else
            st[k] |= excluded_pixels_[std::size_t(v) * W + u] ? kOccluded : kBehind;
        }
      }
    // Measured surface points occupy their voxel.
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const float d = fr.depth.ptr<float>(v)[u];
        if (!(d > 0.0f && d <= max_depth) || excluded_pixels_[std::size_t(v) * W + u]) continue;
        const Eigen::Vector3d g = (fr.back_project(u, v, d) - grid_.origin).cwiseQuotient(grid_.spacing);
        const long i = std::lround(g.x()), j = std::lround(g.y()), k = std::lround(g.z());
        if (i < 0 || j < 0 || k < 0 || i >= nx || j >= ny || k >= nz) continue;
        state_[std::size_t(grid_.index(int(i), int(j), int(k)))] |= kHit;
      }
  }
  occupied_.resize(state_.size());
  if (seen_free_.size() != state_.size()) seen_free_.assign(state_.size(), 0);
  for (std::size_t i = 0; i < state_.size(); ++i) {
    const unsigned char s = state_[i];
    const bool hit = s & kHit, remembered = config_.remember_free && seen_free_[i] && (s & kOccluded);
    occupied_[i] = hit || (config_.carve && (s & kBehind) && !(s & kFree) && !remembered) ? 1 : 0;
    seen_free_[i] = !hit && ((s & kFree) || remembered);
  }
  return occupied_;
}

scene::Esdf DepthFusion::esdf(const std::vector<const CameraFrame*>& frames, const std::vector<int>& excluded_ids) {
  return scene::Esdf::from_occupancy(grid_, fuse(frames, excluded_ids));
}

}  // namespace rekep::perception
