#include "math/sampling.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

namespace rekep::math {

std::vector<int> farthest_point_sampling(const Points3& points, int count, int start) {
  const int n = static_cast<int>(points.rows());
  if (n == 0 || count <= 0) return {};
  if (start < 0 || start >= n)
    throw std::invalid_argument("farthest_point_sampling: start " + std::to_string(start) + " outside [0, " +
                                std::to_string(n) + ")");
  const int m = std::min(count, n);
  std::vector<int> chosen;
  chosen.reserve(m);
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  int next = start;
  for (int k = 0; k < m; ++k) {
    chosen.push_back(next);
    const Eigen::RowVector3d p = points.row(next);
    int best = -1;
    double best_d = -1.0;
    for (int i = 0; i < n; ++i) {
      dist[i] = std::min(dist[i], (points.row(i) - p).squaredNorm());
      if (dist[i] > best_d) {
        best_d = dist[i];
        best = i;
      }
    }
    next = best;
  }
  return chosen;
}

}  // namespace rekep::math
