// Cloth geometry measured from its nodes (the fold_garment task's success, sim::ConditionKind::cloth_coverage).
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

namespace rekep::sim {

// Area (m²) the cells cover in the plane: the union of the cells, each the quadrilateral of four node positions
// (xy, m; indices into `xy`, in order around the cell) split into the triangles (0, 1, 2) and (0, 2, 3). Found on
// a raster of `pixel` m squares, a square counted when its centre lies in a triangle: within about
// perimeter × pixel of the exact union. Throws std::invalid_argument on an index outside `xy` or pixel <= 0.
double covered_area(const std::vector<Eigen::Vector2d>& xy, const std::vector<std::array<int, 4>>& cells,
                    double pixel = 0.002);

}  // namespace rekep::sim
