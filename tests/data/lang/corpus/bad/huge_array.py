# expect: 5: exceeds the limit of 4096
num_stages = 1

def stage1_subgoal_constraint1(end_effector, keypoints):
    big = np.zeros(1000000)
    return np.linalg.norm(end_effector - keypoints[0]) + np.sum(big)

grasp_keypoints = [-1]
release_keypoints = [-1]
