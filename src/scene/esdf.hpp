// The Euclidean signed distance field the solvers read for scene collision (A.8 "Scene Collision Avoidance").
// Sign convention of the reference: distance is POSITIVE INSIDE obstacles and negative in free space, metres.
// Grid: voxel (i, j, k) has its centre at origin + (i, j, k) · voxel_size; data is x-slowest, z-fastest
// (C order, as the reference's numpy array), size nx · ny · nz.
#pragma once

#include <Eigen/Core>
#include <algorithm>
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
  // value(p, gradient), except where every sample of the 4×4×4-cell block around p lies below `level` (so the
  // interpolated value does too): then `level` at once, gradient zero. The collision costs sum max(0, d − level),
  // to which both answers add exactly 0; the block test is one read of a small table instead of eight.
  double value_or_below(const Eigen::Vector3d& p, double level, Eigen::Vector3d* gradient = nullptr) const;

  const GridSpec& spec() const { return spec_; }
  const std::vector<double>& values() const { return values_; }
  bool empty() const { return values_.empty(); }

 private:
  // The cell of p (c: its lowest sample's index, t: p's place in it, 0..1) or false beyond the grid (or NaN).
  bool locate(const Eigen::Vector3d& p, int c[3], double t[3]) const;
  double interpolate(const int c[3], const double t[3], Eigen::Vector3d* gradient) const;
  std::size_t block_index(int x, int y, int z) const {  // block (x, y, z) in block_max_
    return std::size_t((long(x) * blocks_.y() + y) * blocks_.z() + z);
  }

  static constexpr int kBlock = 4;  // cells per block edge of block_max_
  GridSpec spec_;
  std::vector<double> values_;
  double outside_ = 0.0;
  Eigen::Vector3d inv_spacing_ = Eigen::Vector3d::Constant(100.0);  // 1 / spacing
  // Per block of kBlock³ cells, the largest of their samples plus a margin ≥ the interpolation's rounding
  // (+∞ if one is NaN): blocks x-slowest as the values, shape blocks_.
  std::vector<double> block_max_;
  Eigen::Vector3i blocks_ = Eigen::Vector3i::Zero();
};

// Defined here so the solvers' per-point loops inline them (the hot path of the collision costs).
inline bool Esdf::locate(const Eigen::Vector3d& p, int c[3], double t[3]) const {
  // Like scipy's RegularGridInterpolator(bounds_error=False): a point on the closed grid box interpolates, one
  // outside (or NaN) does not. Cell index clamped so the last sample's face belongs to the last cell.
  for (int a = 0; a < 3; ++a) {
    const double u = (p[a] - spec_.origin[a]) * inv_spacing_[a];
    const int n = spec_.shape[a];
    if (!(u >= 0.0 && u <= n - 1)) return false;
    if (n == 1) {
      c[a] = 0;
      t[a] = 0.0;
      continue;
    }
    c[a] = std::min(int(u), n - 2);
    t[a] = u - c[a];
  }
  return true;
}

inline double Esdf::interpolate(const int c[3], const double t[3], Eigen::Vector3d* gradient) const {
  const int sy = spec_.shape.y() > 1 ? 1 : 0, sz = spec_.shape.z() > 1 ? 1 : 0, sx = spec_.shape.x() > 1 ? 1 : 0;
  const long nz = spec_.shape.z(), nyz = long(spec_.shape.y()) * nz;
  const double* b = values_.data() + c[0] * nyz + c[1] * nz + c[2];
  const double v000 = b[0], v001 = b[sz], v010 = b[sy * nz], v011 = b[sy * nz + sz];
  const double v100 = b[sx * nyz], v101 = b[sx * nyz + sz], v110 = b[sx * nyz + sy * nz],
               v111 = b[sx * nyz + sy * nz + sz];
  const double tx = t[0], ty = t[1], tz = t[2];
  const double v00 = v000 + tz * (v001 - v000), v01 = v010 + tz * (v011 - v010);
  const double v10 = v100 + tz * (v101 - v100), v11 = v110 + tz * (v111 - v110);
  const double v0 = v00 + ty * (v01 - v00), v1 = v10 + ty * (v11 - v10);
  if (gradient) {
    const double dz00 = v001 - v000, dz01 = v011 - v010, dz10 = v101 - v100, dz11 = v111 - v110;
    const double dz0 = dz00 + ty * (dz01 - dz00), dz1 = dz10 + ty * (dz11 - dz10);
    (*gradient)[0] = sx ? (v1 - v0) * inv_spacing_.x() : 0.0;
    (*gradient)[1] = sy ? ((v01 - v00) + tx * ((v11 - v10) - (v01 - v00))) * inv_spacing_.y() : 0.0;
    (*gradient)[2] = sz ? (dz0 + tx * (dz1 - dz0)) * inv_spacing_.z() : 0.0;
  }
  return v0 + tx * (v1 - v0);
}

inline double Esdf::value(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const {
  if (gradient) gradient->setZero();
  int c[3];
  double t[3];
  if (values_.empty() || !locate(p, c, t)) return outside_;
  return interpolate(c, t, gradient);
}

inline double Esdf::value_or_below(const Eigen::Vector3d& p, double level, Eigen::Vector3d* gradient) const {
  if (gradient) gradient->setZero();
  int c[3];
  double t[3];
  if (values_.empty() || !locate(p, c, t)) return outside_;
  if (block_max_[block_index(c[0] / kBlock, c[1] / kBlock, c[2] / kBlock)] < level) return level;
  return interpolate(c, t, gradient);
}

}  // namespace rekep::scene
