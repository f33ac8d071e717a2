#include "scene/esdf.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace rekep::scene {

GridSpec GridSpec::covering(const Eigen::Vector3d& min, const Eigen::Vector3d& max, double voxel) {
  if (!(voxel > 0.0) || !std::isfinite(voxel))
    throw std::invalid_argument("GridSpec::covering: voxel size must be positive and finite, got " +
                                std::to_string(voxel));
  GridSpec s;
  s.origin = min;
  s.voxel_size = voxel;
  s.spacing = Eigen::Vector3d::Constant(voxel);
  for (int a = 0; a < 3; ++a) {
    if (!(max[a] > min[a]))
      throw std::invalid_argument("GridSpec::covering: bounds max must exceed min on axis " + std::to_string(a));
    s.shape[a] = std::max(1, int(std::ceil((max[a] - min[a]) / voxel - 1e-9)));
  }
  return s;
}

Esdf::Esdf(GridSpec spec, std::vector<double> values, double outside_value)
    : spec_(std::move(spec)), values_(std::move(values)), outside_(outside_value) {
  if (spec_.shape.minCoeff() < 1)
    throw std::invalid_argument("Esdf: grid shape must be at least 1 on every axis");
  if (long(values_.size()) != spec_.size())
    throw std::invalid_argument("Esdf: expected " + std::to_string(spec_.size()) + " values (shape " +
                                std::to_string(spec_.shape.x()) + "x" + std::to_string(spec_.shape.y()) + "x" +
                                std::to_string(spec_.shape.z()) + "), got " + std::to_string(values_.size()));
  if (!(spec_.spacing.minCoeff() > 0.0)) throw std::invalid_argument("Esdf: grid spacing must be positive");
  for (int a = 0; a < 3; ++a) {
    lattice_.origin[a] = spec_.origin[a];
    lattice_.inv_spacing[a] = 1.0 / spec_.spacing[a];
    lattice_.shape[a] = spec_.shape[a];
  }
  lattice_.stride_y = spec_.shape.z();
  lattice_.stride_x = long(spec_.shape.y()) * spec_.shape.z();
  full_ = spec_.shape.minCoeff() > 1;
  // Blocks of kBlock³ cells; cell c (samples c, c + 1 an axis) lies in block c / kBlock, whose samples are
  // kBlock·b … kBlock·b + kBlock (clamped to the grid; a face's samples belong to the blocks on both sides).
  Eigen::Vector3i blocks;
  for (int a = 0; a < 3; ++a) blocks[a] = (std::max(1, spec_.shape[a] - 1) + kBlock - 1) / kBlock;
  lattice_.blocks_y = blocks.y();
  lattice_.blocks_z = blocks.z();
  block_max_.resize(std::size_t(blocks.prod()));
  auto samples = [&](int a, int b) {  // block b's samples on axis a: [first, last]
    return std::pair{kBlock * b, std::min(kBlock * (b + 1), spec_.shape[a] - 1)};
  };
  for (int x = 0; x < blocks.x(); ++x)
    for (int y = 0; y < blocks.y(); ++y)
      for (int z = 0; z < blocks.z(); ++z) {
        const auto [i0, i1] = samples(0, x);
        const auto [j0, j1] = samples(1, y);
        const auto [k0, k1] = samples(2, z);
        double m = -std::numeric_limits<double>::infinity();
        for (int i = i0; i <= i1; ++i)
          for (int j = j0; j <= j1; ++j)
            for (int k = k0; k <= k1; ++k) {
              const double v = values_[std::size_t(spec_.index(i, j, k))];
              m = std::isnan(v) ? std::numeric_limits<double>::infinity() : std::max(m, v);  // NaN: never below
            }
        block_max_[block_index(lattice_, x, y, z)] = m;
      }
  // Trilinear interpolation is a convex combination of a cell's eight samples: the exact value is at most their
  // largest; the computed one exceeds it by a few rounding errors of the samples' size, which the margin covers.
  for (double& m : block_max_)
    if (std::isfinite(m)) m += 1e-12 * (1.0 + std::fabs(m));
}

namespace {

// Felzenszwalb & Huttenlocher (2012), "Distance transforms of sampled functions": the 1-D squared distance
// transform d(p) = min_q (f(q) + (w·(p − q))²) by the lower envelope of parabolas, O(n). Written by hand: no
// Debian library gives an exact signed Euclidean transform in metres on an anisotropic grid (dynamicEDT3D is
// unsigned and in cells). `stride` walks one grid line inside `data`; scratch vectors are sized n (+1).
void squared_dt_1d(double* data, long stride, int n, double w, std::vector<double>& f, std::vector<int>& v,
                   std::vector<double>& z) {
  const double inf = std::numeric_limits<double>::infinity();
  for (int q = 0; q < n; ++q) f[q] = data[q * stride];
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (f[q] == inf) continue;  // an infinite parabola never lies on the envelope
    const double xq = w * q;
    while (k >= 0) {
      const double xv = w * v[k];
      const double s = ((f[q] + xq * xq) - (f[v[k]] + xv * xv)) / (2.0 * (xq - xv));
      if (s <= z[k]) {
        --k;
      } else {
        ++k;
        v[k] = q;
        z[k] = s;
        z[k + 1] = inf;
        break;
      }
    }
    if (k < 0) {
      k = 0;
      v[0] = q;
      z[0] = -inf;
      z[1] = inf;
    }
  }
  if (k < 0) return;  // no finite sample on this line: stays infinite
  int j = 0;
  for (int q = 0; q < n; ++q) {
    const double xq = w * q;
    while (z[j + 1] < xq) ++j;
    const double d = xq - w * v[j];
    data[q * stride] = d * d + f[v[j]];
  }
}

// Squared Euclidean distance (m²) from every voxel to the nearest voxel with `seed[i]` true (infinite if none).
std::vector<double> squared_edt(const GridSpec& s, const std::vector<unsigned char>& occupied, bool seed_value) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> d(occupied.size());
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = ((occupied[i] != 0) == seed_value) ? 0.0 : inf;
  const int nmax = s.shape.maxCoeff();
  std::vector<double> f(nmax);
  std::vector<int> v(nmax);
  std::vector<double> z(nmax + 1);
  const int nx = s.shape.x(), ny = s.shape.y(), nz = s.shape.z();
  for (int i = 0; i < nx; ++i)  // along z (stride 1)
    for (int j = 0; j < ny; ++j) squared_dt_1d(&d[s.index(i, j, 0)], 1, nz, s.spacing.z(), f, v, z);
  for (int i = 0; i < nx; ++i)  // along y (stride nz)
    for (int k = 0; k < nz; ++k) squared_dt_1d(&d[s.index(i, 0, k)], nz, ny, s.spacing.y(), f, v, z);
  for (int j = 0; j < ny; ++j)  // along x (stride ny·nz)
    for (int k = 0; k < nz; ++k) squared_dt_1d(&d[s.index(0, j, k)], long(ny) * nz, nx, s.spacing.x(), f, v, z);
  return d;
}

}  // namespace

Esdf Esdf::from_occupancy(const GridSpec& spec, const std::vector<unsigned char>& occupied) {
  if (long(occupied.size()) != spec.size())
    throw std::invalid_argument("Esdf::from_occupancy: expected " + std::to_string(spec.size()) +
                                " occupancy cells, got " + std::to_string(occupied.size()));
  const std::vector<double> to_occupied = squared_edt(spec, occupied, true);
  const std::vector<double> to_free = squared_edt(spec, occupied, false);
  // With no obstacle at all (or no free cell) the distance is unbounded; the grid's diagonal stands in for it.
  const double far = (spec.shape.cast<double>().cwiseProduct(spec.spacing)).norm();
  std::vector<double> values(occupied.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (occupied[i] != 0)
      values[i] = std::isfinite(to_free[i]) ? std::sqrt(to_free[i]) : far;
    else
      values[i] = std::isfinite(to_occupied[i]) ? -std::sqrt(to_occupied[i]) : -far;
  }
  return Esdf(spec, std::move(values));
}

Esdf Esdf::from_function(const GridSpec& spec, const std::function<double(const Eigen::Vector3d&)>& sdf) {
  std::vector<double> values(spec.size());
  for (int i = 0; i < spec.shape.x(); ++i)
    for (int j = 0; j < spec.shape.y(); ++j)
      for (int k = 0; k < spec.shape.z(); ++k) values[spec.index(i, j, k)] = sdf(spec.point(i, j, k));
  return Esdf(spec, std::move(values));
}

}  // namespace rekep::scene
