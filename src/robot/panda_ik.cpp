#include "robot/panda_ik.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>

namespace rekep::robot {

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
constexpr double kAtLimit = 1e-9;  // rad, a joint this close to a limit counts as on it

// Rotation vector of target · current⁻¹ (world frame): the angular error, |w| = rotation distance (rad).
math::Vec3 rotation_error(const math::Quat& target, const math::Quat& current) {
  math::Quat d = target * current.conjugate();
  if (d.w() < 0) d.coeffs() = -d.coeffs();
  const double s = d.vec().norm();
  if (s < 1e-12) return 2.0 * d.vec();
  return (2.0 * std::atan2(s, d.w()) / s) * d.vec();
}

bool finite(const math::Pose& p) { return p.position.allFinite() && p.orientation.coeffs().allFinite(); }

// x = (M + shift·I)⁻¹ b for a symmetric positive semi-definite 6×6 M and shift > 0, by Cholesky. Written out
// because Eigen's LLT runs its dynamic-size unblocked kernel even on fixed 6×6 matrices: ~170 ns a solve against
// ~110 ns here (2-core EPYC VM), in an IK iteration of ~700 ns.
Vec6 shifted_spd_solve(const Mat6& M, double shift, Vec6 b) {
  double L[6][6], inv[6];  // the factor's lower triangle and its diagonal's reciprocals
  for (int j = 0; j < 6; ++j) {
    double d = M(j, j) + shift;
    for (int k = 0; k < j; ++k) d -= L[j][k] * L[j][k];
    inv[j] = 1.0 / std::sqrt(std::max(d, shift));  // a shifted PSD pivot is ≥ shift up to rounding
    for (int i = j + 1; i < 6; ++i) {
      double v = M(i, j);
      for (int k = 0; k < j; ++k) v -= L[i][k] * L[j][k];
      L[i][j] = v * inv[j];
    }
  }
  for (int i = 0; i < 6; ++i) {  // L y = b
    for (int k = 0; k < i; ++k) b[i] -= L[i][k] * b[k];
    b[i] *= inv[i];
  }
  for (int i = 5; i >= 0; --i) {  // Lᵀ x = y
    for (int k = i + 1; k < 6; ++k) b[i] -= L[k][i] * b[k];
    b[i] *= inv[i];
  }
  return b;
}

}  // namespace

PandaIk::PandaIk(std::shared_ptr<const PandaModel> arm, const IkConfig& config)
    : arm_(std::move(arm)), closed_form_(*arm_), config_(config), reset_(arm_->reset_posture()) {
  static std::atomic<std::uint64_t> instances{0};
  id_ = ++instances;
  // Restart starts as Lula draws them: Irwin–Hall of order 2 over the joint ranges, fixed seed.
  std::mt19937 rng(static_cast<std::mt19937::result_type>(config_.sampling_seed));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  restart_seeds_.resize(static_cast<std::size_t>(std::max(0, config_.num_restarts)));
  for (Joints& q : restart_seeds_)
    for (int j = 0; j < kArmDof; ++j)
      q[j] = arm_->lower()[j] + 0.5 * (u(rng) + u(rng)) * (arm_->upper()[j] - arm_->lower()[j]);
}

PandaIk::~PandaIk() = default;

math::Pose PandaIk::forward(const Eigen::VectorXd& q) const { return arm_->ee_pose(Joints(q)); }

Joints PandaIk::seed_joints(const Eigen::VectorXd& seed) const {
  const bool seed_ok = seed.size() == kArmDof && seed.allFinite();
  return (seed_ok ? Joints(seed) : arm_->reset_posture()).cwiseMax(arm_->lower()).cwiseMin(arm_->upper());
}

IkResult PandaIk::solve(const math::Pose& target, const Eigen::VectorXd& seed) const {
  return run_descents(target, seed, false);
}

IkResult PandaIk::run_descents(const math::Pose& target, const Eigen::VectorXd& seed, bool screen_restarts) const {
  IkResult result;
  const Joints q_seed = seed_joints(seed);
  result.q = q_seed;
  if (!finite(target) || target.orientation.norm() < 1e-9) {
    result.position_error = result.orientation_error = std::numeric_limits<double>::infinity();
    return result;
  }
  const math::Pose goal{target.position, target.orientation.normalized()};
  Best best;
  const int descents = 1 + static_cast<int>(restart_seeds_.size());
  for (int d = 0; d < descents; ++d) {
    Joints q = d == 0 ? q_seed : aim(restart_seeds_[static_cast<std::size_t>(d - 1)], goal);
    if (descend(goal, q, result.iterations, best, d == 0)) {
      result.success = true;
      result.restarts = d;
      break;
    }
    result.restarts = d;
    if (d == 0 && screen_restarts && !closed_form_solves(goal, q_seed)) break;
  }
  result.q = best.q;
  result.position_error = best.position_error;
  result.orientation_error = best.orientation_error;
  return result;
}

IkResult PandaIk::solve_if_reachable(const math::Pose& target, const Eigen::VectorXd& seed) const {
  if (out_of_reach(target)) return IkResult{};
  if (!closed_form_.applicable()) return solve(target, seed);
  if (!config_.closed_form_reachability) return run_descents(target, seed, config_.closed_form_failure_test);
  IkResult result;
  const Joints q_seed = seed_joints(seed);
  const math::Pose goal{target.position, target.orientation.normalized()};
  Best best;
  if (descend(goal, q_seed, result.iterations, best, true)) {  // the seed's descent, as solve()
    result.success = true;
    result.q = best.q;
    result.position_error = best.position_error;
    result.orientation_error = best.orientation_error;
    return result;
  }
  // The restarts: restart d is the closed-form solution nearest the seed at three angles across band d.
  const Bands b = bands(q_seed);
  Joints solutions[PandaClosedForm::kMaxSolutions];
  for (int d = 0; d < b.count; ++d) {
    result.restarts = d + 1;
    double nearest = INFINITY;
    for (double at : Bands::kAt) {
      const int n = closed_form_.solve(goal, b.angle(d, at), solutions);
      for (int i = 0; i < n; ++i)
        if (const double dist = (solutions[i] - q_seed).squaredNorm(); dist < nearest) {
          nearest = dist;
          result.q = solutions[i];
        }
    }
    if (nearest < INFINITY) {
      result.success = true;  // errors 0: the closed form is exact
      return result;
    }
  }
  return result;
}

PandaIk::Bands PandaIk::bands(const Joints& q_seed) const {
  Bands b;
  b.count = std::min(int(restart_seeds_.size()), Bands::kMax);
  b.lo = arm_->lower()[6];
  b.width = (arm_->upper()[6] - b.lo) / std::max(1, b.count);
  for (int i = 0; i < b.count; ++i) b.order[i] = i;
  std::sort(b.order, b.order + b.count, [&](int i, int j) {
    return std::fabs(b.lo + (i + 0.5) * b.width - q_seed[6]) < std::fabs(b.lo + (j + 0.5) * b.width - q_seed[6]);
  });
  return b;
}

bool PandaIk::closed_form_solves(const math::Pose& goal, const Joints& q_seed) const {
  const Bands b = bands(q_seed);
  Joints solutions[PandaClosedForm::kMaxSolutions];
  for (int d = 0; d < b.count; ++d)
    for (double at : Bands::kAt)
      if (closed_form_.solve(goal, b.angle(d, at), solutions) > 0) return true;
  return false;
}

bool PandaIk::out_of_reach(const math::Pose& target) const {
  if (!finite(target) || target.orientation.norm() < 1e-9) return true;
  if (!arm_->has_reach_bound()) return false;
  // Within tolerance, the EE may sit position_tolerance from the target and turned by up to
  // orientation_tolerance about it, which moves the wrist point by at most that angle × its lever.
  const math::Vec3 wrist = target.position + target.orientation.normalized() * arm_->wrist_in_ee();
  const double slack = config_.position_tolerance + config_.orientation_tolerance * arm_->wrist_in_ee().norm();
  if ((wrist - arm_->shoulder()).norm() > arm_->reach() + slack) return true;
  // Franka's chain: the finer test of the elbow against joint 7's wrist circle (most failed solves in the
  // solvers' searches are poses it rejects: the shoulder too near or too far for joint 4's range).
  return !closed_form_.elbow_can_reach(target, config_.position_tolerance, config_.orientation_tolerance);
}

math::Pose PandaIk::seed_pose(const Joints& q, Jacobian& J) const {
  thread_local struct {
    std::uint64_t owner = 0;
    Joints q;
    math::Pose p;
    Jacobian J;
  } last;
  if (last.owner != id_ || std::memcmp(last.q.data(), q.data(), sizeof(double) * kArmDof) != 0) {
    last.p = arm_->ee_pose(q, &last.J);
    last.q = q;
    last.owner = id_;
  }
  J = last.J;
  return last.p;
}

Joints PandaIk::aim(Joints q, const math::Pose& goal) const {
  // Turn the base joint so the arm faces the target's azimuth (about the base z axis, in the base frame), then
  // the flange joint so the fingers' closing axis lines up with the target's about the approach axis.
  const math::Pose& base = arm_->placement().base;
  const math::Vec3 t = base.inverse() * goal.position;
  const math::Vec3 s = base.inverse() * arm_->ee_pose(q).position;
  if (t.head<2>().norm() > 0.05 && s.head<2>().norm() > 0.05) {
    const double turn = std::remainder(std::atan2(t.y(), t.x()) - std::atan2(s.y(), s.x()), 2 * M_PI);
    q[0] = std::clamp(q[0] + turn, arm_->lower()[0], arm_->upper()[0]);
  }
  const math::Mat3 R = arm_->ee_pose(q).rotation(), Rt = goal.rotation();
  const math::Vec3 axis = R.col(0);
  const math::Vec3 yt = Rt.col(1) - Rt.col(1).dot(axis) * axis;
  if (yt.norm() > 0.1) {
    // EE x is link7's z, so turning joint 7 by +a turns the EE y about +x by a.
    const double a = std::atan2(R.col(1).cross(yt).dot(axis), R.col(1).dot(yt));
    q[6] = std::clamp(q[6] + a, arm_->lower()[6], arm_->upper()[6]);
  }
  return q;
}

bool PandaIk::descend(const math::Pose& goal, Joints q, int& iterations, Best& best, bool from_seed) const {
  const IkConfig& c = config_;
  const Joints& lo = arm_->lower();
  const Joints& hi = arm_->upper();
  Jacobian J;
  double history[kStallWindow] = {};
  for (int it = 0;; ++it) {
    const math::Pose p = it == 0 && from_seed ? seed_pose(q, J) : arm_->ee_pose(q, &J);
    Vec6 e;
    e.head<3>() = goal.position - p.position;
    const math::Vec3 w = rotation_error(goal.orientation, p.orientation);
    const double pos_err = e.head<3>().norm(), rot_err = w.norm();
    const double cost = pos_err / c.position_tolerance + rot_err / c.orientation_tolerance;
    if (cost < best.cost) best = {cost, q, pos_err, rot_err};
    if (pos_err <= c.position_tolerance && rot_err <= c.orientation_tolerance) {
      best = {cost, q, pos_err, rot_err};  // a solution beats any failed descent's lower cost
      return true;
    }
    // Give up at the budget, or when the last kStallWindow iterations gained less than a tenth.
    if (it == c.max_iterations) return false;
    if (it >= kStallWindow && cost > kStallRatio * history[it % kStallWindow]) return false;
    history[it % kStallWindow] = cost;
    ++iterations;
    e.tail<3>() = c.orientation_weight * w;
    J.bottomRows<3>() *= c.orientation_weight;
    // The null-space pull decays as 1/(1 + iteration): its second-order drift of the EE must vanish for the
    // descent to converge to tight tolerances.
    Joints pull = c.nullspace_gain / (1.0 + it) * (arm_->reset_posture() - q);
    Joints dq = step(J, e, pull);
    // Joints that the step pushes past a limit are frozen (their columns and pull dropped) and the step solved
    // again, so the others make up for them instead of the clamp cutting the step.
    bool frozen = false;
    for (int j = 0; j < kArmDof; ++j)
      if ((q[j] + dq[j] < lo[j] && q[j] <= lo[j] + kAtLimit) || (q[j] + dq[j] > hi[j] && q[j] >= hi[j] - kAtLimit)) {
        J.col(j).setZero();
        pull[j] = 0.0;
        frozen = true;
      }
    if (frozen) dq = step(J, e, pull);
    q = (q + dq).cwiseMax(lo).cwiseMin(hi);
  }
}

Joints PandaIk::step(const Jacobian& J, const Eigen::Matrix<double, 6, 1>& e, const Joints& pull) const {
  const IkConfig& c = config_;
  // The pull, then the Levenberg–Marquardt step (damping E + λ, E = w·½|e|², Sugihara 2011) for the error left after
  // it: dq = pull + (JᵀJ + (E + λ) I)⁻¹ Jᵀ (e − J pull), solved in the task space as Jᵀ (JJᵀ + (E + λ) I)⁻¹ (…)
  // (the same matrix identity, a 6×6 system instead of 7×7). This is the pull projected on the damped null space
  // I − Jᵀ(JJᵀ + (E + λ) I)⁻¹J: as the error vanishes, on J's null space.
  const Mat6 JJt = J * J.transpose();
  const double shift = c.error_damping * 0.5 * e.squaredNorm() + c.damping;
  Joints dq = pull + J.transpose() * shifted_spd_solve(JJt, shift, e - J * pull);
  const double biggest = dq.cwiseAbs().maxCoeff();
  if (biggest > c.max_step) dq *= c.max_step / biggest;
  return dq;
}

}  // namespace rekep::robot
