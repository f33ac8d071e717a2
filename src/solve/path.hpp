// The path solver (paper A.9, reference path_solver.py; reference-behaviour.md §3): intermediate end-effector
// poses from the current pose to the sub-goal that keep the path constraints at every dense sample, avoid the
// scene and are short. Variables: N − 2 pose6 blocks, N = clip(steps(start, goal, 0.20 m, 0.78 rad), 3, 6),
// normalised to [−1, 1] as the sub-goal's. Dense samples: per segment max(⌈Δp/0.02⌉, ⌈Δθ/0.10⌉, 2) lerp/slerp
// poses, both ends included. The executed path: position + rotation splines (math/spline.hpp) through the
// control poses, sampled at the problem's dense steps.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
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
#include "solve/subgoal.hpp"
#include "solve/terms.hpp"

namespace rekep::solve {

struct PathProblem {
  math::Pose start;           // current end-effector pose (world)
  math::Pose goal;            // the sub-goal (world)
  Eigen::VectorXd joints;     // current joint positions (rad): the IK seed
  math::Points3 keypoints;    // K × 3 scene keypoints (world, m)
  std::vector<bool> movable;  // K flags: moves with the gripper
  ConstraintList path_constraints;
  const scene::Esdf* esdf = nullptr;
  math::Points3 collision_points;  // N × 3 world points at the start pose (FPS to the config's max)
  Eigen::Vector3d bounds_min = math::kReferenceBoundsMin;  // m, workspace
  Eigen::Vector3d bounds_max = math::kReferenceBoundsMax;
  const robot::InverseKinematics* ik = nullptr;  // null: no reachability term
  double dense_pos_step = 0.05;                  // m, executed path sampling (the agent's interpolate_pos_step_size)
  double dense_rot_step = 0.34;                  // rad
  // Two arms (paper A.9, "self-collision ... pairwise distance between the two sequences"): the other arm's
  // planned end-effector positions (world, m). Every interior dense sample pays self_collision_weight ×
  // Σ_q max(0, self_collision_margin − ‖p − q‖). Empty: no term (one arm, or the arm planned first).
  std::vector<math::Vec3> other_arm_path;
};

// The path problem from the state a sub-goal problem describes (its EE pose is the start) to `goal`: the same
// joints, keypoints, grasp state, path constraints, scene, collision points, workspace and IK (other_arm_path
// stays empty: the caller knows the other arm's plan).
PathProblem path_problem_to(const SubgoalProblem& from, const math::Pose& goal);

struct PathCost {
  double collision = 0, length = 0, reachability = 0, path_constraints = 0, consistency = 0, table_clearance = 0;
  double self_collision = 0;
  double penetration = 0;  // PathSolverConfig::penetration_weight's term
  double total = 0;
  int nonfinite = 0;
  int samples = 0;  // dense samples of this candidate
};

struct PathResult {
  std::vector<math::Pose> control;  // start, the N − 2 solved poses, goal
  std::vector<math::Pose> path;     // the executed path (splines), from start to goal
  // Per sample of `path`: the poses the motion passes between the previous sample and this one (world), on the
  // curve PathSolverConfig::executed_path names; all empty for `spline` (the reference: straight between them).
  std::vector<std::vector<math::Pose>> via;
  Eigen::VectorXd x;  // normalised variables (warm start of the next solve)
  PathCost cost;
  std::vector<double> max_violations;  // per path constraint, largest raw value over interior samples
  bool ik_success = true;              // every solved control pose reachable (true when no IK)
  bool feasible = false;               // every constraint ≤ tolerance at every interior sample
  std::string reason;
  bool global = false;
  int evaluations = 0;
  double wall_ms = 0;
  double ik_ms = 0;
  std::string optimizer_message;
};

// The path objective for `intermediate` free poses. Not thread-safe.
class PathObjective {
 public:
  // memo (may be null): reachability answers of this solve, by each intermediate pose's variables.
  PathObjective(const PathProblem& p, const PathSolverConfig& cfg, int intermediate,
                const std::vector<math::Vec3>* previous_dense = nullptr, IkMemo* memo = nullptr);
  int dimension() const { return 6 * n_; }
  // Value at x (6·intermediate, normalised); gradient when non-null; breakdown when non-null;
  // max_values (size #path constraints) receives each constraint's largest raw value over interior samples.
  // A finite `bound` (grad, cost and max_values null) makes it a BoundedObjective (optimize.hpp): it returns the
  // running sum once that reaches bound, sample by sample and before each IK solve (the terms are nonnegative).
  double evaluate(const double* x, double* grad, PathCost* cost = nullptr, double* max_values = nullptr,
                  double bound = INFINITY);
  std::vector<math::Pose> control(const double* x) const;  // start, intermediates, goal
  Eigen::VectorXd normalise(const math::Pose& p) const;    // one pose6 block, clipped to [−1, 1]
  std::vector<math::Vec3> dense_positions(const double* x) const;
  bool intermediates_reachable(const double* x) const;
  double ik_seconds = 0;

 private:
  const PathProblem& p_;
  const PathSolverConfig& cfg_;
  int n_;
  PoseTerms terms_;
  PoseBox box_;
  double fixed_reachability_ = 0;  // start and goal: constant, computed once
  bool nonnegative_ = true;        // every weight ≥ 0, so partial sums bound the total from below
  IkMemo* memo_;
  std::vector<math::Vec3> previous_;
  std::vector<double> values_;  // per-constraint scratch
  // forgive_end_clearance: the collision points within the margin of the scene at the start or the goal, each in
  // the start's end-effector frame with its world position and ESDF value at both ends (−margin at an end where it
  // is beyond the margin); the other points (start frame), summed against the margin as the reference's term.
  struct NearPoint {
    math::Vec3 local, at[2];
    double depth[2];
  };
  std::vector<NearPoint> near_;
  math::Points3 far_;
  // The collision sum of one sample pose with forgive_end_clearance, `along` the path (0 at the start, 1 at the
  // goal); gradients added as PoseTerms::collision's.
  double forgiving_collision(const math::Mat3& R, const math::Vec3& t, double along, math::Vec3* g_t,
                             math::Vec3* g_body) const;
  std::vector<math::Vec3> pos_, gp_, gd_;
  std::vector<math::Mat3> rot_, E_;
};

class PathSolver {
 public:
  explicit PathSolver(PathSolverConfig cfg = {});
  // from_scratch: dual annealing from the straight line; else SLSQP from the last successful solution (its last
  // poses, or its rest past the start: config().warm_start). Never throws on bad problem data: feasible = false
  // with a reason.
  PathResult solve(const PathProblem& p, bool from_scratch);
  void reset();  // forget the warm start and the previous dense path
  const PathSolverConfig& config() const { return cfg_; }
  // N of the reference: clip(linear_interpolation_steps(start, goal, opt steps), min, max) control poses.
  int control_points(const math::Pose& start, const math::Pose& goal) const;

 private:
  PathSolverConfig cfg_;
  IkMemo memo_;
  bool has_last_ = false;
  Eigen::VectorXd last_x_;
  std::vector<math::Pose> last_control_;  // start, intermediates, goal of the last feasible solve
  std::vector<math::Vec3> last_dense_;
  unsigned noise_calls_ = 0;
};

// Two arms' paths solved together (paper A.9, dual arm: "self-collision ... pairwise distance between the two
// sequences"), coupled through the self-collision term by alternating solves (block-coordinate descent): arm 0's
// path against arm 1's straight line start → goal, arm 1's against arm 0's solution, then each again against the
// other's newest path, for cfg.bimanual_rounds rounds or until the two paths keep the margin apart. Only the
// first solve of each arm may be from scratch; the later ones are warm starts from that arm's previous round.
// Each problem's other_arm_path is replaced by the other arm's planned positions (its start, its executed path).
struct BimanualPathResult {
  std::array<PathResult, 2> arms;
  double min_distance = INFINITY;  // m, closest pair of the two executed paths' samples (as sets, start included)
  int solves = 0;                  // path solves taken (2 per round at most)
  double wall_ms = 0;
};

// Closest distance between two sets of points (m); infinity when one is empty.
double min_pairwise_distance(const std::vector<math::Vec3>& a, const std::vector<math::Vec3>& b);
// The positions an arm's path occupies: its start and every executed (spline) sample.
std::vector<math::Vec3> path_positions(const math::Pose& start, const std::vector<math::Pose>& path);

BimanualPathResult solve_paths_together(std::array<PathSolver*, 2> solvers, std::array<PathProblem, 2> problems,
                                        bool from_scratch);

}  // namespace rekep::solve
