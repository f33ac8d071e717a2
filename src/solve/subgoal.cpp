#include "solve/subgoal.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "solve/optimize.hpp"
#include "solve/so3.hpp"

namespace rekep::solve {

using math::Mat3;
using math::Vec3;
using Clock = std::chrono::steady_clock;

std::vector<std::pair<const char*, double>> SubgoalCost::named() const {
  return {{"collision", collision},
          {"init_pose", init_pose},
          {"reachability", reachability},
          {"reset", reset},
          {"grasp", grasp},
          {"grasp_axis", grasp_axis},
          {"held_tilt", held_tilt},
          {"subgoal_constraints", subgoal_constraints},
          {"path_constraints", path_constraints},
          {"consistency", consistency}};
}

math::Points3 sample_collision_points(const math::Points3& points, int max_points) {
  if (points.rows() <= max_points || max_points <= 0) return points;
  const std::vector<int> idx = math::farthest_point_sampling(points, max_points);
  math::Points3 out(Eigen::Index(idx.size()), 3);
  for (std::size_t i = 0; i < idx.size(); ++i) out.row(Eigen::Index(i)) = points.row(idx[i]);
  return out;
}

SubgoalObjective::SubgoalObjective(const SubgoalProblem& p, const SubgoalSolverConfig& cfg, const math::Pose* previous,
                                   const SubgoalProblem* other_arm, IkMemo* memo)
    : p_(p), cfg_(cfg),
      terms_(p.ee_pose, p.keypoints, p.movable, sample_collision_points(p.collision_points, cfg.max_collision_points),
             p.esdf, other_arm ? &other_arm->ee_pose : nullptr, other_arm ? &other_arm->movable : nullptr),
      box_(p.bounds_min, p.bounds_max), memo_(memo) {
  R_ee_ = p.ee_pose.rotation();
  if (p.grasp_rotation) held_up_ = p.grasp_rotation->transpose() * Vec3::UnitZ();
  for (double w :
       {cfg.collision_weight, cfg.init_pose_weight, cfg.consistency_weight, cfg.grasp_weight, cfg.grasp_axis_weight,
        cfg.held_tilt_weight, cfg.constraint_weight, cfg.reachability_weight, cfg.reset_weight})
    nonnegative_ = nonnegative_ && w >= 0.0;
  if (previous) {
    has_previous_ = true;
    previous_ = *previous;
    R_prev_ = previous->rotation();
  }
}

math::Pose SubgoalObjective::pose(const double* x) const { return box_.pose(x); }

Eigen::Matrix<double, 6, 1> SubgoalObjective::normalise(const math::Pose& p) const { return box_.normalise(p); }

double SubgoalObjective::evaluate(const double* x, double* grad, SubgoalCost* cost, double bound,
                                  PoseTerms::Carrier* other) {
  const Vec6 v = box_.value(x);
  const Vec3 t = v.head<3>();
  const so3::EulerMap em(v.tail<3>());
  const Mat3& R = em.R;
  const bool g = grad != nullptr;
  Vec3 gt = Vec3::Zero(), gb = Vec3::Zero();  // ∂/∂t and ∂/∂δ (body rotation) of the total
  Eigen::Matrix<double, 6, 1> reset_grad = Eigen::Matrix<double, 6, 1>::Zero();  // ∂reset/∂x, the polish only
  SubgoalCost c;
  // A weighted term whose unweighted gradient is collected into (wt, wb) by `f`.
  auto weighted = [&](double w, auto&& f) {
    if (w == 0.0) return 0.0;
    Vec3 wt = Vec3::Zero(), wb = Vec3::Zero();
    const double val = f(g ? &wt : nullptr, g ? &wb : nullptr);
    if (g) {
      gt += w * wt;
      gb += w * wb;
    }
    return w * val;
  };
  // ‖t − p0‖ + rot_w · angle(R, R0): the reference's `consistency` with one pose each.
  auto pose_distance = [&](const Vec3& p0, const Mat3& R0, double rot_w, Vec3* wt, Vec3* wb) {
    const Vec3 dp = t - p0;
    const double n = dp.norm();
    Vec3 da;
    const double a = so3::angle_and_gradient(R, R0, wb ? &da : nullptr);
    if (wt) {
      if (n > 1e-12) *wt += dp / n;
      *wb += rot_w * da;
    }
    return n + rot_w * a;
  };

  c.collision = weighted(cfg_.collision_weight,
                         [&](Vec3* wt, Vec3* wb) { return terms_.collision(R, t, cfg_.collision_margin, wt, wb); });
  c.init_pose = weighted(cfg_.init_pose_weight, [&](Vec3* wt, Vec3* wb) {
    return pose_distance(p_.ee_pose.position, R_ee_, cfg_.init_pose_rot_weight, wt, wb);
  });
  if (has_previous_)
    c.consistency = weighted(cfg_.consistency_weight, [&](Vec3* wt, Vec3* wb) {
      return pose_distance(previous_.position, R_prev_, cfg_.consistency_rot_weight, wt, wb);
    });
  if (p_.grasp_stage)  // approach axis (EE x) down: 1 − x·(0, 0, −1) = 1 + R(2, 0)
    c.grasp = weighted(cfg_.grasp_weight, [&](Vec3*, Vec3* wb) {
      if (wb) *wb += Vec3::UnitX().cross(R.row(2).transpose());
      return 1.0 + R(2, 0);
    });
  if (p_.grasp_stage && p_.grasp_axis.squaredNorm() > 0)  // fingers across the object: (y · a)², y = R e_y
    c.grasp_axis = weighted(cfg_.grasp_axis_weight, [&](Vec3*, Vec3* wb) {
      const double ya = R.col(1).dot(p_.grasp_axis);
      if (wb) *wb += 2.0 * ya * Vec3::UnitY().cross(R.transpose() * p_.grasp_axis);
      return ya * ya;
    });
  if (held_up_)  // the held object's tilt since its grasp: angle(R v, z), v its up at the grasp (EE frame)
    c.held_tilt = weighted(cfg_.held_tilt_weight, [&](Vec3*, Vec3* wb) {
      const Vec3& v = *held_up_;
      const Vec3 up = R * v;
      const double s = up.head<2>().norm();
      // ∂(z · R Exp(δ) v)/∂δ = v × Rᵀz; d angle = −dc / sin (none at 0 and π, where the angle has kinks)
      if (wb && s > 1e-9) *wb -= v.cross(R.row(2).transpose()) / s;
      return so3::tilt(up);
    });
  // Constraints; keypoints the other arm holds move with its candidate, their gradient (weighted) goes to it.
  auto constraints = [&](const ConstraintList& cs) {
    PoseTerms::Carrier local;
    if (other) local.R = other->R, local.t = other->t;
    const double v = weighted(cfg_.constraint_weight, [&](Vec3* wt, Vec3* wb) {
      return terms_.constraints(cs, R, t, cfg_.nonfinite_penalty, nullptr, &c.nonfinite, wt, wb,
                                other ? &local : nullptr);
    });
    if (other && g) {
      other->g_t += cfg_.constraint_weight * local.g_t;
      other->g_body += cfg_.constraint_weight * local.g_body;
    }
    return v;
  };
  c.subgoal_constraints = constraints(p_.subgoal_constraints);
  c.path_constraints = constraints(p_.path_constraints);
  // Reachability (reference §4): the IK's descent count and the reset-posture distance. The count is piecewise
  // constant in the pose for a deterministic IK and contributes no gradient (the paper's residual proxy would
  // need the IK's Jacobian at every call for a term that is zero wherever the pose is reachable). The posture
  // follows the IK's joints smoothly between the count's jumps, but its derivative needs more IK solves: only
  // the polish asks for it (reset_step_, by forward differences); elsewhere SLSQP descends on the other terms.
  const bool reachability = p_.ik && cfg_.reachability == Reachability::descents;
  if (bound < INFINITY && !g && !cost && nonnegative_) {  // lazy rejection: the IK only if it can matter
    const double partial = c.collision + c.init_pose + c.grasp + c.grasp_axis + c.held_tilt + c.subgoal_constraints +
                           c.path_constraints + c.consistency + (reachability ? cfg_.reachability_weight : 0.0);
    if (partial >= bound) return partial;  // descents ≥ 1, reset ≥ 0
  }
  if (reachability) {
    const auto t0 = Clock::now();
    bool solved = false;
    const IkMemo::Answer a = solve::reachability(*p_.ik, t, R, p_.joints, x, memo_, &solved);
    ik_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    ik_calls += solved;
    c.ik_success = a.success;
    c.reachability =
        cfg_.reachability_weight * descents(a.success, a.restarts, cfg_.ik_max_descents, cfg_.ik_restart_cost);
    c.reset = reset_cost(a);
    if (g && reset_step_ > 0.0 && a.success) {
      const auto t1 = Clock::now();
      reset_gradient(x, a.restarts, c.reset, reset_grad.data());
      ik_seconds += std::chrono::duration<double>(Clock::now() - t1).count();
    }
  }
  c.total = c.collision + c.init_pose + c.reachability + c.reset + c.grasp + c.grasp_axis + c.held_tilt +
            c.subgoal_constraints + c.path_constraints + c.consistency;
  if (!std::isfinite(c.total)) c.total = kNonFiniteCost;  // NaN poses (never from the optimiser's own points)
  if (g) {
    for (int i = 0; i < 6; ++i) grad[i] = reset_grad[i];
    add_gradient(em.E, gt, gb, grad);
  }
  if (cost) *cost = c;
  return c.total;
}

void SubgoalObjective::reset_gradient(const double* x, int restarts, double reset, double* grad) {
  // The IK at x ± h·e_i from the same seed, not remembered (no later evaluation meets these points). A neighbour
  // whose answer took another number of descents lies across a jump of the count (and of the branch): the
  // difference is taken on the other side, or not at all.
  for (int i = 0; i < 6; ++i)
    for (const double h : {reset_step_, -reset_step_}) {
      double xh[6];
      std::copy(x, x + 6, xh);
      xh[i] += h;
      const math::Pose q = pose(xh);
      bool solved = false;
      const IkMemo::Answer a = solve::reachability(*p_.ik, q.position, q.rotation(), p_.joints, xh, nullptr, &solved);
      ++ik_calls;
      if (!a.success || a.restarts != restarts) continue;
      grad[i] = (reset_cost(a) - reset) / h;
      break;
    }
}

void SubgoalObjective::add_gradient(const Mat3& E, const Vec3& g_t, const Vec3& g_body, double* grad) const {
  Eigen::Matrix<double, 6, 1> gv;
  gv << g_t, E.transpose() * g_body;
  gv = gv.cwiseProduct(box_.scale);
  for (int i = 0; i < 6; ++i)
    if (std::isfinite(gv[i])) grad[i] += gv[i];
}

void SubgoalObjective::add_pose_gradient(const double* x, const Vec3& g_t, const Vec3& g_body, double* grad) const {
  const Vec6 v = box_.value(x);
  add_gradient(so3::EulerMap(v.tail<3>()).E, g_t, g_body, grad);
}

SubgoalSolver::SubgoalSolver(SubgoalSolverConfig cfg) : cfg_(std::move(cfg)), memo_(cfg_.annealing, cfg_.local) {}

void SubgoalSolver::reset() { has_last_ = false; }

namespace {

// Bad problem data the solver reports instead of solving blind; "" if none.
std::string check_problem(const SubgoalProblem& p) {
  std::ostringstream why;
  if (!p.ee_pose.position.allFinite() || !p.ee_pose.orientation.coeffs().allFinite())
    why << "current end-effector pose is not finite";
  else if (!p.bounds_min.allFinite() || !p.bounds_max.allFinite() ||
           !(p.bounds_min.array() < p.bounds_max.array()).all())
    why << "workspace bounds are not finite or min ≥ max";
  else if (p.movable.size() != std::size_t(p.keypoints.rows()))
    why << "movable mask has " << p.movable.size() << " entries for " << p.keypoints.rows() << " keypoints";
  return why.str();
}

// The result at normalised variables x: pose, cost breakdown, raw violations, penetration, feasibility and why
// not (outside the hot loop). Timing, evaluation counts and the optimiser's message are the caller's.
// Two arms: `other` is the other arm's problem and `carrier` its solved pose, for the keypoints it holds.
SubgoalResult describe(const SubgoalProblem& p, SubgoalObjective& obj, const SubgoalSolverConfig& cfg,
                       const Eigen::Matrix<double, 6, 1>& x_in, const SubgoalProblem* other = nullptr,
                       PoseTerms::Carrier* carrier = nullptr) {
  SubgoalResult r;
  r.x = x_in.cwiseMax(-1.0).cwiseMin(1.0);
  r.pose = obj.pose(r.x.data());
  obj.evaluate(r.x.data(), nullptr, &r.cost, INFINITY, carrier);
  r.ik_ms = obj.ik_seconds * 1e3;
  PoseTerms terms(p.ee_pose, p.keypoints, p.movable,
                  sample_collision_points(p.collision_points, cfg.max_collision_points), p.esdf,
                  other ? &other->ee_pose : nullptr, other ? &other->movable : nullptr);
  const Mat3 R = r.pose.rotation();
  r.subgoal_violations.assign(p.subgoal_constraints.size(), 0.0);
  r.path_violations.assign(p.path_constraints.size(), 0.0);
  terms.constraints(p.subgoal_constraints, R, r.pose.position, 0.0, r.subgoal_violations.data(), nullptr, nullptr,
                    nullptr, carrier);
  terms.constraints(p.path_constraints, R, r.pose.position, 0.0, r.path_violations.data(), nullptr, nullptr, nullptr,
                    carrier);
  if (p.esdf && terms.collision_local().rows() > 0) {  // else 0: nothing to collide
    r.max_penetration = -INFINITY;
    for (Eigen::Index i = 0; i < terms.collision_local().rows(); ++i)
      r.max_penetration =
          std::max(r.max_penetration, p.esdf->value(R * terms.collision_local().row(i).transpose() + r.pose.position));
  }

  std::ostringstream why;
  auto check = [&](const std::vector<double>& vals, const ConstraintList& cs, const char* kind) {
    for (std::size_t i = 0; i < vals.size(); ++i) {
      if (!std::isfinite(vals[i]))
        why << kind << " constraint " << cs[i]->name() << " is not finite; ";
      else if (vals[i] > cfg.constraint_tolerance)
        why << kind << " constraint " << cs[i]->name() << " violated by " << vals[i] << "; ";
    }
  };
  check(r.subgoal_violations, p.subgoal_constraints, "sub-goal");
  check(r.path_violations, p.path_constraints, "path");
  for (Eigen::Index i = 0; i < p.keypoints.rows(); ++i)
    if (!p.keypoints.row(i).allFinite()) {
      why << "keypoint " << i << " is not finite; ";
      break;
    }
  if (!r.cost.ik_success) why << "IK failed at the sub-goal; ";
  r.reason = why.str();
  if (!r.reason.empty()) r.reason.resize(r.reason.size() - 2);
  r.feasible = r.reason.empty();
  return r;
}

// The sub-goal solvers' optimisation over [−1, 1]^n from x0: global (dual annealing with local refinement, then
// the polish: config.hpp, PolishConfig) on a stage's first solve, SLSQP from the last solution otherwise.
template <class Objective_>
OptimizeResult minimize(Objective_& obj, const Eigen::VectorXd& x0, bool global, const SubgoalSolverConfig& cfg) {
  const Objective f = [&](const double* x, double* grad) { return obj.evaluate(x, grad); };
  const BoundedObjective bounded = [&](const double* x, double bound) {
    return obj.evaluate(x, nullptr, nullptr, bound);
  };
  const Eigen::VectorXd lo = -Eigen::VectorXd::Ones(x0.size()), hi = Eigen::VectorXd::Ones(x0.size());
  if (!global) return slsqp_minimize(f, x0, lo, hi, cfg.local);
  OptimizeResult o = dual_annealing(f, lo, hi, x0, cfg.annealing, &cfg.local, &bounded);
  if (cfg.polish.max_evaluations > 0 && obj.has_reset_term()) {
    obj.set_reset_gradient_step(cfg.polish.step);
    LocalSearchConfig polish;
    polish.max_evaluations = cfg.polish.max_evaluations;
    polish.ftol_abs = cfg.polish.ftol_abs;
    const OptimizeResult p = slsqp_minimize(f, o.x, lo, hi, polish);
    obj.set_reset_gradient_step(0.0);
    o.evaluations += p.evaluations;
    if (p.value < o.value && p.x.allFinite()) {  // its start is its first evaluation: never worse
      o.x = p.x;
      o.value = p.value;
    }
  }
  return o;
}

// The configuration of the refinement run from an infeasible solution (SubgoalSolverConfig::refine_constraint_factor).
SubgoalSolverConfig strict_config(const SubgoalSolverConfig& cfg) {
  SubgoalSolverConfig strict = cfg;
  strict.constraint_weight *= cfg.refine_constraint_factor;
  return strict;
}

}  // namespace

SubgoalResult SubgoalSolver::solve(const SubgoalProblem& p, bool from_scratch) {
  const auto t0 = Clock::now();
  SubgoalResult r;
  r.pose = p.ee_pose;
  r.x.setZero();
  if (const std::string bad = check_problem(p); !bad.empty()) {
    r.reason = bad;
    return r;
  }
  memo_.clear();  // another solve, another seed
  SubgoalObjective obj(p, cfg_, has_last_ ? &last_pose_ : nullptr, nullptr, &memo_);
  const bool global = from_scratch || !has_last_;
  const Eigen::VectorXd x0 = !global                    ? Eigen::VectorXd(last_x_)
                             : cfg_.paper_initial_guess ? Eigen::VectorXd(Eigen::VectorXd::Zero(6))
                                                        : Eigen::VectorXd(obj.normalise(p.ee_pose));
  OptimizeResult o = minimize(obj, x0, global, cfg_);
  r = describe(p, obj, cfg_, o.x);
  if (!r.feasible && cfg_.refine_constraint_factor > 1.0) {  // config.hpp, refine_constraint_factor
    const SubgoalSolverConfig strict = strict_config(cfg_);
    SubgoalObjective sobj(p, strict, has_last_ ? &last_pose_ : nullptr, nullptr, &memo_);
    const OptimizeResult s = minimize(sobj, r.x, false, strict);
    o.evaluations += s.evaluations;
    SubgoalResult rs = describe(p, obj, cfg_, s.x);
    if (rs.feasible) r = std::move(rs);
    r.ik_ms += sobj.ik_seconds * 1e3;
  }
  r.global = global;
  r.optimizer_message = o.message;
  r.evaluations = o.evaluations;
  if (r.feasible) {  // the reference caches only successful solutions
    has_last_ = true;
    last_x_ = r.x;
    last_pose_ = r.pose;
  }
  r.wall_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return r;
}

// ---- two arms ----

BimanualSubgoalObjective::BimanualSubgoalObjective(const SubgoalProblem& a, const SubgoalProblem& b,
                                                   const SubgoalSolverConfig& cfg, const math::Pose* previous_a,
                                                   const math::Pose* previous_b, std::array<IkMemo*, 2> memos)
    : cfg_(cfg), arms_{SubgoalObjective(a, cfg, previous_a, &b, memos[0]),
                       SubgoalObjective(b, cfg, previous_b, &a, memos[1])} {
  for (int k = 0; k < 2; ++k) {  // each arm's points: the centroid and the radius of a ball holding them all
    const math::Points3& q = arms_[std::size_t(k)].collision_local();
    centre_[k] = q.rows() > 0 ? Vec3(q.colwise().mean().transpose()) : Vec3::Zero();
    radius_[k] = 0.0;
    for (Eigen::Index i = 0; i < q.rows(); ++i)
      radius_[k] = std::max(radius_[k], (q.row(i).transpose() - centre_[k]).norm());
  }
  world_b_.resize(std::size_t(arms_[1].collision_local().rows()));
}

PoseTerms::Carrier BimanualSubgoalObjective::carrier(int k, const double* x) const {
  const math::Pose p = arms_[std::size_t(k)].pose(x + 6 * k);
  PoseTerms::Carrier c;
  c.R = p.rotation();
  c.t = p.position;
  return c;
}

double BimanualSubgoalObjective::self_collision(const double* x, double* grad, double* min_distance) const {
  const math::Pose pa = arms_[0].pose(x), pb = arms_[1].pose(x + 6);
  const Mat3 Ra = pa.rotation(), Rb = pb.rotation();
  const math::Points3& qa = arms_[0].collision_local();
  const math::Points3& qb = arms_[1].collision_local();
  const double m = cfg_.self_collision_margin;
  double cost = 0.0, closest = INFINITY;
  Vec3 ga_t = Vec3::Zero(), ga_b = Vec3::Zero(), gb_t = Vec3::Zero(), gb_b = Vec3::Zero();
  // A point of arm 0 farther than `reach` from the centre of arm 1's ball is farther than the margin from each of
  // arm 1's points (triangle inequality; 1 nm covers rounding): its pairs add exactly nothing and are skipped,
  // all of them when the balls are that far apart. min_distance needs every pair.
  const bool every_pair = min_distance != nullptr;
  const Vec3 cb = Rb * centre_[1] + pb.position;
  const double reach = m + radius_[1] + 1e-9;
  if (!every_pair && ((Ra * centre_[0] + pa.position) - cb).norm() >= reach + radius_[0])
    return cfg_.self_collision_weight * cost;
  for (Eigen::Index j = 0; j < qb.rows(); ++j) world_b_[std::size_t(j)] = Rb * qb.row(j).transpose() + pb.position;
  for (Eigen::Index i = 0; i < qa.rows(); ++i) {
    const Vec3 la = qa.row(i).transpose();
    const Vec3 wa = Ra * la + pa.position;
    if (!every_pair && (wa - cb).norm() >= reach) continue;
    for (Eigen::Index j = 0; j < qb.rows(); ++j) {
      const Vec3 d = wa - world_b_[std::size_t(j)];
      const double n = d.norm();
      closest = std::min(closest, n);
      if (n >= m) continue;
      cost += m - n;
      if (!grad || n < 1e-12) continue;
      const Vec3 u = d / n;  // ∂(m − n)/∂wa = −u, ∂/∂wb = +u
      ga_t -= u;
      ga_b -= la.cross(Ra.transpose() * u);
      gb_t += u;
      gb_b += Vec3(qb.row(j).transpose()).cross(Rb.transpose() * u);
    }
  }
  if (grad) {
    arms_[0].add_pose_gradient(x, cfg_.self_collision_weight * ga_t, cfg_.self_collision_weight * ga_b, grad);
    arms_[1].add_pose_gradient(x + 6, cfg_.self_collision_weight * gb_t, cfg_.self_collision_weight * gb_b, grad + 6);
  }
  if (min_distance) *min_distance = closest;
  return cfg_.self_collision_weight * cost;
}

double BimanualSubgoalObjective::evaluate(const double* x, double* grad, BimanualCost* cost, double bound) {
  BimanualCost c;
  // Each arm's constraints see the keypoints the other holds at the other's candidate pose.
  PoseTerms::Carrier by_a = carrier(0, x), by_b = carrier(1, x);
  const bool lazy = bound < INFINITY && !grad && !cost;  // lazy rejection, arm by arm (self-collision ≥ 0)
  const double a = arms_[0].evaluate(x, grad, lazy ? nullptr : &c.arms[0], lazy ? bound : INFINITY, &by_b);
  if (lazy && a >= bound) return a;
  const double b = arms_[1].evaluate(x + 6, grad ? grad + 6 : nullptr, lazy ? nullptr : &c.arms[1],
                                     lazy ? bound - a : INFINITY, &by_a);
  if (lazy && a + b >= bound && cfg_.self_collision_weight >= 0.0) return a + b;
  c.total = a + b;
  if (grad) {  // after both arms: each evaluate() writes its own six
    arms_[0].add_pose_gradient(x, by_a.g_t, by_a.g_body, grad);
    arms_[1].add_pose_gradient(x + 6, by_b.g_t, by_b.g_body, grad + 6);
  }
  c.self_collision = self_collision(x, grad, cost ? &c.min_distance : nullptr);
  c.total += c.self_collision;
  if (!std::isfinite(c.total)) c.total = kNonFiniteCost;
  if (cost) *cost = c;
  return c.total;
}

BimanualSubgoalSolver::BimanualSubgoalSolver(SubgoalSolverConfig cfg)
    : cfg_(std::move(cfg)), memos_{IkMemo(cfg_.annealing, cfg_.local), IkMemo(cfg_.annealing, cfg_.local)} {}

void BimanualSubgoalSolver::reset() { has_last_ = false; }

BimanualSubgoalResult BimanualSubgoalSolver::solve(const SubgoalProblem& a, const SubgoalProblem& b,
                                                   bool from_scratch) {
  const auto t0 = Clock::now();
  BimanualSubgoalResult r;
  const SubgoalProblem* problems[2] = {&a, &b};
  for (int k = 0; k < 2; ++k) {
    r.arms[k].pose = problems[k]->ee_pose;
    r.arms[k].x.setZero();
    if (const std::string bad = check_problem(*problems[k]); !bad.empty()) {
      r.reason = "arm " + std::to_string(k) + ": " + bad;
      return r;
    }
  }
  for (IkMemo& m : memos_) m.clear();
  BimanualSubgoalObjective obj(a, b, cfg_, has_last_ ? &last_pose_[0] : nullptr, has_last_ ? &last_pose_[1] : nullptr,
                               {&memos_[0], &memos_[1]});
  const bool global = from_scratch || !has_last_;
  Eigen::VectorXd x0(12);
  if (!global)
    x0 = last_x_;
  else if (cfg_.paper_initial_guess)
    x0.setZero();
  else
    x0 << obj.arm(0).normalise(a.ee_pose), obj.arm(1).normalise(b.ee_pose);
  OptimizeResult o = minimize(obj, x0, global, cfg_);
  // Both arms' results at x (clipped into the bounds) and whether together they are feasible.
  auto describe_both = [&](const Eigen::VectorXd& x_in, BimanualSubgoalResult& out) {
    const Eigen::VectorXd x = x_in.cwiseMax(-1.0).cwiseMin(1.0);
    for (int k = 0; k < 2; ++k) {
      PoseTerms::Carrier other = obj.carrier(1 - k, x.data());
      out.arms[k] = describe(*problems[k], obj.arm(k), cfg_, x.segment<6>(6 * k), problems[1 - k], &other);
    }
    out.self_collision = obj.self_collision(x.data(), nullptr, &out.min_distance);
    std::ostringstream why;
    for (int k = 0; k < 2; ++k)
      if (!out.arms[k].feasible) why << "arm " << k << ": " << out.arms[k].reason << "; ";
    if (out.min_distance < cfg_.self_collision_tolerance)
      why << "the arms' points come within " << out.min_distance << " m of each other; ";
    out.reason = why.str();
    if (!out.reason.empty()) out.reason.resize(out.reason.size() - 2);
    out.feasible = out.reason.empty();
    return x;
  };
  Eigen::VectorXd x = describe_both(o.x, r);
  if (!r.feasible && cfg_.refine_constraint_factor > 1.0) {  // config.hpp, refine_constraint_factor
    const SubgoalSolverConfig strict = strict_config(cfg_);
    BimanualSubgoalObjective sobj(a, b, strict, has_last_ ? &last_pose_[0] : nullptr,
                                  has_last_ ? &last_pose_[1] : nullptr, {&memos_[0], &memos_[1]});
    const OptimizeResult s = minimize(sobj, x, false, strict);
    o.evaluations += s.evaluations;
    BimanualSubgoalResult rs;
    const Eigen::VectorXd xs = describe_both(s.x, rs);
    if (rs.feasible) {
      r = std::move(rs);
      x = xs;
    }
  }
  r.global = global;
  r.evaluations = o.evaluations;
  r.optimizer_message = o.message;
  if (r.feasible) {
    has_last_ = true;
    last_x_ = x;
    last_pose_[0] = r.arms[0].pose;
    last_pose_[1] = r.arms[1].pose;
  }
  r.wall_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return r;
}

}  // namespace rekep::solve
