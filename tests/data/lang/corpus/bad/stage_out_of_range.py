# expect: 7: function for stage 3 but num_stages = 2
num_stages = 2

def stage1_subgoal_constraint1(end_effector, keypoints):
    return np.linalg.norm(end_effector - keypoints[0])

def stage3_subgoal_constraint1(end_effector, keypoints):
    return np.linalg.norm(keypoints[1] - keypoints[0])

grasp_keypoints = [0, -1]
release_keypoints = [-1, 0]
