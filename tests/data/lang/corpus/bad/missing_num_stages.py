# expect: 1: missing `num_stages
def stage1_subgoal_constraint1(end_effector, keypoints):
    return np.linalg.norm(end_effector - keypoints[0])

grasp_keypoints = [0]
release_keypoints = [-1]
