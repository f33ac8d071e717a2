// Frozen solver problems as files (issue 9): the format of ../shared/bench/pen-problems/problems.json, the
// reference's inputs at the first iteration of each stage. Conventions are the reference's (docs/conventions.md):
// pose7 xyzw, keypoints with the end-effector as row 0, ESDF inside positive on the interpolator's grid
// linspace(min, max, n) per axis, 0 outside.
#pragma once

#include <string>
#include <vector>

#include "math/pose.hpp"
#include "math/sampling.hpp"
#include "lang/program.hpp"
#include "robot/ik.hpp"
#include "scene/esdf.hpp"
#include "solve/path.hpp"
#include "solve/subgoal.hpp"

namespace rekep::solve {

struct ProblemCase {
  std::string name;           // the key in "cases", e.g. "stage1"
  int stage = 1;              // 1-based
  int program_stage = 1;      // 1-based stage of the constraint program to use
  math::Pose ee_pose;         // current end-effector pose (world)
  Eigen::VectorXd joints;     // rad
  math::Points3 keypoints;    // K × 3 scene keypoints (the file's rows 1 …)
  std::vector<bool> movable;  // K flags (the file's mask without its end-effector entry)
  bool grasp_stage = false;
  math::Points3 collision_points;  // the file's collision_points_fps60 (else collision_points)
  std::vector<std::string> grasped_objects;
  std::vector<char> held;  // K: keypoint's object is grasped (for get_grasping_cost_by_keypoint_idx)
  scene::Esdf esdf;
};

struct ProblemSet {
  Eigen::Vector3d bounds_min, bounds_max;  // m, workspace
  math::Pose robot_base;                   // world pose of the arm's base (robot.base_pose; identity if absent)
  std::vector<ProblemCase> cases;          // in the file's order (sorted by name)
};

// Reads DIR/problems.json and each case's SDF (DIR/<sdf_file>, or DIR/<sdf_file>.gz). Throws
// std::runtime_error naming the file, the key and what was wrong (missing file, wrong size, shape mismatch).
ProblemSet load_problems(const std::string& dir);

// The case as the reference's solvers receive it: the program's sub-goal and path constraints of the case's
// program_stage (bound to the case's grasp state), its ESDF, collision points and bounds. `ik` may be null (no
// reachability). The set and the case must outlive the problem (it points at the case's ESDF).
SubgoalProblem subgoal_problem(const ProblemSet& set, const ProblemCase& c, const lang::Program& program,
                               const robot::InverseKinematics* ik);
// The path from the case's current pose to `goal` under the same stage's path constraints.
PathProblem path_problem(const ProblemSet& set, const ProblemCase& c, const lang::Program& program,
                         const robot::InverseKinematics* ik, const math::Pose& goal);

}  // namespace rekep::solve
