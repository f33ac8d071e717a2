#include "math/bounds.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rekep::math {

void Bounds::validate() const {
  if (lower.size() != upper.size())
    throw std::invalid_argument("bounds: " + std::to_string(lower.size()) + " lower and " +
                                std::to_string(upper.size()) + " upper values; expected the same count");
  for (Eigen::Index i = 0; i < lower.size(); ++i) {
    if (!std::isfinite(lower[i]) || !std::isfinite(upper[i]) || !(lower[i] < upper[i]))
      throw std::invalid_argument("bounds[" + std::to_string(i) + "]: lower " + std::to_string(lower[i]) + ", upper " +
                                  std::to_string(upper[i]) + "; expected finite lower < upper");
  }
}

Eigen::VectorXd normalize(const Eigen::VectorXd& v, const Bounds& b, NormalRange r) {
  const Eigen::ArrayXd t = (v - b.lower).array() / (b.upper - b.lower).array();
  return r == NormalRange::symmetric ? Eigen::VectorXd(2.0 * t - 1.0) : Eigen::VectorXd(t);
}

Eigen::VectorXd unnormalize(const Eigen::VectorXd& u, const Bounds& b, NormalRange r) {
  const Eigen::ArrayXd t = r == NormalRange::symmetric ? Eigen::ArrayXd((u.array() + 1.0) / 2.0) : u.array();
  return (b.lower.array() + t * (b.upper - b.lower).array()).matrix();
}

Eigen::VectorXd unnormalize_scale(const Bounds& b, NormalRange r) {
  const Eigen::VectorXd span = b.upper - b.lower;
  return r == NormalRange::symmetric ? Eigen::VectorXd(span / 2.0) : span;
}

}  // namespace rekep::math
