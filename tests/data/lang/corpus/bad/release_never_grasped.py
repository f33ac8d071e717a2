# expect: 11: releases keypoint 3, which is not grasped
num_stages = 2

def stage1_subgoal_constraint1(end_effector, keypoints):
    return np.linalg.norm(end_effector - keypoints[1])

def stage2_subgoal_constraint1(end_effector, keypoints):
    return np.linalg.norm(keypoints[1] - keypoints[2])

grasp_keypoints = [1, -1]
release_keypoints = [-1, 3]
