// Solve one sub-goal and the path to it for a Panda: the gripper must reach 5 cm above keypoint 0 while
// keeping keypoint 1 (a grasped tool tip) below itself. No scene (no ESDF), our Panda IK for reachability.
#include <iostream>
#include <memory>

#include "lang/program.hpp"
#include "robot/panda_ik.hpp"
#include "solve/lang_constraint.hpp"
#include "solve/path.hpp"
#include "solve/subgoal.hpp"

int main() {
  using namespace rekep;
  const lang::Program program = lang::parse_answer(R"(
num_stages = 1
grasp_keypoints = [-1]
release_keypoints = [-1]

def stage1_subgoal_constraint1(end_effector, keypoints):
    return np.linalg.norm(end_effector - (keypoints[0] + np.array([0, 0, 0.05]))) - 0.01

def stage1_path_constraint1(end_effector, keypoints):
    return keypoints[1][2] - end_effector[2]
)",
                                                   2, "example");
  const robot::PandaIk ik;  // base at the world origin
  solve::SubgoalProblem p;
  p.ee_pose = math::Pose::from_pose7((math::Pose7() << 0.4, 0.0, 0.4, 1, 0, 0, 0).finished());
  p.joints = ik.reset_posture();
  p.keypoints = math::Points3(2, 3);
  p.keypoints << 0.45, 0.05, 0.3,  // the target point
      0.4, 0.0, 0.35;              // the tool tip under the gripper, moving with it
  p.movable = {false, true};
  const std::vector<char> held{0, 1};
  p.subgoal_constraints = solve::stage_constraints(program, 0, false, held);
  p.path_constraints = solve::stage_constraints(program, 0, true, held);
  p.collision_points = math::Points3::Zero(1, 3);
  p.bounds_min = {0.1, -0.4, 0.05};
  p.bounds_max = {0.8, 0.4, 0.8};
  p.ik = &ik;
  solve::SubgoalSolver subgoal;
  const solve::SubgoalResult r = subgoal.solve(p, /*from_scratch=*/true);
  std::cout << "sub-goal " << r.pose.pose7().transpose() << "\n  objective " << r.cost.total << ", feasible "
            << r.feasible << " " << r.reason << ", " << r.evaluations << " evaluations, " << r.wall_ms << " ms\n";
  solve::PathSolver path;
  const solve::PathResult pr = path.solve(solve::path_problem_to(p, r.pose), true);
  std::cout << "path: " << pr.control.size() << " control poses, " << pr.path.size() << " dense poses, objective "
            << pr.cost.total << ", feasible " << pr.feasible << ", " << pr.wall_ms << " ms\n";
  return r.feasible && pr.feasible ? 0 : 1;
}
