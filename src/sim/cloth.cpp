#include "sim/cloth.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rekep::sim {

namespace {

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

}  // namespace

double covered_area(const std::vector<Eigen::Vector2d>& xy, const std::vector<std::array<int, 4>>& cells,
                    double pixel) {
  if (!(pixel > 0)) throw std::invalid_argument("covered_area: pixel must be > 0");
  if (cells.empty()) return 0.0;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = -lo;
  for (const auto& c : cells)
    for (int i : c) {
      if (i < 0 || i >= int(xy.size()))
        throw std::invalid_argument("covered_area: node index " + std::to_string(i) + " outside 0.." +
                                    std::to_string(int(xy.size()) - 1));
      lo = lo.cwiseMin(xy[i]);
      hi = hi.cwiseMax(xy[i]);
    }
  const int nx = int(std::ceil((hi.x() - lo.x()) / pixel)) + 1, ny = int(std::ceil((hi.y() - lo.y()) / pixel)) + 1;
  std::vector<char> covered(std::size_t(nx) * ny, 0);
  const auto fill = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    const double area2 = cross(b - a, c - a);
    if (std::abs(area2) < 1e-15) return;
    const double s = area2 > 0 ? 1 : -1;  // either winding
    const Eigen::Vector2d tlo = a.cwiseMin(b).cwiseMin(c), thi = a.cwiseMax(b).cwiseMax(c);
    const int i0 = std::max(0, int(std::floor((tlo.x() - lo.x()) / pixel))),
              i1 = std::min(nx - 1, int((thi.x() - lo.x()) / pixel));
    const int j0 = std::max(0, int(std::floor((tlo.y() - lo.y()) / pixel))),
              j1 = std::min(ny - 1, int((thi.y() - lo.y()) / pixel));
    for (int i = i0; i <= i1; ++i)
      for (int j = j0; j <= j1; ++j) {
        const Eigen::Vector2d p = lo + Eigen::Vector2d(i + 0.5, j + 0.5) * pixel;
        if (s * cross(b - a, p - a) >= 0 && s * cross(c - b, p - b) >= 0 && s * cross(a - c, p - c) >= 0)
          covered[std::size_t(i) * ny + j] = 1;
      }
  };
  for (const auto& c : cells) {
    fill(xy[c[0]], xy[c[1]], xy[c[2]]);
    fill(xy[c[0]], xy[c[2]], xy[c[3]]);
  }
  return double(std::count(covered.begin(), covered.end(), 1)) * pixel * pixel;
}

}  // namespace rekep::sim
