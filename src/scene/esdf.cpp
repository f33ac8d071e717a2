#include "scene/esdf.hpp"

#if REKEP_ESDF_AVX2
#include <immintrin.h>
#endif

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
  if (spec_.shape.minCoeff() < 1) throw std::invalid_argument("Esdf: grid shape must be at least 1 on every axis");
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
#if REKEP_ESDF_AVX2
  // The kernel indexes samples with 32-bit lanes.
  avx2_available_ =
      full_ && __builtin_cpu_supports("avx2") && spec_.size() + lattice_.stride_x + lattice_.stride_y < (1L << 31);
#endif
  avx2_ = avx2_available_;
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

void Esdf::use_avx2(bool on) { avx2_ = on && avx2_available_; }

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

#if REKEP_ESDF_AVX2
namespace rekep::scene {
namespace {

// a + s·(b − a), a multiply and an add (the scalar interpolation's step).
__attribute__((target("avx2"), always_inline)) inline __m256d lerp(__m256d a, __m256d b, __m256d s) {
  return _mm256_add_pd(a, _mm256_mul_pd(s, _mm256_sub_pd(b, a)));
}

// base[index] in each lane. The masked form with a defined source: GCC 12 flags the plain one's undefined
// source as maybe-uninitialized.
__attribute__((target("avx2"), always_inline)) inline __m256d gather(const double* base, __m128i index) {
  return _mm256_mask_i32gather_pd(_mm256_setzero_pd(), base, index, _mm256_castsi256_pd(_mm256_set1_epi64x(-1)), 8);
}

// Each lane's two z-neighbouring samples values[lane[l] + offset] and the next one, one 16-byte load a lane,
// transposed into a vector of the first samples and one of the second (cheaper than two gathers).
__attribute__((target("avx2"), always_inline)) inline void pairs(const double* values, const int lane[4], long offset,
                                                                 __m256d& first, __m256d& second) {
  const __m128d p0 = _mm_loadu_pd(values + lane[0] + offset), p1 = _mm_loadu_pd(values + lane[1] + offset),
                p2 = _mm_loadu_pd(values + lane[2] + offset), p3 = _mm_loadu_pd(values + lane[3] + offset);
  const __m256d l02 = _mm256_insertf128_pd(_mm256_castpd128_pd256(p0), p2, 1),
                l13 = _mm256_insertf128_pd(_mm256_castpd128_pd256(p1), p3, 1);
  first = _mm256_unpacklo_pd(l02, l13);
  second = _mm256_unpackhi_pd(l02, l13);
}

}  // namespace

// sum_above on a full grid, four points at a time (an AVX2 gather for the block table; the eight samples as four
// z-neighbouring pairs a lane, 16-byte loads transposed: 15–17 % faster path solves than eight gathers). Every
// lane does the scalar path's arithmetic in its order — the transform as Eigen's R·q + t (rows x and y
// ((p0 + p1) + p2) + t, row z (p0 + (p1 + p2)) + t), the trilinear steps one multiply and one add each (this
// function's target has no FMA, so nothing is contracted) — and the lanes' terms are added to the sums one after
// the other with the scalar path's own expressions, so the results are its to the bit (test
// Esdf.SumAboveIsThePerPointLoopToTheBit runs both). Written by hand: the compilers do not vectorise a loop with
// gathers and per-lane branches.
__attribute__((target("avx2"))) void Esdf::sum_above_avx2(const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                                          const double* points, long n, double level,
                                                          bool with_gradient, Sums& s) const {
  const Lattice& g = lattice_;
  const double* values = values_.data();
  const double* blocks = block_max_.data();
  const __m256d zero = _mm256_setzero_pd(), lvl = _mm256_set1_pd(level), outside_d = _mm256_set1_pd(outside_ - level);
  __m256d r[3][3], tv[3], origin[3], inv[3], top[3];
  __m128i cell_top[3];
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) r[a][b] = _mm256_set1_pd(R(a, b));
    tv[a] = _mm256_set1_pd(t[a]);
    origin[a] = _mm256_set1_pd(g.origin[a]);
    inv[a] = _mm256_set1_pd(g.inv_spacing[a]);
    top[a] = _mm256_set1_pd(double(g.shape[a] - 1));
    cell_top[a] = _mm_set1_epi32(g.shape[a] - 2);
  }
  const __m128i blocks_y = _mm_set1_epi32(int(g.blocks_y)), blocks_z = _mm_set1_epi32(int(g.blocks_z)),
                stride_y = _mm_set1_epi32(int(g.stride_y)), stride_x = _mm_set1_epi32(int(g.stride_x));
  const long nz = g.stride_y, nyz = g.stride_x;
  Sums acc = s;
  long i = 0;
  for (; i + 4 <= n; i += 4) {
    const double* p = points + 3 * i;
    const __m256d qx = _mm256_set_pd(p[9], p[6], p[3], p[0]), qy = _mm256_set_pd(p[10], p[7], p[4], p[1]),
                  qz = _mm256_set_pd(p[11], p[8], p[5], p[2]);
    __m256d w[3];
    for (int a = 0; a < 2; ++a)
      w[a] = _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(r[a][0], qx), _mm256_mul_pd(r[a][1], qy)),
                                         _mm256_mul_pd(r[a][2], qz)),
                           tv[a]);
    w[2] = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(r[2][0], qx),
                                       _mm256_add_pd(_mm256_mul_pd(r[2][1], qy), _mm256_mul_pd(r[2][2], qz))),
                         tv[2]);
    __m256d inside = _mm256_castsi256_pd(_mm256_set1_epi64x(-1)), u[3];
    for (int a = 0; a < 3; ++a) {
      u[a] = _mm256_mul_pd(_mm256_sub_pd(w[a], origin[a]), inv[a]);
      inside = _mm256_and_pd(
          inside, _mm256_and_pd(_mm256_cmp_pd(u[a], zero, _CMP_GE_OQ), _mm256_cmp_pd(u[a], top[a], _CMP_LE_OQ)));
    }
    __m128i c[3];
    __m256d f[3];
    for (int a = 0; a < 3; ++a) {  // lanes beyond the grid (or NaN) read cell 0, then take outside_
      const __m256d ua = _mm256_blendv_pd(zero, u[a], inside);
      c[a] = _mm_min_epi32(_mm256_cvttpd_epi32(ua), cell_top[a]);
      f[a] = _mm256_sub_pd(ua, _mm256_cvtepi32_pd(c[a]));
    }
    static_assert(kBlock == 4, "the block index shifts by 2");
    const __m128i block = _mm_add_epi32(
        _mm_mullo_epi32(_mm_add_epi32(_mm_mullo_epi32(_mm_srai_epi32(c[0], 2), blocks_y), _mm_srai_epi32(c[1], 2)),
                        blocks_z),
        _mm_srai_epi32(c[2], 2));
    const __m256d below = _mm256_cmp_pd(gather(blocks, block), lvl, _CMP_LT_OQ);
    const __m256d active = _mm256_andnot_pd(below, inside);
    __m256d d = _mm256_andnot_pd(inside, outside_d);  // beyond the grid: outside_ − level; surely below: 0
    __m256d grad[3] = {zero, zero, zero};             // zero but where interpolated, as the scalar path's
    if (_mm256_movemask_pd(active)) {
      const __m128i b =
          _mm_add_epi32(_mm_add_epi32(_mm_mullo_epi32(c[0], stride_x), _mm_mullo_epi32(c[1], stride_y)), c[2]);
      alignas(16) int lane[4];
      _mm_store_si128(reinterpret_cast<__m128i*>(lane), b);
      __m256d v000, v001, v010, v011, v100, v101, v110, v111;
      pairs(values, lane, 0, v000, v001);
      pairs(values, lane, nz, v010, v011);
      pairs(values, lane, nyz, v100, v101);
      pairs(values, lane, nyz + nz, v110, v111);
      const __m256d v00 = lerp(v000, v001, f[2]), v01 = lerp(v010, v011, f[2]), v10 = lerp(v100, v101, f[2]),
                    v11 = lerp(v110, v111, f[2]);
      const __m256d v0 = lerp(v00, v01, f[1]), v1 = lerp(v10, v11, f[1]);
      d = _mm256_blendv_pd(d, _mm256_sub_pd(lerp(v0, v1, f[0]), lvl), active);
      if (with_gradient) {  // Esdf::interpolate's gradient
        const __m256d dz0 = lerp(_mm256_sub_pd(v001, v000), _mm256_sub_pd(v011, v010), f[1]),
                      dz1 = lerp(_mm256_sub_pd(v101, v100), _mm256_sub_pd(v111, v110), f[1]);
        grad[0] = _mm256_and_pd(active, _mm256_mul_pd(_mm256_sub_pd(v1, v0), inv[0]));
        grad[1] =
            _mm256_and_pd(active, _mm256_mul_pd(lerp(_mm256_sub_pd(v01, v00), _mm256_sub_pd(v11, v10), f[0]), inv[1]));
        grad[2] = _mm256_and_pd(active, _mm256_mul_pd(lerp(dz0, dz1, f[0]), inv[2]));
      }
    }
    alignas(32) double terms[4];
    if (!with_gradient) {
      // max(0, d), NaN → 0: the terms add_term leaves out add exactly 0 here, without its branches.
      _mm256_store_pd(terms, _mm256_and_pd(d, _mm256_cmp_pd(d, zero, _CMP_GT_OQ)));
      acc.sum = (((acc.sum + terms[0]) + terms[1]) + terms[2]) + terms[3];
      continue;
    }
    alignas(32) double gx[4], gy[4], gz[4];
    _mm256_store_pd(terms, d);
    _mm256_store_pd(gx, grad[0]);
    _mm256_store_pd(gy, grad[1]);
    _mm256_store_pd(gz, grad[2]);
    for (int k = 0; k < 4; ++k)
      add_term<true>(acc, terms[k], Eigen::Map<const Eigen::Vector3d>(p + 3 * k), Eigen::Vector3d(gx[k], gy[k], gz[k]),
                     R);
  }
  // The last n mod 4 points by the scalar loop, continuing the sums.
  if (with_gradient)
    sum_above<true, true>(R, t, points + 3 * i, n - i, level, acc);
  else
    sum_above<true, false>(R, t, points + 3 * i, n - i, level, acc);
  s = acc;
}

}  // namespace rekep::scene
#endif
