#include "solve/path.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <sstream>

#include "math/spline.hpp"
#include "solve/optimize.hpp"
#include "solve/so3.hpp"
#include "solve/subgoal.hpp"

namespace rekep::solve {

using math::Mat3;
using math::Vec3;
using Clock = std::chrono::steady_clock;

namespace {

double descents_at(const robot::InverseKinematics& ik, const math::Pose& target, const Eigen::VectorXd& seed,
                   int max_descents) {
  const robot::IkResult r = ik.solve_if_reachable(target, seed);
  return descents(r.success, r.restarts, max_descents);
}

// The point of the polyline `poly` (positions) nearest q: on segment *seg at fraction *u; returns its arc length
// (m). No library here does this for a pose polyline.
double nearest_on(const std::vector<math::Pose>& poly, const Vec3& q, std::size_t* seg = nullptr, double* u = nullptr) {
  double best = INFINITY, at = 0, run = 0;
  for (std::size_t j = 0; j + 1 < poly.size(); ++j) {
    const Vec3 a = poly[j].position, ab = poly[j + 1].position - a;
    const double t = ab.squaredNorm() > 1e-18 ? std::clamp((q - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
    const double dist = (a + t * ab - q).squaredNorm();
    if (dist < best) {
      best = dist, at = run + t * ab.norm();
      if (seg) *seg = j, *u = t;
    }
    run += ab.norm();
  }
  return at;
}

// n poses spaced evenly (by position arc length) along `poly` after the point on it nearest `from`, ends
// excluded: the shifted warm start (WarmStart::shift). Written for the project (the reference keeps its last poses).
std::vector<math::Pose> rest_of_path(const std::vector<math::Pose>& poly, const Vec3& from, int n) {
  std::size_t seg = 0;
  double u = 0;
  nearest_on(poly, from, &seg, &u);
  std::vector<math::Pose> rest{math::interpolate(poly[seg], poly[seg + 1], u)};
  rest.insert(rest.end(), poly.begin() + std::ptrdiff_t(seg) + 1, poly.end());
  std::vector<double> length{0.0};
  for (std::size_t j = 0; j + 1 < rest.size(); ++j)
    length.push_back(length.back() + (rest[j + 1].position - rest[j].position).norm());
  std::vector<math::Pose> out;
  std::size_t j = 0;
  for (int i = 1; i <= n; ++i) {
    const double at = length.back() * double(i) / (n + 1);
    while (j + 2 < rest.size() && length[j + 1] < at) ++j;
    const double span = length[j + 1] - length[j];
    out.push_back(
        math::interpolate(rest[j], rest[j + 1], span > 1e-12 ? std::clamp((at - length[j]) / span, 0.0, 1.0) : 1.0));
  }
  return out;
}

// The objective's lerp/slerp samples of one segment (pa to pb, turning `angle` rad), both ends included.
int segment_samples(const Vec3& pa, const Vec3& pb, double angle, const PathSolverConfig& cfg) {
  return math::interpolation_steps((pb - pa).norm(), angle, cfg.opt_interpolate_pos_step_size,
                                   cfg.opt_interpolate_rot_step_size);
}

// The executed path through the control poses (PathSolverConfig::executed_path): the reference's number of
// samples (linear_interpolation_steps(start, goal) at the executed steps, start and goal included) and, unless
// `spline`, the poses between consecutive samples at the checking steps (via[i]: those before sample i).
void executed_path(const std::vector<math::Pose>& control, double pos_step, double rot_step,
                   const PathSolverConfig& cfg, std::vector<math::Pose>& path,
                   std::vector<std::vector<math::Pose>>& via) {
  path = math::spline_path(control, pos_step, rot_step);
  via.assign(path.size(), {});
  if (cfg.executed_path == ExecutedPath::spline || control.size() < 2 || path.size() < 2) return;
  const int n = int(path.size());
  std::vector<math::Pose> fine;  // the curve at the checking steps; sample i of the path is fine[index[i]]
  std::vector<std::size_t> index(std::size_t(n), 0);
  if (cfg.executed_path == ExecutedPath::dense_spline) {
    // Uniform spline parameters, r per interval of the path's: enough that the fine samples are at most the
    // checking steps apart (measured on an 8-per-interval sampling; chord-length parameters keep them even).
    const std::vector<math::Pose> probe = math::spline_interpolate_poses(control, 8 * (n - 1) + 1);
    double widest = 0, widest_turn = 0;
    for (std::size_t i = 1; i < probe.size(); ++i) {
      widest = std::max(widest, (probe[i].position - probe[i - 1].position).norm());
      widest_turn = std::max(widest_turn, math::rotation_distance(probe[i - 1].orientation, probe[i].orientation));
    }
    const int r = std::max(1, int(std::ceil(8 * std::max(widest / cfg.opt_interpolate_pos_step_size,
                                                         widest_turn / cfg.opt_interpolate_rot_step_size))));
    fine = math::spline_interpolate_poses(control, r * (n - 1) + 1);
    for (int i = 0; i < n; ++i) index[std::size_t(i)] = std::size_t(i) * std::size_t(r);
  } else {
    // polyline: the lerp/slerp segments the objective checked, at its checking steps; the path's samples at
    // equal shares of the fine samples (each at most a checking step long).
    fine.push_back(control.front());
    for (std::size_t i = 0; i + 1 < control.size(); ++i) {
      const int m = segment_samples(control[i].position, control[i + 1].position,
                                    math::rotation_distance(control[i].orientation, control[i + 1].orientation), cfg) -
                    1;
      for (int k = 1; k <= m; ++k) fine.push_back(math::interpolate(control[i], control[i + 1], double(k) / m));
    }
    for (int i = 0; i < n; ++i)
      index[std::size_t(i)] = std::size_t(std::lround(double(i) * double(fine.size() - 1) / double(n - 1)));
  }
  for (int i = 0; i < n; ++i) {
    path[std::size_t(i)] = fine[index[std::size_t(i)]];
    if (i > 0)
      via[std::size_t(i)].assign(fine.begin() + std::ptrdiff_t(index[std::size_t(i) - 1] + 1),
                                 fine.begin() + std::ptrdiff_t(index[std::size_t(i)]));
  }
}

}  // namespace

PathObjective::PathObjective(const PathProblem& p, const PathSolverConfig& cfg, int intermediate,
                             const std::vector<math::Vec3>* previous_dense, IkMemo* memo)
    : p_(p), cfg_(cfg), n_(intermediate),
      terms_(p.start, p.keypoints, p.movable, sample_collision_points(p.collision_points, cfg.max_collision_points),
             p.esdf),
      box_(p.bounds_min, p.bounds_max), memo_(memo) {
  if (p.ik && cfg.reachability == Reachability::descents)
    fixed_reachability_ = cfg.reachability_weight * (descents_at(*p.ik, p.start, p.joints, cfg.ik_max_descents) +
                                                     descents_at(*p.ik, p.goal, p.joints, cfg.ik_max_descents));
  for (double w :
       {cfg.collision_weight, cfg.length_weight, cfg.length_rot_weight, cfg.reachability_weight, cfg.constraint_weight,
        cfg.consistency_weight, cfg.table_clearance_weight, cfg.self_collision_weight, cfg.penetration_weight})
    nonnegative_ = nonnegative_ && w >= 0.0;
  if (previous_dense) previous_ = *previous_dense;
  values_.assign(p.path_constraints.size(), 0.0);
  if (cfg.forgive_end_clearance && p.esdf && !p.esdf->empty()) {
    const math::Points3& local = terms_.collision_local();
    std::vector<Eigen::Index> far;
    for (Eigen::Index i = 0; i < local.rows(); ++i) {
      NearPoint n;
      n.local = local.row(i).transpose();
      const math::Pose* ends[2] = {&p.start, &p.goal};
      for (int e = 0; e < 2; ++e) {
        n.at[e] = ends[e]->rotation() * n.local + ends[e]->position;
        n.depth[e] = std::max(-cfg.collision_margin, p.esdf->value(n.at[e]));
      }
      if (n.depth[0] > -cfg.collision_margin || n.depth[1] > -cfg.collision_margin)
        near_.push_back(n);
      else
        far.push_back(i);
    }
    far_.resize(Eigen::Index(far.size()), 3);
    for (std::size_t k = 0; k < far.size(); ++k) far_.row(Eigen::Index(k)) = local.row(far[k]);
  }
  const std::size_t nc = std::size_t(n_) + 2;
  pos_.resize(nc);
  gp_.resize(nc);
  gd_.resize(nc);
  rot_.resize(nc);
  E_.resize(nc);
  pos_.front() = p.start.position;
  rot_.front() = p.start.rotation();
  pos_.back() = p.goal.position;
  rot_.back() = p.goal.rotation();
}

double PathObjective::forgiving_collision(const math::Mat3& R, const math::Vec3& t, double along, math::Vec3* g_t,
                                          math::Vec3* g_body) const {
  if (!p_.esdf || p_.esdf->empty()) return 0.0;
  const double margin = cfg_.collision_margin;
  math::Vec3 ft, fb;
  double sum = p_.esdf->sum_above(R, t, far_.data(), far_.rows(), -margin, g_t ? &ft : nullptr, g_t ? &fb : nullptr);
  if (g_t) {
    *g_t += ft;
    *g_body += fb;
  }
  for (const NearPoint& n : near_) {
    // The level: the straight blend of the point's depths at the ends, less how far it is from the same blend of
    // its positions there (so never nearer the scene than the ESDF's slope allows), or the margin. Its slope adds
    // `away` to the ESDF's.
    const math::Vec3 w = R * n.local + t;
    const math::Vec3 d = w - ((1 - along) * n.at[0] + along * n.at[1]);
    const double r = d.norm(), blend = (1 - along) * n.depth[0] + along * n.depth[1] - r;
    double level = -margin;
    math::Vec3 away = math::Vec3::Zero();
    if (blend > level) {
      level = blend;
      away = r > 1e-12 ? math::Vec3(d / r) : math::Vec3::Zero();
    }
    math::Vec3 grad = math::Vec3::Zero();
    const double v = p_.esdf->value_or_below(w, level, g_t ? &grad : nullptr) - level;
    if (!(v > 0.0)) continue;  // NaN adds nothing, as in the batch
    sum += v;
    if (g_t) {
      const math::Vec3 slope = grad + away;
      *g_t += slope;
      *g_body += n.local.cross(R.transpose() * slope);
    }
  }
  return sum;
}

std::vector<math::Pose> PathObjective::control(const double* x) const {
  std::vector<math::Pose> out{p_.start};
  for (int j = 0; j < n_; ++j) {
    out.push_back(box_.pose(x + 6 * j));
  }
  out.push_back(p_.goal);
  return out;
}

Eigen::VectorXd PathObjective::normalise(const math::Pose& p) const { return box_.normalise(p); }

std::vector<math::Vec3> PathObjective::dense_positions(const double* x) const {
  const std::vector<math::Pose> c = control(x);
  std::vector<math::Vec3> out;
  for (std::size_t i = 0; i + 1 < c.size(); ++i) {
    const int m = segment_samples(c[i].position, c[i + 1].position,
                                  math::rotation_distance(c[i].orientation, c[i + 1].orientation), cfg_);
    for (int k = 0; k < m; ++k) {
      const double tau = double(k) / (m - 1);
      out.push_back((1 - tau) * c[i].position + tau * c[i + 1].position);
    }
  }
  return out;
}

bool PathObjective::intermediates_reachable(const double* x) const {
  if (!p_.ik || cfg_.reachability == Reachability::none) return true;
  const std::vector<math::Pose> c = control(x);
  for (std::size_t i = 1; i + 1 < c.size(); ++i)
    if (!p_.ik->solve_if_reachable(c[i], p_.joints).success) return false;
  return true;
}

double PathObjective::evaluate(const double* x, double* grad, PathCost* cost, double* max_values, double bound) {
  const bool g = grad != nullptr;
  const int nc = n_ + 2;
  const bool reachability = p_.ik && cfg_.reachability == Reachability::descents;
  // Lazy rejection: the reachability still to come is at least one descent per intermediate pose.
  const bool lazy = bound < INFINITY && !g && !cost && !max_values && nonnegative_;
  const double reach_floor = reachability ? fixed_reachability_ + n_ * cfg_.reachability_weight : 0.0;
  for (int j = 0; j < n_; ++j) {
    const Vec6 v = box_.value(x + 6 * j);
    const so3::EulerMap em(v.tail<3>());
    pos_[j + 1] = v.head<3>();
    rot_[j + 1] = em.R;
    E_[j + 1] = em.E;
  }
  for (int j = 0; j < nc; ++j) gp_[j].setZero(), gd_[j].setZero();
  if (max_values)
    for (std::size_t i = 0; i < values_.size(); ++i) max_values[i] = -1e300;
  PathCost c;
  const double wl = cfg_.length_weight, wr = cfg_.length_rot_weight;
  int total_samples = 0;
  double length = 0.0;  // the path length term, known before any sample: lazy rejection of long detours
  for (int i = 0; i + 1 < nc; ++i) {
    const double theta = so3::log(rot_[i].transpose() * rot_[i + 1]).norm();
    total_samples += segment_samples(pos_[i], pos_[i + 1], theta, cfg_);
    length += wl * ((pos_[i + 1] - pos_[i]).norm() + wr * theta);
  }
  if (lazy && length + reach_floor >= bound) return length + reach_floor;
  c.samples = total_samples;
  // The terms summed so far but reachability (lazy rejection's running total).
  auto summed = [&] {
    return c.collision + c.penetration + c.length + c.path_constraints + c.consistency + c.table_clearance +
           c.self_collision;
  };
  const bool self_collision = !p_.other_arm_path.empty() && cfg_.self_collision_weight != 0.0;
  const double inv_m = previous_.empty() ? 0.0 : 1.0 / total_samples;
  int s = 0;  // global sample index
  for (int i = 0; i + 1 < nc; ++i) {
    const Vec3 &pa = pos_[i], &pb = pos_[i + 1];
    const Vec3 phi = so3::log(rot_[i].transpose() * rot_[i + 1]);
    const double theta = phi.norm();
    const Vec3 dp = pb - pa;
    const double dpos = dp.norm();
    // Path length over the dense samples: lerp/slerp samples tile each segment, so their consecutive distances
    // and angles sum to the segment's (the duplicated junction samples add 0).
    c.length += wl * (dpos + wr * theta);
    if (g) {
      if (dpos > 1e-12) {
        gp_[i + 1] += wl * dp / dpos;
        gp_[i] -= wl * dp / dpos;
      }
      if (theta > 1e-12) {
        gd_[i + 1] += wl * wr * phi / theta;
        gd_[i] -= wl * wr * phi / theta;
      }
    }
    const int m = segment_samples(pa, pb, theta, cfg_);
    const Mat3 jri = g ? so3::right_jacobian_inverse(phi) : Mat3::Identity();
    for (int k = 0; k < m; ++k, ++s) {
      const double tau = double(k) / (m - 1);
      const Vec3 ps = (1 - tau) * pa + tau * pb;
      const Mat3 ex = so3::exp(tau * phi);
      const Mat3 Rs = rot_[i] * ex;
      Vec3 gt = Vec3::Zero(), gb = Vec3::Zero();
      const bool interior = s != 0 && s != total_samples - 1;
      if (interior) {
        const double r = cfg_.collision_ignore_radius;
        const bool near_end = r > 0 && ((ps - pos_.front()).norm() < r || (ps - pos_.back()).norm() < r);
        if (!near_end && cfg_.collision_weight != 0.0) {
          Vec3 ct = Vec3::Zero(), cb = Vec3::Zero();
          c.collision +=
              cfg_.collision_weight *
              (cfg_.forgive_end_clearance
                   ? forgiving_collision(Rs, ps, double(s) / (total_samples - 1), g ? &ct : nullptr, g ? &cb : nullptr)
                   : terms_.collision(Rs, ps, cfg_.collision_margin, g ? &ct : nullptr, g ? &cb : nullptr));
          gt += cfg_.collision_weight * ct;
          gb += cfg_.collision_weight * cb;
        }
        if (!near_end && cfg_.penetration_weight != 0.0) {
          Vec3 ct = Vec3::Zero(), cb = Vec3::Zero();
          const double end = std::min((ps - pos_.front()).norm(), (ps - pos_.back()).norm());
          const double clearance = cfg_.penetration_clearance *
                                   (cfg_.penetration_ramp > 0 ? std::min(1.0, end / cfg_.penetration_ramp) : 1.0);
          c.penetration +=
              cfg_.penetration_weight * terms_.collision(Rs, ps, clearance, g ? &ct : nullptr, g ? &cb : nullptr);
          gt += cfg_.penetration_weight * ct;
          gb += cfg_.penetration_weight * cb;
        }
        if (self_collision) {  // paper A.9 (two arms): away from the other arm's planned positions
          const double m = cfg_.self_collision_margin;
          for (const Vec3& q : p_.other_arm_path) {
            const Vec3 d = ps - q;
            const double r2 = d.squaredNorm();
            if (r2 >= m * m) continue;
            const double r = std::sqrt(r2);
            c.self_collision += cfg_.self_collision_weight * (m - r);
            if (r > 1e-12) gt -= cfg_.self_collision_weight * d / r;
          }
        }
        if (!p_.path_constraints.empty()) {
          Vec3 ct = Vec3::Zero(), cb = Vec3::Zero();
          c.path_constraints += cfg_.constraint_weight *
                                terms_.constraints(p_.path_constraints, Rs, ps, cfg_.nonfinite_penalty, values_.data(),
                                                   &c.nonfinite, g ? &ct : nullptr, g ? &cb : nullptr);
          gt += cfg_.constraint_weight * ct;
          gb += cfg_.constraint_weight * cb;
          if (max_values)
            for (std::size_t q = 0; q < values_.size(); ++q)
              max_values[q] = std::isfinite(values_[q]) ? std::max(max_values[q], values_[q]) : INFINITY;
        }
      }
      if (cfg_.table_clearance_weight != 0.0) {  // paper A.9: stay table_clearance above the table
        const double gap = cfg_.table_clearance - (ps.z() - cfg_.table_z);
        if (gap > 0) {
          c.table_clearance += cfg_.table_clearance_weight * gap;
          gt.z() -= cfg_.table_clearance_weight;
        }
      }
      if (!previous_.empty() && cfg_.consistency_weight != 0.0) {  // paper A.9: near the previous dense path
        double best = INFINITY;
        Vec3 dir = Vec3::Zero();
        for (const Vec3& q : previous_) {
          const double d = (ps - q).norm();
          if (d < best) {
            best = d;
            dir = d > 1e-12 ? Vec3((ps - q) / d) : Vec3::Zero();
          }
        }
        c.consistency += cfg_.consistency_weight * inv_m * best;
        gt += cfg_.consistency_weight * inv_m * dir;
      }
      if (lazy && summed() + reach_floor >= bound) return summed() + reach_floor;
      if (g && (gt.squaredNorm() > 0 || gb.squaredNorm() > 0)) {
        gp_[i] += (1 - tau) * gt;
        gp_[i + 1] += tau * gt;
        // R_s = R_a Exp(τ φ), φ = Log(R_aᵀ R_b): body perturbations δa, δb move the sample by
        // Exp(τφ)ᵀ δa + τ Jr(τφ) (Jr⁻¹(φ) δb − Jl⁻¹(φ) δa), and Jl⁻¹(φ)ᵀ = Jr⁻¹(φ).
        const Vec3 v = tau * (so3::right_jacobian(tau * phi).transpose() * gb);
        gd_[i] += ex * gb - jri * v;
        gd_[i + 1] += jri.transpose() * v;
      }
    }
  }
  // Reachability: IK descents at every control pose (start and goal constant, computed once).
  if (reachability) {
    const auto t0 = Clock::now();
    c.reachability = fixed_reachability_;
    for (int j = 1; j <= n_; ++j) {
      if (lazy) {
        const double partial = summed() + c.reachability + (n_ - j + 1) * cfg_.reachability_weight;
        if (partial >= bound) {
          ik_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
          return partial;
        }
      }
      bool solved = false;
      const IkMemo::Answer a =
          solve::reachability(*p_.ik, pos_[j], rot_[j], p_.joints, x + 6 * (j - 1), memo_, &solved);
      c.reachability += cfg_.reachability_weight * descents(a.success, a.restarts, cfg_.ik_max_descents);
    }
    ik_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
  }
  c.total = c.collision + c.penetration + c.length + c.reachability + c.path_constraints + c.consistency +
            c.table_clearance + c.self_collision;
  if (!std::isfinite(c.total)) c.total = kNonFiniteCost;
  if (g)
    for (int j = 0; j < n_; ++j) {
      Eigen::Matrix<double, 6, 1> gv;
      gv << gp_[j + 1], E_[j + 1].transpose() * gd_[j + 1];
      gv = gv.cwiseProduct(box_.scale);
      for (int q = 0; q < 6; ++q) grad[6 * j + q] = std::isfinite(gv[q]) ? gv[q] : 0.0;
    }
  if (cost) *cost = c;
  return c.total;
}

PathProblem path_problem_to(const SubgoalProblem& from, const math::Pose& goal) {
  PathProblem p;
  p.start = from.ee_pose;
  p.goal = goal;
  p.joints = from.joints;
  p.keypoints = from.keypoints;
  p.movable = from.movable;
  p.path_constraints = from.path_constraints;
  p.esdf = from.esdf;
  p.collision_points = from.collision_points;
  p.bounds_min = from.bounds_min;
  p.bounds_max = from.bounds_max;
  p.ik = from.ik;
  return p;
}

PathSolver::PathSolver(PathSolverConfig cfg) : cfg_(std::move(cfg)), memo_(cfg_.annealing, cfg_.local) {}

void PathSolver::reset() {
  has_last_ = false;
  last_control_.clear();
  last_dense_.clear();
}

int PathSolver::control_points(const math::Pose& start, const math::Pose& goal) const {
  const int n = math::linear_interpolation_steps(start, goal, cfg_.opt_pos_step_size, cfg_.opt_rot_step_size);
  return std::clamp(n, cfg_.min_control_points, std::max(cfg_.min_control_points, cfg_.max_control_points));
}

PathResult PathSolver::solve(const PathProblem& p, bool from_scratch) {
  const auto t0 = Clock::now();
  PathResult r;
  r.control = {p.start, p.goal};
  auto finite = [](const math::Pose& q) { return q.position.allFinite() && q.orientation.coeffs().allFinite(); };
  if (!finite(p.start) || !finite(p.goal)) {
    r.reason = !finite(p.start) ? "start pose is not finite" : "goal pose is not finite";
    return r;
  }
  if (p.movable.size() != std::size_t(p.keypoints.rows())) {
    r.reason = "movable mask size does not match the keypoints";
    return r;
  }
  if (!p.bounds_min.allFinite() || !p.bounds_max.allFinite() || !(p.bounds_min.array() < p.bounds_max.array()).all()) {
    r.reason = "workspace bounds are not finite or min ≥ max";
    return r;
  }
  const int n = control_points(p.start, p.goal) - 2;
  memo_.clear();  // another solve, another seed
  PathObjective obj(p, cfg_, n, last_dense_.empty() ? nullptr : &last_dense_, &memo_);
  const Objective f = [&](const double* x, double* grad) { return obj.evaluate(x, grad); };
  const BoundedObjective bounded = [&](const double* x, double bound) {
    return obj.evaluate(x, nullptr, nullptr, nullptr, bound);
  };
  const int dim = 6 * n;
  const Eigen::VectorXd lo = -Eigen::VectorXd::Ones(dim), hi = Eigen::VectorXd::Ones(dim);
  OptimizeResult o;
  if (from_scratch || !has_last_) {
    Eigen::VectorXd x0(dim);  // the straight line start → goal (lerp + slerp), interior poses
    for (int j = 0; j < n; ++j)
      x0.segment<6>(6 * j) = obj.normalise(math::interpolate(p.start, p.goal, double(j + 1) / (n + 1)));
    o = dual_annealing(f, lo, hi, x0, cfg_.annealing, cfg_.global_local_search ? &cfg_.local : nullptr, &bounded);
    r.global = true;
  } else {
    Eigen::VectorXd x0(dim);
    const int have = int(last_x_.size()) / 6;
    // WarmStart::shift: where the reference's first pose (last_control_[1 + first]) lies behind the new start
    // along the last solution, the rest of that solution instead.
    const int first = have >= n ? have - n : 0;
    const bool behind = cfg_.warm_start == WarmStart::shift &&
                        nearest_on(last_control_, last_control_[std::size_t(first) + 1].position) <
                            nearest_on(last_control_, p.start.position);
    const std::vector<math::Pose> shifted =
        behind ? rest_of_path(last_control_, p.start.position, n) : std::vector<math::Pose>{};
    for (int j = 0; j < int(shifted.size()); ++j) x0.segment<6>(6 * j) = obj.normalise(shifted[j]);
    // The reference's warm start: keep the last 6n values, or append copies of the last pose plus noise.
    std::mt19937_64 rng(std::uint64_t(cfg_.annealing.seed) + (++noise_calls_));
    std::normal_distribution<double> noise(0.0, cfg_.warm_noise);
    for (int j = int(shifted.size()); j < n; ++j) {
      if (have >= n) {
        x0.segment<6>(6 * j) = last_x_.segment<6>(6 * (have - n + j));
      } else if (j < have) {
        x0.segment<6>(6 * j) = last_x_.segment<6>(6 * j);
      } else {
        for (int q = 0; q < 6; ++q) x0[6 * j + q] = last_x_[6 * (have - 1) + q] + noise(rng);
      }
    }
    o = slsqp_minimize(f, x0.cwiseMax(lo).cwiseMin(hi), lo, hi, cfg_.local);
  }
  r.optimizer_message = o.message;
  r.x = o.x.cwiseMax(lo).cwiseMin(hi);
  r.control = obj.control(r.x.data());
  r.max_violations.assign(p.path_constraints.size(), 0.0);
  obj.evaluate(r.x.data(), nullptr, &r.cost, r.max_violations.data());
  r.evaluations = o.evaluations;
  r.ik_success = obj.intermediates_reachable(r.x.data());
  r.ik_ms = obj.ik_seconds * 1e3;
  std::ostringstream why;
  for (std::size_t i = 0; i < r.max_violations.size(); ++i) {
    if (!std::isfinite(r.max_violations[i]))
      why << "path constraint " << p.path_constraints[i]->name() << " is not finite; ";
    else if (r.max_violations[i] > cfg_.constraint_tolerance)
      why << "path constraint " << p.path_constraints[i]->name() << " violated by " << r.max_violations[i] << "; ";
  }
  for (Eigen::Index i = 0; i < p.keypoints.rows(); ++i)
    if (!p.keypoints.row(i).allFinite()) {
      why << "keypoint " << i << " is not finite; ";
      break;
    }
  r.reason = why.str();
  if (!r.reason.empty()) r.reason.resize(r.reason.size() - 2);
  r.feasible = r.reason.empty();
  executed_path(r.control, p.dense_pos_step, p.dense_rot_step, cfg_, r.path, r.via);
  if (r.feasible) {
    has_last_ = true;
    last_x_ = r.x;
    last_control_ = r.control;
  }
  last_dense_ = obj.dense_positions(r.x.data());
  r.wall_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return r;
}

double min_pairwise_distance(const std::vector<math::Vec3>& a, const std::vector<math::Vec3>& b) {
  double best = INFINITY;
  for (const Vec3& p : a)
    for (const Vec3& q : b) best = std::min(best, (p - q).squaredNorm());
  return std::sqrt(best);
}

std::vector<math::Vec3> path_positions(const math::Pose& start, const std::vector<math::Pose>& path) {
  std::vector<math::Vec3> out{start.position};
  for (const math::Pose& q : path) out.push_back(q.position);
  return out;
}

BimanualPathResult solve_paths_together(std::array<PathSolver*, 2> solvers, std::array<PathProblem, 2> problems,
                                        bool from_scratch) {
  const auto t0 = Clock::now();
  BimanualPathResult r;
  const PathSolverConfig& cfg = solvers[0]->config();
  // What arm 1 is assumed to do before it is solved: its straight line, sampled as its executed path would be.
  std::array<std::vector<math::Vec3>, 2> planned;
  {
    const PathProblem& b = problems[1];
    const int m = std::max(2, math::linear_interpolation_steps(b.start, b.goal, b.dense_pos_step, b.dense_rot_step));
    for (int k = 0; k < m; ++k) planned[1].push_back(math::interpolate(b.start, b.goal, double(k) / (m - 1)).position);
  }
  std::array<bool, 2> solved{false, false};
  const int rounds = std::max(1, cfg.bimanual_rounds);
  for (int round = 0; round < rounds; ++round) {
    for (int a = 0; a < 2; ++a) {
      PathProblem& p = problems[a];
      p.other_arm_path = planned[1 - a];
      r.arms[a] = solvers[a]->solve(p, from_scratch && !solved[a]);
      solved[a] = true;
      ++r.solves;
      planned[a] = path_positions(p.start, r.arms[a].path);
    }
    r.min_distance = min_pairwise_distance(planned[0], planned[1]);
    // Arm 1 was solved against arm 0's final path; arm 0 against arm 1's previous one. Apart by the margin (or
    // no term to couple them): another round changes nothing.
    if (r.min_distance >= cfg.self_collision_margin || cfg.self_collision_weight == 0.0) break;
  }
  r.wall_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return r;
}

}  // namespace rekep::solve
