// The executed path of the reference (_process_path, spline_interpolate_poses): a cubic position spline and a
// rotation spline through the control poses, sampled uniformly in the spline parameter.
//   positions: scipy splprep(s = 0, k = min(3, n − 1)), chord-length parameters u ∈ [0, 1], FITPACK's knots
//              for interpolation (interior knots at u[2 … n−3]); built on Eigen's unsupported Splines module.
//   rotations: scipy RotationSpline at the same u (cubic rotation vectors with continuous angular rate and
//              acceleration, Smooth Attitude Interpolation); written here, no Debian library has it.
#pragma once

#include <vector>

#include "math/pose.hpp"

namespace rekep::math {

// Positions within `min_separation` (m) of the previous kept one are dropped (first and last always kept);
// then both splines are fitted and sampled at `num_steps` ≥ 2 uniform parameters in [0, 1]. One pose returns
// `num_steps` copies. Throws std::invalid_argument on an empty list, num_steps < 2 or a non-finite pose.
std::vector<Pose> spline_interpolate_poses(const std::vector<Pose>& control, int num_steps,
                                           double min_separation = 1e-3);

// The dense executed path of the reference: num_steps = linear_interpolation_steps(first, last, pos_step,
// rot_step) (m, rad), then spline_interpolate_poses.
std::vector<Pose> spline_path(const std::vector<Pose>& control, double pos_step, double rot_step);

// scipy.spatial.transform.RotationSpline through rotations at strictly increasing times (≥ 2 of each).
class RotationSpline {
 public:
  RotationSpline(std::vector<double> times, std::vector<Quat> rotations);  // throws std::invalid_argument
  Quat operator()(double t) const;  // clamped to the first/last segment beyond the ends, as scipy

 private:
  std::vector<double> times_;
  std::vector<Quat> rotations_;
  std::vector<Eigen::Matrix<double, 3, 3>> coeff_;  // per segment: columns = τ³, τ², τ¹ coefficients
};

}  // namespace rekep::math
