// The Euclidean signed distance field the solvers read for scene collision (A.8 "Scene Collision Avoidance").
// Sign convention of the reference: distance is POSITIVE INSIDE obstacles and negative in free space, metres.
// Grid: voxel (i, j, k) has its centre at origin + (i, j, k) · voxel_size; data is x-slowest, z-fastest
// (C order, as the reference's numpy array), size nx · ny · nz.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

namespace rekep::scene {

struct GridSpec {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // m, world position of voxel (0, 0, 0)'s sample point
  double voxel_size = 0.01;                          // m, spacing of samples (per axis: see `spacing`)
  Eigen::Vector3i shape = Eigen::Vector3i::Zero();   // nx, ny, nz samples
  // Per-axis spacing. Equal to voxel_size for our grids; the reference's interpolator stretches its axes to
  // linspace(min, max, n) (spacing (max − min)/(n − 1)); problem files set it explicitly (docs/conventions.md).
  Eigen::Vector3d spacing = Eigen::Vector3d::Constant(0.01);

  // A grid covering [min, max] at `voxel` spacing, ceil((max − min)/voxel) samples an axis starting at min.
  static GridSpec covering(const Eigen::Vector3d& min, const Eigen::Vector3d& max, double voxel);
  long size() const { return long(shape.x()) * shape.y() * shape.z(); }
  long index(int i, int j, int k) const { return (long(i) * shape.y() + j) * shape.z() + k; }
  Eigen::Vector3d point(int i, int j, int k) const {
    return origin + Eigen::Vector3d(i * spacing.x(), j * spacing.y(), k * spacing.z());
  }
};

class Esdf {
 public:
  Esdf() = default;
  // values: spec.size() signed distances (inside positive). Throws std::invalid_argument on a size mismatch.
  Esdf(GridSpec spec, std::vector<double> values, double outside_value = 0.0);

  // Exact Euclidean distance transform of an occupancy grid (occupied[i] != 0 = inside an obstacle):
  // distance from each free voxel centre to the nearest occupied one (negative), and from each occupied voxel
  // to the nearest free one (positive), in metres.
  static Esdf from_occupancy(const GridSpec& spec, const std::vector<unsigned char>& occupied);
  // Sampled from an exact signed distance function (positive inside), e.g. simulator primitives: ground truth.
  static Esdf from_function(const GridSpec& spec, const std::function<double(const Eigen::Vector3d&)>& sdf);

  // Trilinear interpolation at a world point (m); `outside_value` beyond the grid (the reference: 0).
  // With gradient != nullptr also writes ∂d/∂p (1/m·m = unitless), zero outside. Never throws, never allocates.
  double value(const Eigen::Vector3d& p, Eigen::Vector3d* gradient = nullptr) const;

  const GridSpec& spec() const { return spec_; }
  const std::vector<double>& values() const { return values_; }
  bool empty() const { return values_.empty(); }

 private:
  GridSpec spec_;
  std::vector<double> values_;
  double outside_ = 0.0;
  Eigen::Vector3d inv_spacing_ = Eigen::Vector3d::Constant(100.0);  // 1 / spacing
};

}  // namespace rekep::scene
