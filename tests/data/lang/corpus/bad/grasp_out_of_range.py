# keypoints: 4
# expect: 8: grasp_keypoints: stage 1 names keypoint 6, out of range
num_stages = 1

def stage1_subgoal_constraint1(end_effector, keypoints):
    return np.linalg.norm(end_effector - keypoints[1])

grasp_keypoints = [6]
release_keypoints = [-1]
