// The Euclidean signed distance field the solvers read for scene collision (A.8 "Scene Collision Avoidance").
// Sign convention of the reference: distance is POSITIVE INSIDE obstacles and negative in free space, metres.
// Grid: voxel (i, j, k) has its centre at origin + (i, j, k) · voxel_size; data is x-slowest, z-fastest
// (C order, as the reference's numpy array), size nx · ny · nz.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <functional>
#include <vector>

// x86-64 with GCC or Clang: sum_above has an AVX2 kernel, chosen at run time where the CPU has AVX2.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define REKEP_ESDF_AVX2 1
#else
#define REKEP_ESDF_AVX2 0
#endif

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
  // Σ_i max(0, value_or_below(R·q_i + t, level) − level) over the n points q_i of `points` (n × 3, row-major, m)
  // moved by the rigid transform (R, t): the collision costs' sum. With g_t and g_body (both or neither) also its
  // derivatives in t (Σ ∇_i over the points above level) and in a body-frame rotation δ of R → R·Exp(δ)
  // (Σ q_i × Rᵀ∇_i). Equal to the bit to the loop over value_or_below, and faster (the grid's constants stay in
  // registers across the points; with AVX2, four points at a time: avx2()).
  double sum_above(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, const double* points, long n, double level,
                   Eigen::Vector3d* g_t = nullptr, Eigen::Vector3d* g_body = nullptr) const;

  // Whether sum_above runs its AVX2 kernel, four points at a time: the scalar loop's sums and gradients to the bit,
  // faster (`rekep bench solve` against `--scalar-esdf`; figures in docs/benchmarks.md). True on a full
  // grid where the CPU has AVX2. use_avx2(false) forces the scalar loop (tests, benchmarks); true only where the
  // kernel is available.
  bool avx2() const { return avx2_; }
  void use_avx2(bool on);

  const GridSpec& spec() const { return spec_; }
  const std::vector<double>& values() const { return values_; }
  bool empty() const { return values_.empty(); }

 private:
  // What a lookup reads, in one value that sum_above copies so its loop keeps it in registers.
  struct Lattice {
    double origin[3] = {0, 0, 0}, inv_spacing[3] = {100, 100, 100};  // m, 1/m
    int shape[3] = {0, 0, 0};
    long stride_y = 0, stride_x = 0;  // values_ index steps of y (nz) and x (ny·nz)
    long blocks_y = 0, blocks_z = 0;  // block_max_'s shape in y and z (x is not needed to index it)
  };
  // kFull: every axis has two samples or more, so the one-sample cases drop out (same arithmetic otherwise).
  // The cell of p (c: its lowest sample's index, t: p's place in it, 0..1) or false beyond the grid (or NaN).
  template <bool kFull>
  static bool locate(const Lattice& g, const Eigen::Vector3d& p, int c[3], double t[3]);
  template <bool kFull>
  static double interpolate(const Lattice& g, const double* values, const int c[3], const double t[3],
                            Eigen::Vector3d* gradient);
  static std::size_t block_index(const Lattice& g, int x, int y, int z) {  // block (x, y, z) in block_max_
    return std::size_t((long(x) * g.blocks_y + y) * g.blocks_z + z);
  }
  template <bool kFull>
  double value_or_below(const Lattice& g, const Eigen::Vector3d& p, double level, Eigen::Vector3d* gradient) const;
  // sum_above's running sums: the collision sum, its gradient sums in t and in the body rotation.
  struct Sums {
    double sum = 0.0;
    Eigen::Vector3d t = Eigen::Vector3d::Zero(), body = Eigen::Vector3d::Zero();
  };
  // Point q's term d (with kGradient its lookup's gradient too) added to s if above the level: the one place both
  // batch loops add, so the AVX2 kernel adds as the scalar loop does.
  template <bool kGradient>
  static void add_term(Sums& s, double d, const Eigen::Vector3d& q, const Eigen::Vector3d& gradient,
                       const Eigen::Matrix3d& R) {
    if (!(d > 0.0)) return;
    s.sum += d;
    if (kGradient) {
      s.t += gradient;
      s.body += q.cross(R.transpose() * gradient);
    }
  }
  // The batch loops over n points, continuing the sums in s.
  template <bool kFull, bool kGradient>
  void sum_above(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, const double* points, long n, double level,
                 Sums& s) const;
  void sum_above_avx2(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, const double* points, long n, double level,
                      bool gradient, Sums& s) const;

  static constexpr int kBlock = 4;  // cells per block edge of block_max_
  GridSpec spec_;
  std::vector<double> values_;
  double outside_ = 0.0;
  Lattice lattice_;
  bool full_ = false;  // every axis has two samples or more
  bool avx2_ = false, avx2_available_ = false;
  // Per block of kBlock³ cells, the largest of their samples plus a margin ≥ the interpolation's rounding
  // (+∞ if one is NaN): blocks x-slowest as the values, indexed by block_index.
  std::vector<double> block_max_;
};

// Defined here so the solvers' per-point loops inline them (the hot path of the collision costs).
template <bool kFull>
inline bool Esdf::locate(const Lattice& g, const Eigen::Vector3d& p, int c[3], double t[3]) {
  // Like scipy's RegularGridInterpolator(bounds_error=False): a point on the closed grid box interpolates, one
  // outside (or NaN) does not. Cell index clamped so the last sample's face belongs to the last cell.
  for (int a = 0; a < 3; ++a) {
    const double u = (p[a] - g.origin[a]) * g.inv_spacing[a];
    const int n = g.shape[a];
    if (!(u >= 0.0 && u <= n - 1)) return false;
    if (!kFull && n == 1) {
      c[a] = 0;
      t[a] = 0.0;
      continue;
    }
    c[a] = std::min(int(u), n - 2);
    t[a] = u - c[a];
  }
  return true;
}

template <bool kFull>
inline double Esdf::interpolate(const Lattice& g, const double* values, const int c[3], const double t[3],
                                Eigen::Vector3d* gradient) {
  const int sx = kFull || g.shape[0] > 1 ? 1 : 0, sy = kFull || g.shape[1] > 1 ? 1 : 0,
            sz = kFull || g.shape[2] > 1 ? 1 : 0;
  const long nz = g.stride_y, nyz = g.stride_x;
  const double* b = values + c[0] * nyz + c[1] * nz + c[2];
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
    (*gradient)[0] = sx ? (v1 - v0) * g.inv_spacing[0] : 0.0;
    (*gradient)[1] = sy ? ((v01 - v00) + tx * ((v11 - v10) - (v01 - v00))) * g.inv_spacing[1] : 0.0;
    (*gradient)[2] = sz ? (dz0 + tx * (dz1 - dz0)) * g.inv_spacing[2] : 0.0;
  }
  return v0 + tx * (v1 - v0);
}

template <bool kFull>
inline double Esdf::value_or_below(const Lattice& g, const Eigen::Vector3d& p, double level,
                                   Eigen::Vector3d* gradient) const {
  int c[3];
  double t[3];
  if (!locate<kFull>(g, p, c, t)) return outside_;
  if (block_max_[block_index(g, c[0] / kBlock, c[1] / kBlock, c[2] / kBlock)] < level) return level;
  return interpolate<kFull>(g, values_.data(), c, t, gradient);
}

inline double Esdf::value(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const {
  if (gradient) gradient->setZero();
  int c[3];
  double t[3];
  if (values_.empty()) return outside_;
  if (full_)
    return locate<true>(lattice_, p, c, t) ? interpolate<true>(lattice_, values_.data(), c, t, gradient) : outside_;
  return locate<false>(lattice_, p, c, t) ? interpolate<false>(lattice_, values_.data(), c, t, gradient) : outside_;
}

inline double Esdf::value_or_below(const Eigen::Vector3d& p, double level, Eigen::Vector3d* gradient) const {
  if (gradient) gradient->setZero();
  if (values_.empty()) return outside_;
  return full_ ? value_or_below<true>(lattice_, p, level, gradient)
               : value_or_below<false>(lattice_, p, level, gradient);
}

template <bool kFull, bool kGradient>
inline void Esdf::sum_above(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, const double* points, long n,
                            double level, Sums& s) const {
  const Lattice g = lattice_;  // local copies: no store in the loop can alias them
  Sums acc = s;
  Eigen::Vector3d grad;
  for (long i = 0; i < n; ++i) {
    const Eigen::Vector3d q = Eigen::Map<const Eigen::Vector3d>(points + 3 * i);
    const Eigen::Vector3d w = R * q + t;
    if (kGradient) grad.setZero();
    const double d = value_or_below<kFull>(g, w, level, kGradient ? &grad : nullptr) - level;  // 0: surely below
    add_term<kGradient>(acc, d, q, grad, R);
  }
  s = acc;
}

inline double Esdf::sum_above(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, const double* points, long n,
                              double level, Eigen::Vector3d* g_t, Eigen::Vector3d* g_body) const {
  if (g_t) {
    g_t->setZero();
    g_body->setZero();
  }
  if (values_.empty()) {  // outside_ everywhere, no slope
    const double d = outside_ - level;
    return d > 0.0 ? double(n) * d : 0.0;
  }
  Sums s;
  if (avx2_) {  // never set without the kernel
#if REKEP_ESDF_AVX2
    sum_above_avx2(R, t, points, n, level, g_t != nullptr, s);
#endif
  } else if (full_) {
    if (g_t)
      sum_above<true, true>(R, t, points, n, level, s);
    else
      sum_above<true, false>(R, t, points, n, level, s);
  } else {
    if (g_t)
      sum_above<false, true>(R, t, points, n, level, s);
    else
      sum_above<false, false>(R, t, points, n, level, s);
  }
  if (g_t) {
    *g_t = s.t;
    *g_body = s.body;
  }
  return s.sum;
}

}  // namespace rekep::scene
