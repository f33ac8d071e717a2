// The numerical steps of keypoint proposal (A.5), each testable on its own.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "perception/features.hpp"

namespace rekep::perception {

using RowsF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowsD = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Principal components of the upsampled features of `pixels` (index v · image_width + u) without materialising
// them (X = W·F: pixel features N × dim = bilinear taps W times the G touched grid cells F; centred first when
// `center`): exactly in cell space when G ≤ 160 < dim (a patch backbone), else subspace iteration on XᵀX through
// the grid, then Rayleigh–Ritz (exact in one step when dim ≤ 32). Returns N × `components` projections X·V (not
// normalised), V the leading right singular vectors (`center`: of the centred X; projections are of the
// centred X too). Sign of each component arbitrary. Deterministic for a seed.
RowsD pca_project(const FeatureMap& features, const std::vector<int>& pixels, int components, bool center,
                  unsigned seed, int max_iterations = 200);

// Spherical k-means (cosine similarity): rows of `points` are L2-normalised, centres are normalised means,
// k-means++ seeding (seeded), Lloyd iterations until no assignment changes. Written by hand: OpenCV's kmeans is
// Euclidean only. Returns the label of each row; `centres` gets k × d unit rows.
std::vector<int> cosine_kmeans(const RowsD& points, int k, int max_iterations, unsigned seed, RowsD& centres);

// Mean Shift with a flat kernel of radius `bandwidth` and bin seeding, as sklearn.cluster.MeanShift(bandwidth,
// bin_seeding=True): seeds on a `bandwidth` grid, each shifted to the mean of the points within the bandwidth
// until it moves < 1e-3·bandwidth (≤ 300 shifts), modes closer than the bandwidth merged keeping the one with more
// points. Written by hand: no Debian C++ library has Mean Shift for points. Returns the modes, most populated
// first.
std::vector<Eigen::Vector3d> mean_shift(const std::vector<Eigen::Vector3d>& points, double bandwidth);

}  // namespace rekep::perception
