"""Solve one sub-goal and the path to it with the reference's call signatures (SubgoalSolver.solve,
PathSolver.solve): reach 5 cm above keypoint 1 while the grasped tool tip (keypoint 2) stays below the gripper."""
import numpy as np

import rekep

program = rekep.parse_answer('''
num_stages = 1
grasp_keypoints = [-1]
release_keypoints = [-1]

def stage1_subgoal_constraint1(end_effector, keypoints):
    return np.linalg.norm(end_effector - (keypoints[0] + np.array([0, 0, 0.05]))) - 0.01

def stage1_path_constraint1(end_effector, keypoints):
    return keypoints[1][2] - end_effector[2]
''', keypoints=2, file="example")

bounds_min, bounds_max = np.array([0.1, -0.4, 0.05]), np.array([0.8, 0.4, 0.8])
ee_pose = np.array([0.4, 0.0, 0.4, 1.0, 0.0, 0.0, 0.0])                  # pose7: x y z qx qy qz qw
keypoints = np.array([ee_pose[:3], [0.45, 0.05, 0.3], [0.4, 0.0, 0.35]])    # row 0: the end-effector
movable = np.array([True, False, True])                                   # the tool tip moves with the gripper
sdf = np.full((20, 20, 20), -1.0)                                         # free space on linspace(bounds)
collision_points = ee_pose[None, :3]
joints = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])         # the Panda's reset posture

subgoal_solver = rekep.SubgoalSolver(bounds_min, bounds_max)              # our Panda IK at the origin
path_solver = rekep.PathSolver(bounds_min, bounds_max)
goal, info = subgoal_solver.solve(ee_pose, keypoints, movable, program.subgoal_constraints(1),
                                  program.path_constraints(1), sdf, collision_points, False, joints, True)
print(f"sub-goal {np.round(goal, 3)}: objective {info['objective']:.4f}, feasible {info['feasible']}, "
      f"{info['solve_ms']:.1f} ms in C++, {info['call_ms']:.1f} ms for the call")
path, pinfo = path_solver.solve(ee_pose, goal, keypoints, movable, program.path_constraints(1), sdf,
                                collision_points, joints, True)
print(f"path: {len(path)} poses (the last is the goal), {len(pinfo['path'])} dense, feasible {pinfo['feasible']}")
assert info["feasible"] and pinfo["feasible"]
