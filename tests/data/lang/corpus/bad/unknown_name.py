# expect: 5: name 'target_point' is not defined
num_stages = 1

def stage1_subgoal_constraint1(end_effector, keypoints):
    return np.linalg.norm(end_effector - target_point)

grasp_keypoints = [-1]
release_keypoints = [-1]
