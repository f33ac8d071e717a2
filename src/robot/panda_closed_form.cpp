#include "robot/panda_closed_form.hpp"

#include <algorithm>
#include <cmath>

namespace rekep::robot {

namespace {

using math::Mat3;
using math::Vec3;

// Franka's modified-DH chain (m): link i's frame is its parent's moved by the fixed transform F_i, then turned
// by q_i about z. F_1 = Trans(0, 0, d1), F_2 = RotX(−π/2), F_3 = RotX(π/2) Trans(0, 0, d3) (origin (0, −d3, 0)),
// F_4 = RotX(π/2) at (a4, 0, 0), F_5 = RotX(−π/2) at (−a4, d5, 0), F_6 = RotX(π/2), F_7 = RotX(π/2) at (a7, 0, 0).
constexpr double d1 = 0.333, d3 = 0.316, a4 = 0.0825, d5 = 0.384, a7 = 0.088;
constexpr int kFixedRotX[7] = {0, -1, 1, 1, -1, 1, 1};  // F_i's rotation about x, in quarter turns
const Vec3 kFixedOrigin[7] = {{0, 0, d1}, {0, 0, 0}, {0, -d3, 0}, {a4, 0, 0}, {-a4, d5, 0}, {0, 0, 0}, {a7, 0, 0}};

Mat3 rot_z(double q) {
  const double c = std::cos(q), s = std::sin(q);
  Mat3 R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}

Mat3 rot_x_quarter(int quarters) {  // RotX(quarters · π/2) for quarters ∈ {−1, 0, 1}
  Mat3 R = Mat3::Identity();
  if (quarters != 0) R << 1, 0, 0, 0, 0, -quarters, 0, quarters, 0;
  return R;
}

// Link 7's DH frame in the arm's base frame at joints q.
void dh_frame7(const Joints& q, Mat3& R, Vec3& p) {
  R.setIdentity();
  p.setZero();
  for (int i = 0; i < kArmDof; ++i) {
    p += R * kFixedOrigin[i];
    R = R * rot_x_quarter(kFixedRotX[i]) * rot_z(q[i]);
  }
}

double wrap(double a) { return std::remainder(a, 2 * M_PI); }  // into [−π, π]

bool within(double q, double lo, double hi) { return q >= lo && q <= hi; }

// The range [min, max] of cos(q + shift) over q ∈ [lo, hi]: the ends, and ±1 where a multiple of π lies inside.
void cos_range(double lo, double hi, double shift, double& min, double& max) {
  const double a = lo + shift, b = hi + shift;
  min = std::min(std::cos(a), std::cos(b));
  max = std::max(std::cos(a), std::cos(b));
  if (std::floor(b / (2 * M_PI)) * 2 * M_PI >= a) max = 1.0;                   // some 2πk in [a, b]
  if (std::floor((b - M_PI) / (2 * M_PI)) * 2 * M_PI + M_PI >= a) min = -1.0;  // some π + 2πk in [a, b]
}

// The elbow triangle: in link 4's frame the shoulder O2 = Rz(−q4) P and the wrist O6 = W, so
// |O2 − O6|² = |P|² + |W|² − 2 (A cos q4 + B sin q4).
constexpr double kPx = -a4, kPy = -d3, kWx = -a4, kWy = d5;
constexpr double kA = kPx * kWx + kPy * kWy, kB = kPy * kWx - kPx * kWy;
constexpr double kElbowSum = kPx * kPx + kPy * kPy + kWx * kWx + kWy * kWy;
const double kElbowRho = std::hypot(kA, kB), kElbowPhi = std::atan2(kB, kA);  // A cos q4 + B sin q4 = ρ cos(q4 − φ)

}  // namespace

PandaClosedForm::PandaClosedForm(const PandaModel& arm) : arm_(arm) {
  // The EE site in link 7's frame, read off at the reset posture, then checked at other joints: the closed form
  // is only this arm's if the compiled chain is the DH one.
  const math::Pose& base = arm.placement().base;
  auto frame7_world = [&](const Joints& q, Mat3& R, Vec3& p) {
    dh_frame7(q, R, p);
    p = base * p;
    R = base.rotation() * R;
  };
  Mat3 R7;
  Vec3 p7;
  const Joints q0 = arm.reset_posture();
  frame7_world(q0, R7, p7);
  const math::Pose ee0 = arm.ee_pose(q0);
  ee_in_7_R_ = R7.transpose() * ee0.rotation();
  ee_in_7_p_ = R7.transpose() * (ee0.position - p7);
  // In link 7's frame O6 − EE = −(e + a7 u(q7)) for e = the EE's position there and u(q7) = (cos q7, −sin q7, 0):
  // |·|² ≤ |e|² + a7² + 2 a7 |(e_x, e_y)| at any q7.
  const Vec3& e = ee_in_7_p_;
  wrist_lever_ = std::sqrt(e.squaredNorm() + a7 * a7 + 2 * a7 * std::hypot(e.x(), e.y()));
  applicable_ = true;
  const Joints probes[3] = {(Joints() << 0.3, -0.5, 0.7, -1.9, -0.4, 1.2, 2.0).finished(),
                            (Joints() << -1.5, 1.0, -2.0, -0.5, 2.2, 3.0, -1.0).finished(),
                            (Joints() << 2.5, -1.6, 1.1, -2.9, 0.9, 0.3, 0.1).finished()};
  for (const Joints& q : probes) {
    frame7_world(q, R7, p7);
    const math::Pose ee = arm.ee_pose(q);
    const double dp = (R7 * ee_in_7_p_ + p7 - ee.position).norm();
    const double dr = (R7 * ee_in_7_R_ - ee.rotation()).cwiseAbs().maxCoeff();
    if (!(dp < 1e-9 && dr < 1e-9)) applicable_ = false;
  }
}

int PandaClosedForm::solve(const math::Pose& target, double q7, Joints* out) const {
  const Joints& lo = arm_.lower();
  const Joints& hi = arm_.upper();
  if (!applicable_ || !within(q7, lo[6], hi[6]) || !target.position.allFinite() ||
      !target.orientation.coeffs().allFinite() || target.orientation.norm() < 1e-9)
    return 0;
  const math::Pose goal{target.position, target.orientation.normalized()};
  // Link 7's frame in the base frame, then link 6's: T_06 = T_07 (F_7 Rz(q7))⁻¹.
  const math::Pose& base = arm_.placement().base;
  const Mat3 Rb = base.rotation().transpose();
  const Mat3 R7 = Rb * goal.rotation() * ee_in_7_R_.transpose();
  const Vec3 p7 = Rb * (goal.position - base.position) - R7 * ee_in_7_p_;
  const Mat3 R6 = R7 * rot_z(-q7) * rot_x_quarter(-1);
  const Vec3 p6 = p7 - R6 * Vec3(a7, 0, 0);
  // The shoulder O2 (joints 1 and 2 meet there) and the wrist O6 both lie in the plane of joint 4's axis: in
  // link 4's frame O2 = Rz(−q4) P and O6 = W, so |O2 − O6|² = |P|² + |W|² − 2 (A cos q4 + B sin q4).
  const Vec3 d = Vec3(0, 0, d1) - p6;
  const double Px = kPx, Py = kPy, Wx = kWx, Wy = kWy;
  const double K = 0.5 * (kElbowSum - d.squaredNorm());
  if (std::fabs(K) > kElbowRho) return 0;  // shoulder and wrist too far apart (or too close) for the elbow
  const double phi = kElbowPhi, spread = std::acos(K / kElbowRho);
  const Vec3 v = R6.transpose() * d;  // O2 − O6 in link 6's frame
  int n = 0;
  for (double q4 : {wrap(phi + spread), wrap(phi - spread)}) {
    if (!within(q4, lo[3], hi[3])) continue;
    const double c4 = std::cos(q4), s4 = std::sin(q4);
    const double ux = c4 * Px + s4 * Py - Wx, uy = -s4 * Px + c4 * Py - Wy;  // O2 − O6 in link 4's frame (z = 0)
    // In link 6's frame O2 − O6 = Rz(−q6) (cos q5 · ux, uy, sin q5 · ux): q5 from its z, q6 from the turn of xy.
    if (std::fabs(ux) < 1e-12 || std::fabs(v.z() / ux) > 1.0) continue;
    const double s5 = v.z() / ux;
    for (double q5 : {wrap(std::asin(s5)), wrap(M_PI - std::asin(s5))}) {
      if (!within(q5, lo[4], hi[4])) continue;
      const double q6w = wrap(std::atan2(uy, std::cos(q5) * ux) - std::atan2(v.y(), v.x()));
      for (double q6 : {q6w - 2 * M_PI, q6w, q6w + 2 * M_PI}) {
        if (!within(q6, lo[5], hi[5])) continue;
        // What is left is link 3's rotation, Rz(q1) RotX(−π/2) Rz(q2) RotX(π/2) Rz(q3) = Rz(q1) Ry(q2) Rz(q3).
        const Mat3 R36 = rot_x_quarter(1) * rot_z(q4) * rot_x_quarter(-1) * rot_z(q5) * rot_x_quarter(1) * rot_z(q6);
        const Mat3 M = R6 * R36.transpose();
        const double c2 = std::clamp(M(2, 2), -1.0, 1.0);
        for (double q2 : {std::acos(c2), -std::acos(c2)}) {
          const double s2 = std::sin(q2);
          if (!within(q2, lo[1], hi[1]) || std::fabs(s2) < 1e-12) continue;
          const double q1 = std::atan2(M(1, 2) / s2, M(0, 2) / s2), q3 = std::atan2(M(2, 1) / s2, -M(2, 0) / s2);
          if (!within(q1, lo[0], hi[0]) || !within(q3, lo[2], hi[2])) continue;
          if (n < kMaxSolutions) out[n++] << q1, q2, q3, q4, q5, q6, q7;
        }
      }
    }
  }
  return n;
}

bool PandaClosedForm::elbow_can_reach(const math::Pose& target, double position_slack, double rotation_slack) const {
  if (!applicable_) return true;
  if (!target.position.allFinite() || !target.orientation.coeffs().allFinite() || target.orientation.norm() < 1e-9)
    return false;
  const Joints& lo = arm_.lower();
  const Joints& hi = arm_.upper();
  // As solve(): link 7's frame in the base frame, and the wrist O6(q7) = p7 − a7 R7 (cos q7, −sin q7, 0), a
  // circle of radius a7 about p7. With c = O2 − p7, |O2 − O6|² = |c|² + a7² + 2 a7 ρ cos(q7 + φ) for
  // ρ cos φ = c · R7 x, ρ sin φ = c · R7 y.
  const math::Pose& base = arm_.placement().base;
  const Mat3 Rb = base.rotation().transpose();
  const Mat3 R7 = Rb * target.orientation.normalized().toRotationMatrix() * ee_in_7_R_.transpose();
  const Vec3 c = Vec3(0, 0, d1) - (Rb * (target.position - base.position) - R7 * ee_in_7_p_);
  const double alpha = c.dot(R7.col(0)), beta = c.dot(R7.col(1));
  double cmin, cmax;
  cos_range(lo[6], hi[6], std::atan2(beta, alpha), cmin, cmax);
  const double base2 = c.squaredNorm() + a7 * a7, rho7 = 2 * a7 * std::hypot(alpha, beta);
  const double wrist_min = std::sqrt(std::max(0.0, base2 + rho7 * cmin)), wrist_max = std::sqrt(base2 + rho7 * cmax);
  // The elbow spans |O2 − O6|² = Σ − 2 ρ4 cos(q4 − φ4) over joint 4's range.
  double emin, emax;
  cos_range(lo[3], hi[3], -kElbowPhi, emin, emax);
  const double elbow_min = std::sqrt(std::max(0.0, kElbowSum - 2 * kElbowRho * emax));
  const double elbow_max = std::sqrt(kElbowSum - 2 * kElbowRho * emin);
  // A pose within the slack of the target moves the wrist by at most position_slack + rotation_slack · |O6 − EE|
  // (a turn by θ moves a point at lever l by 2 l sin(θ/2) ≤ θ l), |O6 − EE| ≤ wrist_lever_.
  constexpr double kRounding = 1e-9;  // m
  const double slack = position_slack + rotation_slack * wrist_lever_ + kRounding;
  return wrist_min - slack <= elbow_max && wrist_max + slack >= elbow_min;
}

}  // namespace rekep::robot
