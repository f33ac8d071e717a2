#include "math/spline.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/Splines>

namespace rekep::math {

namespace {

Mat3 skew(const Vec3& w) {
  Mat3 m;
  m << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return m;
}

Vec3 rotvec(const Quat& q) {
  const Eigen::AngleAxisd aa(q);
  return aa.angle() * aa.axis();
}

Quat from_rotvec(const Vec3& v) {
  const double t = v.norm();
  if (t < 1e-300) return Quat::Identity();
  return Quat(Eigen::AngleAxisd(t, v / t));
}

// ω → d(rotvec)/dt (scipy _angular_rate_to_rotvec_dot_matrix) and its inverse (_rotvec_dot_to_angular_rate_matrix).
Mat3 rate_to_rotvec_dot(const Vec3& r) {
  const double n = r.norm();
  const double k = n > 1e-4 ? (1 - 0.5 * n / std::tan(0.5 * n)) / (n * n) : 1.0 / 12 + n * n / 720;
  const Mat3 S = skew(r);
  return Mat3::Identity() + 0.5 * S + k * S * S;
}

Mat3 rotvec_dot_to_rate(const Vec3& r) {
  const double n = r.norm();
  const double k1 = n > 1e-4 ? (1 - std::cos(n)) / (n * n) : 0.5 - n * n / 24;
  const double k2 = n > 1e-4 ? (n - std::sin(n)) / (n * n * n) : 1.0 / 6 - n * n / 120;
  const Mat3 S = skew(r);
  return Mat3::Identity() - k1 * S + k2 * S * S;
}

// scipy _angular_acceleration_nonlinear_term.
Vec3 acceleration_nonlinear(const Vec3& r, const Vec3& rd) {
  const double n = r.norm();
  const double dp = r.dot(rd);
  const Vec3 cp = r.cross(rd), ccp = r.cross(cp), dccp = rd.cross(cp);
  double k1, k2, k3;
  if (n > 1e-4) {
    k1 = (-n * std::sin(n) - 2 * (std::cos(n) - 1)) / std::pow(n, 4);
    k2 = (-2 * n + 3 * std::sin(n) - n * std::cos(n)) / std::pow(n, 5);
    k3 = (n - std::sin(n)) / std::pow(n, 3);
  } else {
    k1 = 1.0 / 12 - n * n / 180;
    k2 = -1.0 / 60 + n * n / 12604;
    k3 = 1.0 / 6 - n * n / 120;
  }
  return dp * (k1 * cp + k2 * ccp) + k3 * dccp;
}

}  // namespace

RotationSpline::RotationSpline(std::vector<double> times, std::vector<Quat> rotations)
    : times_(std::move(times)), rotations_(std::move(rotations)) {
  const int n = int(times_.size());
  if (n < 2 || int(rotations_.size()) != n)
    throw std::invalid_argument("RotationSpline: need ≥ 2 times and as many rotations, got " + std::to_string(n) +
                                " times and " + std::to_string(rotations_.size()) + " rotations");
  const int m = n - 1;  // segments
  std::vector<double> dt(m);
  std::vector<Vec3> rv(m), rate(m);
  for (int i = 0; i < m; ++i) {
    dt[i] = times_[i + 1] - times_[i];
    if (!(dt[i] > 0))
      throw std::invalid_argument("RotationSpline: times must increase strictly (index " + std::to_string(i + 1) + ")");
    rv[i] = rotvec(rotations_[i].conjugate() * rotations_[i + 1]);
    rate[i] = rv[i] / dt[i];
  }
  std::vector<Vec3> rv_dot = rate;
  if (n > 2) {
    // _solve_for_angular_rates: unknown rates at the interior knots 1 … n−2; rate[0] and the end rate fixed.
    // `rate[i]` for i < m−1 holds the rate at knot i+1 during the iteration, rate[m−1] the end rate.
    const Vec3 first = rate[0];
    std::vector<Mat3> A(m), Ainv(m);
    for (int i = 0; i < m; ++i) {
      A[i] = rate_to_rotvec_dot(rv[i]);
      Ainv[i] = rotvec_dot_to_rate(rv[i]);
    }
    const int k = m - 1;  // interior knots
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(3 * k, 3 * k);
    for (int i = 0; i < k; ++i) {
      M.block<3, 3>(3 * i, 3 * i) = 4 * (1 / dt[i] + 1 / dt[i + 1]) * Mat3::Identity();
      if (i + 1 < k) {
        M.block<3, 3>(3 * (i + 1), 3 * i) = 2 * Ainv[i + 1] / dt[i + 1];
        M.block<3, 3>(3 * i, 3 * (i + 1)) = 2 * A[i + 1] / dt[i + 1];
      }
    }
    std::vector<Vec3> b0(k);
    for (int i = 0; i < k; ++i) b0[i] = 6 * (rv[i] / (dt[i] * dt[i]) + rv[i + 1] / (dt[i + 1] * dt[i + 1]));
    b0[0] -= 2 / dt[0] * (Ainv[0] * first);
    b0[k - 1] -= 2 / dt[m - 1] * (A[m - 1] * rate[m - 1]);
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(M);
    Eigen::VectorXd b(3 * k);
    for (int iter = 0; iter < 10; ++iter) {
      for (int i = 0; i < k; ++i) b.segment<3>(3 * i) = b0[i] - acceleration_nonlinear(rv[i], A[i] * rate[i]);
      const Eigen::VectorXd x = lu.solve(b);
      bool done = true;
      for (int i = 0; i < k; ++i) {
        const Vec3 nw = x.segment<3>(3 * i);
        if (((nw - rate[i]).cwiseAbs().array() >= 1e-9 * (1 + nw.cwiseAbs().array())).any()) done = false;
        rate[i] = nw;
      }
      if (done) break;
    }
    for (int i = 0; i < m; ++i) rv_dot[i] = A[i] * rate[i];
    for (int i = m - 1; i > 0; --i) rate[i] = rate[i - 1];  // rates at segment starts
    rate[0] = first;
  }
  coeff_.resize(m);
  for (int i = 0; i < m; ++i) {
    const double h = dt[i];
    coeff_[i].col(0) = (-2 * rv[i] + h * rate[i] + h * rv_dot[i]) / (h * h * h);
    coeff_[i].col(1) = (3 * rv[i] - 2 * h * rate[i] - h * rv_dot[i]) / (h * h);
    coeff_[i].col(2) = rate[i];
  }
}

Quat RotationSpline::operator()(double t) const {
  int i = int(std::upper_bound(times_.begin(), times_.end(), t) - times_.begin()) - 1;
  i = std::clamp(i, 0, int(coeff_.size()) - 1);
  const double tau = t - times_[i];
  const Vec3 r = ((coeff_[i].col(0) * tau + coeff_[i].col(1)) * tau + coeff_[i].col(2)) * tau;
  return (rotations_[i] * from_rotvec(r)).normalized();
}

std::vector<Pose> spline_interpolate_poses(const std::vector<Pose>& control, int num_steps, double min_separation) {
  if (control.empty()) throw std::invalid_argument("spline_interpolate_poses: no control poses");
  if (num_steps < 2)
    throw std::invalid_argument("spline_interpolate_poses: num_steps must be ≥ 2, got " + std::to_string(num_steps));
  for (std::size_t i = 0; i < control.size(); ++i)
    if (!control[i].position.allFinite() || !control[i].orientation.coeffs().allFinite())
      throw std::invalid_argument("spline_interpolate_poses: control pose " + std::to_string(i) + " is not finite");
  std::vector<Pose> kept{control.front()};
  for (std::size_t i = 1; i + 1 < control.size(); ++i)
    if ((control[i].position - kept.back().position).norm() > min_separation) kept.push_back(control[i]);
  if (control.size() > 1) {
    if (kept.size() > 1 && (control.back().position - kept.back().position).norm() <= min_separation) kept.pop_back();
    kept.push_back(control.back());
  }
  const int n = int(kept.size());
  std::vector<Pose> out(num_steps);
  if (n == 1 || (n == 2 && (kept[1].position - kept[0].position).norm() <= min_separation)) {
    // No chord to parametrise by: positions stay (lerp), rotations slerp.
    for (int s = 0; s < num_steps; ++s) out[s] = interpolate(kept.front(), kept.back(), double(s) / (num_steps - 1));
    return out;
  }
  // Chord-length parameters, as splprep's default u.
  std::vector<double> u(n, 0.0);
  for (int i = 1; i < n; ++i) u[i] = u[i - 1] + (kept[i].position - kept[i - 1].position).norm();
  for (int i = 1; i < n; ++i) u[i] /= u[n - 1];
  const int k = std::min(3, n - 1);
  // FITPACK's knots for s = 0: k+1 copies of each end, interior knots at u[(k+1)/2 … ] (odd k: u[2 … n−3]).
  using Spline3 = Eigen::Spline<double, 3, Eigen::Dynamic>;
  Eigen::RowVectorXd knots(n + k + 1);
  for (int i = 0; i <= k; ++i) {
    knots[i] = 0.0;
    knots[n + i] = 1.0;
  }
  for (int j = 0; j < n - k - 1; ++j) knots[k + 1 + j] = u[j + (k + 1) / 2];
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(n, n), P(n, 3);
  for (int i = 0; i < n; ++i) {
    P.row(i) = kept[i].position.transpose();
    const Eigen::DenseIndex span = Spline3::Span(u[i], k, knots);
    const auto basis = Spline3::BasisFunctions(u[i], k, knots);
    for (int j = 0; j <= k; ++j) N(i, span - k + j) = basis(j);
  }
  const Eigen::MatrixXd C = N.partialPivLu().solve(P);
  const Spline3 position_spline(knots, C.transpose());
  std::vector<Quat> q(n);
  for (int i = 0; i < n; ++i) q[i] = kept[i].orientation;
  const RotationSpline rotation_spline(u, q);
  for (int s = 0; s < num_steps; ++s) {
    const double t = double(s) / (num_steps - 1);
    out[s].position = position_spline(t).matrix();
    out[s].orientation = rotation_spline(t);
  }
  return out;
}

std::vector<Pose> spline_path(const std::vector<Pose>& control, double pos_step, double rot_step) {
  if (control.empty()) throw std::invalid_argument("spline_path: no control poses");
  return spline_interpolate_poses(control,
                                  linear_interpolation_steps(control.front(), control.back(), pos_step, rot_step));
}

}  // namespace rekep::math
