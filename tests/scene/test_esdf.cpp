#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "scene/esdf.hpp"

using rekep::scene::Esdf;
using rekep::scene::GridSpec;

namespace {

GridSpec small_grid(Eigen::Vector3d spacing) {
  GridSpec s;
  s.origin = {-0.1, 0.2, 0.5};
  s.shape = {9, 7, 11};
  s.spacing = spacing;
  s.voxel_size = spacing.x();
  return s;
}

// Brute force signed distance between voxel centres: the definition from_occupancy implements.
double brute(const GridSpec& s, const std::vector<unsigned char>& occ, int i, int j, int k) {
  const bool in = occ[s.index(i, j, k)] != 0;
  double best = 1e300;
  for (int a = 0; a < s.shape.x(); ++a)
    for (int b = 0; b < s.shape.y(); ++b)
      for (int c = 0; c < s.shape.z(); ++c)
        if ((occ[s.index(a, b, c)] != 0) != in) best = std::min(best, (s.point(a, b, c) - s.point(i, j, k)).norm());
  return in ? best : -best;
}

}  // namespace

TEST(Esdf, ExactTransformMatchesBruteForceOnAnisotropicGrid) {
  for (const Eigen::Vector3d& sp : {Eigen::Vector3d(0.01, 0.01, 0.01), Eigen::Vector3d(0.01, 0.013, 0.007)}) {
    const GridSpec s = small_grid(sp);
    std::mt19937 rng(3);
    std::bernoulli_distribution occ_d(0.08);
    std::vector<unsigned char> occ(s.size());
    for (auto& o : occ) o = occ_d(rng);
    const Esdf e = Esdf::from_occupancy(s, occ);
    for (int i = 0; i < s.shape.x(); ++i)
      for (int j = 0; j < s.shape.y(); ++j)
        for (int k = 0; k < s.shape.z(); ++k)
          ASSERT_NEAR(e.values()[s.index(i, j, k)], brute(s, occ, i, j, k), 1e-12) << i << " " << j << " " << k;
  }
}

TEST(Esdf, TrilinearIsExactOnAffineFieldsAndGradientMatchesFiniteDifferences) {
  const GridSpec s = small_grid({0.01, 0.013, 0.007});
  const Eigen::Vector3d g(0.3, -1.2, 0.7);
  const Esdf lin = Esdf::from_function(s, [&](const Eigen::Vector3d& p) { return g.dot(p) + 0.1; });
  const Esdf curved = Esdf::from_function(
      s, [&](const Eigen::Vector3d& p) { return 0.05 - (p - Eigen::Vector3d(0, 0.24, 0.53)).norm(); });
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.02, 0.98);
  const Eigen::Vector3d extent(8 * 0.01, 6 * 0.013, 10 * 0.007);
  for (int n = 0; n < 200; ++n) {
    const Eigen::Vector3d p = s.origin + Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(extent);
    Eigen::Vector3d grad;
    EXPECT_NEAR(lin.value(p, &grad), g.dot(p) + 0.1, 1e-12);
    EXPECT_LT((grad - g).norm(), 1e-9);
    curved.value(p, &grad);
    for (int a = 0; a < 3; ++a) {
      const double h = 1e-7;
      Eigen::Vector3d dp = Eigen::Vector3d::Zero();
      dp[a] = h;
      const double fd = (curved.value(p + dp) - curved.value(p - dp)) / (2 * h);
      EXPECT_NEAR(grad[a], fd, 1e-5);
    }
  }
}

TEST(Esdf, OutsideGridGivesOutsideValueAndZeroGradient) {
  const GridSpec s = small_grid({0.01, 0.01, 0.01});
  const Esdf e(s, std::vector<double>(s.size(), 0.5), -7.0);
  Eigen::Vector3d grad(1, 1, 1);
  EXPECT_EQ(e.value(s.origin - Eigen::Vector3d(0.001, 0, 0), &grad), -7.0);
  EXPECT_EQ(grad.norm(), 0.0);
  EXPECT_EQ(e.value(Eigen::Vector3d(NAN, 0, 0), &grad), -7.0);
  EXPECT_EQ(e.value(s.point(8, 6, 10)), 0.5);  // the far corner belongs to the grid
  EXPECT_EQ(e.value(s.point(0, 0, 0)), 0.5);
}

// value_or_below answers `level` only where the value is below it: every point's collision term max(0, d − level)
// is the same as value()'s to the bit, gradient included, on a smooth field (a ball) and on isolated spikes (a
// sample on a block's face belongs to both blocks), with a NaN sample and a grid whose shape is not a multiple of
// the block; and it does skip the points far from any obstacle.
TEST(Esdf, ValueOrBelowChangesNoCollisionTerm) {
  GridSpec s = small_grid({0.01, 0.013, 0.007});
  s.shape = {14, 9, 23};
  std::mt19937 rng(9);
  std::vector<double> ball(std::size_t(s.size())), spikes(std::size_t(s.size()), -1.0);
  for (int i = 0; i < s.shape.x(); ++i)
    for (int j = 0; j < s.shape.y(); ++j)
      for (int k = 0; k < s.shape.z(); ++k)  // inside positive: a ball near one corner of the grid
        ball[std::size_t(s.index(i, j, k))] = 0.03 - (s.point(i, j, k) - s.point(2, 2, 3)).norm();
  std::bernoulli_distribution spike(0.01);
  for (double& v : spikes) v = spike(rng) ? 0.5 : -1.0;
  for (std::vector<double>* v : {&ball, &spikes}) (*v)[std::size_t(s.index(12, 7, 20))] = std::nan("");
  std::uniform_real_distribution<double> u(-0.05, 1.05);  // some points beyond the grid
  const Eigen::Vector3d extent = (s.shape.cast<double>() - Eigen::Vector3d::Ones()).cwiseProduct(s.spacing);
  for (const std::vector<double>* values : {&ball, &spikes}) {
    const Esdf e(s, *values);
    int skipped = 0, colliding = 0;
    for (double level : {-0.02, -0.05, 0.0}) {
      for (int n = 0; n < 20000; ++n) {
        Eigen::Vector3d p = s.origin + Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(extent);
        if (n % 5 == 0) p.x() = s.origin.x() + 4 * s.spacing.x() * (n % 3);  // on block faces
        Eigen::Vector3d g_full, g_fast;
        const double full = e.value(p, &g_full), fast = e.value_or_below(p, level, &g_fast);
        const double term_full = full > level ? full - level : 0.0, term_fast = fast > level ? fast - level : 0.0;
        ASSERT_EQ(term_full, term_fast) << "at " << p.transpose() << ", level " << level;
        if (term_full > 0) {
          ++colliding;
          ASSERT_EQ(g_full, g_fast);
        }
        if (fast == level && full != level) ++skipped;
      }
    }
    EXPECT_GT(skipped, 10000);  // most points are far from the obstacles
    EXPECT_GT(colliding, 1000);
  }
}

// sum_above, the collision costs' batch over rigidly moved points, is the loop over value_or_below to the bit —
// the sum and both gradient sums — on a full grid and on one with an axis of a single sample (the lookups'
// one-sample cases), with points beyond the grid and a NaN sample.
TEST(Esdf, SumAboveIsThePerPointLoopToTheBit) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const Eigen::Vector3i& shape : {Eigen::Vector3i(14, 9, 23), Eigen::Vector3i(14, 1, 23)}) {
    const bool flat = shape.y() == 1;
    GridSpec s = small_grid({0.01, 0.013, 0.007});
    s.shape = shape;
    std::vector<double> values(std::size_t(s.size()));
    for (int i = 0; i < s.shape.x(); ++i)
      for (int j = 0; j < s.shape.y(); ++j)
        for (int k = 0; k < s.shape.z(); ++k)  // inside positive: a ball near one corner, and some bumps
          values[std::size_t(s.index(i, j, k))] =
              0.03 - (s.point(i, j, k) - s.point(2, 0, 3)).norm() + 0.01 * std::sin(7.0 * i + 3.0 * k);
    values[std::size_t(s.index(12, 0, 20))] = std::nan("");
    Esdf e(s, values);
#if REKEP_ESDF_AVX2
    const bool cpu_avx2 = __builtin_cpu_supports("avx2");
#else
    const bool cpu_avx2 = false;
#endif
    EXPECT_EQ(e.avx2(), !flat && cpu_avx2);
    // The flat grid's lookups against a full grid of two identical y-slabs (whose y interpolation adds exactly 0).
    GridSpec s2 = s;
    s2.shape.y() = 2;
    std::vector<double> doubled(std::size_t(s2.size()));
    for (int i = 0; i < s2.shape.x(); ++i)
      for (int j = 0; j < 2; ++j)
        for (int k = 0; k < s2.shape.z(); ++k)
          doubled[std::size_t(s2.index(i, j, k))] = values[std::size_t(s.index(i, flat ? 0 : j, k))];
    const Esdf twin(s2, doubled);
    int on_plane = 0;
    const Eigen::Vector3d centre =
        s.origin + 0.5 * (s.shape.cast<double>() - Eigen::Vector3d::Ones()).cwiseProduct(s.spacing);
    int above = 0;
    for (int trial = 0; trial < 200; ++trial) {
      // On the flat grid, turns about y and points at y = 0 land exactly on its one plane of samples.
      const Eigen::Vector3d axis = flat ? Eigen::Vector3d::UnitY() : Eigen::Vector3d(u(rng), u(rng), u(rng));
      const Eigen::Matrix3d R = Eigen::AngleAxisd(3.0 * u(rng), axis.normalized()).toRotationMatrix();
      Eigen::Vector3d t = centre + 0.08 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      if (flat) t.y() = s.origin.y();
      // 57–60 points: the AVX2 kernel's four-point groups and each length of its scalar tail.
      Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> q(57 + trial % 4, 3);
      for (Eigen::Index i = 0; i < q.rows(); ++i) q.row(i) = 0.07 * Eigen::RowVector3d(u(rng), u(rng), u(rng));
      if (flat)
        for (Eigen::Index i = 0; i < q.rows(); i += 2) q(i, 1) = 0.0;  // the others fall beyond the grid
      if (flat)
        for (Eigen::Index i = 0; i < q.rows(); i += 2) {
          const Eigen::Vector3d w = R * q.row(i).transpose() + t;
          Eigen::Vector3d g1, g2;
          const double v1 = e.value(w, &g1), v2 = twin.value(w, &g2);
          ASSERT_TRUE(v1 == v2 || (std::isnan(v1) && std::isnan(v2))) << w.transpose();
          if (!std::isnan(v1)) {
            ASSERT_EQ(g1.x(), g2.x());
            ASSERT_EQ(g1.z(), g2.z());
            ASSERT_EQ(g1.y(), 0.0);
          }
          on_plane += v1 != 0.0;  // 0: beyond the grid's x or z range
        }
      // Every point set and, one at a time, its groups of four (few terms, so a last-bit difference in one
      // point's term is not rounded away in the sum).
      std::vector<std::pair<Eigen::Index, Eigen::Index>> sets{{0, q.rows()}};
      for (Eigen::Index i = 0; i + 4 <= q.rows(); i += 4) sets.emplace_back(i, 4);
      for (double level : {-0.10, -0.02})
        for (const auto& [first, count] : sets) {
          double sum = 0.0;
          Eigen::Vector3d gt = Eigen::Vector3d::Zero(), gb = Eigen::Vector3d::Zero(), g;
          for (Eigen::Index i = first; i < first + count; ++i) {
            const Eigen::Vector3d qi = q.row(i).transpose();
            const double d = e.value_or_below(R * qi + t, level, &g) - level;
            if (d > 0.0) {
              sum += d;
              gt += g;
              gb += qi.cross(R.transpose() * g);
              above += count == q.rows();
            }
          }
          const bool avx2 = e.avx2();
          for (bool kernel : {false, true}) {  // the scalar loop, then the AVX2 kernel where the CPU has it
            e.use_avx2(kernel);
            const double* p = q.data() + 3 * first;
            Eigen::Vector3d bt, bb;
            ASSERT_EQ(e.sum_above(R, t, p, count, level, &bt, &bb), sum) << "trial " << trial << " at " << first;
            ASSERT_EQ(e.sum_above(R, t, p, count, level), sum);
            ASSERT_EQ(bt, gt);
            ASSERT_EQ(bb, gb);
          }
          e.use_avx2(avx2);
        }
    }
    EXPECT_GT(above, 2000) << shape.transpose();  // the sums are not all empty
    if (flat) {
      EXPECT_GT(on_plane, 2000);
    }
  }
}

TEST(Esdf, RejectsSizeMismatch) {
  const GridSpec s = small_grid({0.01, 0.01, 0.01});
  EXPECT_THROW(Esdf(s, std::vector<double>(5)), std::invalid_argument);
  EXPECT_THROW(Esdf::from_occupancy(s, std::vector<unsigned char>(5)), std::invalid_argument);
}

TEST(Esdf, CoveringMatchesReferenceShape) {
  // The reference's pen task: bounds [-0.45,-0.75,0.698]..[0.1,0.6,1.2] at 1 cm gives 55 x 135 x 51.
  const GridSpec s = GridSpec::covering({-0.45, -0.75, 0.698}, {0.1, 0.6, 1.2}, 0.01);
  EXPECT_EQ(s.shape, Eigen::Vector3i(55, 135, 51));
}
