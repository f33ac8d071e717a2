// Point-set utilities.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace rekep::math {

using Points3 = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;  // N × 3, metres, one point a row

// Farthest-point sampling: `count` row indices of `points`, starting from row `start`, each next one the point
// farthest (Euclidean) from those already chosen; ties go to the lowest index. count ≥ N returns all rows in
// that order. This is the greedy algorithm Open3D's farthest_point_down_sample uses (reference §2.1).
std::vector<int> farthest_point_sampling(const Points3& points, int count, int start = 0);

}  // namespace rekep::math
