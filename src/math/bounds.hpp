// Normalisation of optimiser variables to and from their bounds (the reference's normalize_vars /
// unnormalize_vars): u = 2 (v − lo) / (hi − lo) − 1 maps [lo, hi] onto [−1, 1]; the paper's [0, 1] is `unit`.
#pragma once

#include <Eigen/Core>

namespace rekep::math {

// The reference's workspace (its config.yaml main.bounds_min / bounds_max), m, world frame: the default of every
// part that needs one (the loop's settings, the solvers' problems) until a task gives its own.
inline const Eigen::Vector3d kReferenceBoundsMin{-0.45, -0.75, 0.698};
inline const Eigen::Vector3d kReferenceBoundsMax{0.10, 0.60, 1.2};

enum class NormalRange { symmetric /* [−1, 1], the reference */, unit /* [0, 1], the paper */ };

struct Bounds {
  Eigen::VectorXd lower;  // per variable, lower[i] < upper[i]
  Eigen::VectorXd upper;

  Eigen::Index size() const { return lower.size(); }
  // Throws std::invalid_argument naming the first index with lower ≥ upper, a non-finite bound or a size mismatch.
  void validate() const;
  Eigen::VectorXd clip(const Eigen::VectorXd& v) const { return v.cwiseMax(lower).cwiseMin(upper); }
};

Eigen::VectorXd normalize(const Eigen::VectorXd& v, const Bounds& b, NormalRange r = NormalRange::symmetric);
Eigen::VectorXd unnormalize(const Eigen::VectorXd& u, const Bounds& b, NormalRange r = NormalRange::symmetric);
// d v / d u per variable (the chain-rule factor for gradients): (hi − lo) / 2 for symmetric, (hi − lo) for unit.
Eigen::VectorXd unnormalize_scale(const Bounds& b, NormalRange r = NormalRange::symmetric);

}  // namespace rekep::math
