// The sub-goal solver (paper A.8, reference subgoal_solver.py; reference-behaviour.md §2): the end-effector
// pose that satisfies the stage's sub-goal constraints (and its path constraints), avoids the scene, stays
// reachable and close to the current pose. Variables: pose6 [x y z rx ry rz] (Euler "xyz" extrinsic),
// normalised to [−1, 1] over the workspace × [−π, π]³. First solve: dual annealing + SLSQP; later: SLSQP from
// the last successful solution.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <utility>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "math/bounds.hpp"
#include "math/pose.hpp"
#include "math/sampling.hpp"
#include "robot/ik.hpp"
#include "scene/esdf.hpp"
#include "solve/config.hpp"
#include "solve/constraint.hpp"
#include "solve/pose_box.hpp"
#include "solve/terms.hpp"

namespace rekep::solve {

struct SubgoalProblem {
  math::Pose ee_pose;         // current end-effector pose (world)
  Eigen::VectorXd joints;     // current joint positions (rad): the IK seed
  math::Points3 keypoints;    // K × 3 scene keypoints (world, m), without the end-effector row
  std::vector<bool> movable;  // K flags: the keypoint's object is grasped and moves with the gripper
  bool grasp_stage = false;   // adds the top-down approach preference
  // Grasp stages: the principal axis (world, unit) of the object to grasp near the grasp point, e.g. from its
  // keypoints; the fingers should close across it (closing axis EE +y ⟂ axis). Zero: unknown, no term.
  math::Vec3 grasp_axis = math::Vec3::Zero();
  // While the arm holds an object: the end-effector orientation (world) when it grasped it, the anchor of the
  // held-tilt term (SubgoalSolverConfig::held_tilt_weight). Unset: nothing held, no term.
  std::optional<math::Mat3> grasp_rotation;
  ConstraintList subgoal_constraints;
  ConstraintList path_constraints;    // also imposed at the sub-goal, as the reference
  const scene::Esdf* esdf = nullptr;  // null: no scene collision term
  math::Points3 collision_points;     // N × 3 world points of gripper + grasped object (FPS to the config's max)
  Eigen::Vector3d bounds_min = math::kReferenceBoundsMin;  // m, workspace (world)
  Eigen::Vector3d bounds_max = math::kReferenceBoundsMax;
  const robot::InverseKinematics* ik = nullptr;  // null: no reachability terms
};

struct SubgoalCost {
  double collision = 0, init_pose = 0, reachability = 0, reset = 0, grasp = 0, grasp_axis = 0, held_tilt = 0;
  double subgoal_constraints = 0, path_constraints = 0, consistency = 0;
  double total = 0;
  bool ik_success = true;  // true when reachability is off
  int nonfinite = 0;       // constraint evaluations that returned NaN/inf
  // The weighted terms above by name (total excluded): the run log's and the benchmark's breakdown.
  std::vector<std::pair<const char*, double>> named() const;
};

struct SubgoalResult {
  math::Pose pose;                         // the sub-goal (world); the caller applies any pre-grasp offset
  Eigen::Matrix<double, 6, 1> x;           // normalised variables (the warm start of the next solve)
  SubgoalCost cost;                        // weighted terms at the solution
  std::vector<double> subgoal_violations;  // raw c_i at the solution, one per sub-goal constraint
  std::vector<double> path_violations;
  double max_penetration = 0;  // m, largest ESDF value over the collision points (> 0: inside)
  bool feasible = false;       // constraints ≤ tolerance, finite, IK success
  std::string reason;          // why not feasible ("" when feasible)
  bool global = false;         // dual annealing was run (first solve)
  int evaluations = 0;         // objective calls (the budget's, reused local searches and polish included)
  double wall_ms = 0;
  double ik_ms = 0;  // of which in IK
  std::string optimizer_message;
};

// The objective on normalised variables, for the solver and for benchmarks/tests. Holds the centred points,
// workspace buffers and the previous solution (consistency term). Not thread-safe.
class SubgoalObjective {
 public:
  // other_arm (two arms): the other arm's problem, whose held keypoints this arm's constraints see carried by
  // the other arm's candidate pose (evaluate's `other`). memo (may be null): reachability answers of this solve.
  SubgoalObjective(const SubgoalProblem& p, const SubgoalSolverConfig& cfg, const math::Pose* previous = nullptr,
                   const SubgoalProblem* other_arm = nullptr, IkMemo* memo = nullptr);
  static constexpr int dimension = 6;
  // Value at x (6, normalised); gradient (6) when non-null; breakdown when non-null. Never throws, never NaN.
  // A finite `bound` (grad and cost null) makes it a BoundedObjective (optimize.hpp): once the terms summed so
  // far reach bound it returns that partial sum, before the IK (the terms are nonnegative).
  // `other`: the other arm's candidate pose for the keypoints it holds; the gradient w.r.t. it is added there.
  double evaluate(const double* x, double* grad, SubgoalCost* cost = nullptr, double bound = INFINITY,
                  PoseTerms::Carrier* other = nullptr);
  math::Pose pose(const double* x) const;                            // the candidate pose of x
  Eigen::Matrix<double, 6, 1> normalise(const math::Pose& p) const;  // clipped into [−1, 1]
  double ik_seconds = 0;                                             // accumulated time in IK
  int ik_calls = 0;  // IK solves (a pose met before is answered from memory)
  // h > 0: evaluate's gradient also carries the reset-posture term's, by a forward difference of step h per
  // variable (the IK at x + h·e_i; backward where that answer needs another descent count; 0 where neither
  // matches) — the polish (config.hpp, PolishConfig). 0 (the default): that term has no gradient.
  void set_reset_gradient_step(double h) { reset_step_ = h; }
  bool has_reset_term() const {  // an IK, reachability on and a nonzero reset weight
    return p_.ik && cfg_.reachability == Reachability::descents && cfg_.reset_weight != 0.0;
  }
  // Adds to grad (6) the gradient w.r.t. x of a term whose gradient at pose(x) is g_t (position, 1/m·unit) and
  // g_body (body-frame rotation R ← R Exp(δ)): how coupled terms (two arms) reach the variables.
  void add_pose_gradient(const double* x, const math::Vec3& g_t, const math::Vec3& g_body, double* grad) const;
  // The collision points (FPS-sampled) in the current EE frame: they follow a candidate pose rigidly.
  const math::Points3& collision_local() const { return terms_.collision_local(); }

 private:
  void add_gradient(const math::Mat3& E, const math::Vec3& g_t, const math::Vec3& g_body, double* grad) const;
  double reset_cost(const IkMemo::Answer& a) const {  // the weighted reset-posture term of an IK answer
    return cfg_.reset_weight * std::clamp(a.reset_distance, 0.0, cfg_.reset_clip);
  }
  // ∂(reset term)/∂x (6) into grad at x, whose IK answer succeeded after `restarts` with weighted term `reset`.
  void reset_gradient(const double* x, int restarts, double reset, double* grad);
  const SubgoalProblem& p_;
  const SubgoalSolverConfig& cfg_;
  PoseTerms terms_;
  PoseBox box_;
  math::Mat3 R_ee_;
  bool has_previous_ = false;
  math::Pose previous_;
  math::Mat3 R_prev_;
  std::optional<math::Vec3> held_up_;  // the held object's up at its grasp in the EE frame (R_graspᵀ z), if held
  bool nonnegative_ = true;            // every weight ≥ 0, so partial sums bound the total from below
  IkMemo* memo_;
  double reset_step_ = 0.0;
};

class SubgoalSolver {
 public:
  explicit SubgoalSolver(SubgoalSolverConfig cfg = {});
  // from_scratch (first iteration of a stage): global solve. Otherwise SLSQP from the last successful solution,
  // or global if there is none. Never throws on bad problem data: returns feasible = false with a reason.
  SubgoalResult solve(const SubgoalProblem& p, bool from_scratch);
  void reset();  // forget the warm start and the consistency anchor (stage change, backtrack)
  const SubgoalSolverConfig& config() const { return cfg_; }

 private:
  SubgoalSolverConfig cfg_;
  IkMemo memo_;
  bool has_last_ = false;
  Eigen::Matrix<double, 6, 1> last_x_;
  math::Pose last_pose_;
};

// Two arms solved together (paper A.8: two end-effector poses, 12 variables, normalised as above): each arm's
// objective plus self-collision over the pairwise distances of the two arms' collision point sets (gripper and
// held object, each following its arm's candidate pose):
//     self_collision_weight · Σ_i Σ_j max(0, self_collision_margin − ‖a_i − b_j‖).
// Each arm's problem carries its own constraints, grasp state and movable keypoints; keypoints held by one arm
// that the other's constraints read follow the holding arm's candidate pose (gradient included), as a single
// arm's held keypoints follow its own. x = [arm 0's 6 | arm 1's 6].
struct BimanualCost {
  std::array<SubgoalCost, 2> arms;
  double self_collision = 0;  // weighted
  double min_distance = 0;    // m, closest pair of the two arms' points
  double total = 0;
};

class BimanualSubgoalObjective {
 public:
  BimanualSubgoalObjective(const SubgoalProblem& a, const SubgoalProblem& b, const SubgoalSolverConfig& cfg,
                           const math::Pose* previous_a = nullptr, const math::Pose* previous_b = nullptr,
                           std::array<IkMemo*, 2> memos = {});
  static constexpr int dimension = 12;
  // Never throws, never NaN. `bound` as SubgoalObjective::evaluate.
  double evaluate(const double* x, double* grad, BimanualCost* cost = nullptr, double bound = INFINITY);
  // The weighted self-collision term alone; adds its gradient to grad (12) when non-null. Pairs farther apart
  // than the margin are skipped unless min_distance (the closest pair's distance, m) is asked for.
  double self_collision(const double* x, double* grad, double* min_distance = nullptr) const;
  SubgoalObjective& arm(int k) { return arms_[std::size_t(k)]; }
  // Arm k's candidate pose at x (12) as the other arm's constraints see it.
  PoseTerms::Carrier carrier(int k, const double* x) const;
  void set_reset_gradient_step(double h) {  // both arms' (each arm's reset term reads its own six variables)
    for (SubgoalObjective& a : arms_) a.set_reset_gradient_step(h);
  }
  bool has_reset_term() const { return arms_[0].has_reset_term() || arms_[1].has_reset_term(); }

 private:
  const SubgoalSolverConfig& cfg_;
  std::array<SubgoalObjective, 2> arms_;
  std::array<math::Vec3, 2> centre_;         // per arm: its collision points' centroid (its EE frame)
  std::array<double, 2> radius_{};           // and the largest distance of a point from it (m)
  mutable std::vector<math::Vec3> world_b_;  // arm 1's points at the candidate (self_collision's scratch: one
                                             // objective per thread)
};

struct BimanualSubgoalResult {
  std::array<SubgoalResult, 2> arms;  // per arm: pose, breakdown, violations, feasibility of its own terms
  double self_collision = 0;          // weighted term at the solution
  double min_distance = 0;            // m, closest pair of the arms' points at the solution
  bool feasible = false;              // both arms feasible and min_distance ≥ self_collision_tolerance
  std::string reason;
  bool global = false;
  int evaluations = 0;
  double wall_ms = 0;
  std::string optimizer_message;
};

class BimanualSubgoalSolver {
 public:
  explicit BimanualSubgoalSolver(SubgoalSolverConfig cfg = {});
  // As SubgoalSolver::solve, for both arms at once (dual annealing over 12 variables, then SLSQP warm starts).
  BimanualSubgoalResult solve(const SubgoalProblem& a, const SubgoalProblem& b, bool from_scratch);
  void reset();

 private:
  SubgoalSolverConfig cfg_;
  std::array<IkMemo, 2> memos_;
  bool has_last_ = false;
  Eigen::VectorXd last_x_;
  math::Pose last_pose_[2];
};

// The reference's collision points: farthest-point sampled to `max_points` when there are more.
math::Points3 sample_collision_points(const math::Points3& points, int max_points);

}  // namespace rekep::solve
