// The box the solvers search an end-effector pose in, and its normalisation (the reference's normalize_vars /
// unnormalize_vars on a pose6): position within the workspace bounds, Euler "xyz" angles within [−π, π], each
// mapped onto [−1, 1]. Fixed size for the objectives' inner loops; math::Bounds is the general form.
#pragma once

#include <Eigen/Core>

#include "math/pose.hpp"

namespace rekep::solve {

using Vec6 = Eigen::Matrix<double, 6, 1>;

struct PoseBox {
  Vec6 lo;     // lower corner: m (x, y, z), rad (Euler x, y, z)
  Vec6 scale;  // (upper − lower) / 2: d(value) / d(u) per variable

  PoseBox(const Eigen::Vector3d& bounds_min, const Eigen::Vector3d& bounds_max);
  // The pose6 (position, Euler "xyz") at normalised variables u[0..5].
  Vec6 value(const double* u) const {
    const Eigen::Map<const Vec6> m(u);
    return lo + (m.array() + 1.0).matrix().cwiseProduct(scale);
  }
  math::Pose pose(const double* u) const;
  // A pose's normalised variables, clipped to [−1, 1].
  Vec6 normalise(const math::Pose& p) const;
};

// A cost that is not finite (a NaN pose) reported as this instead: large enough to lose every comparison, finite so
// the optimisers' arithmetic on it stays defined.
constexpr double kNonFiniteCost = 1e30;

}  // namespace rekep::solve
