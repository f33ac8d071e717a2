# expect: 5: exponent too large
num_stages = 1

def stage1_subgoal_constraint1(end_effector, keypoints):
    scale = 10 ** 10 ** 10
    return np.linalg.norm(end_effector - keypoints[0]) / scale

grasp_keypoints = [-1]
release_keypoints = [-1]
