# expect: 2: num_stages must be an integer literal
num_stages = 2.5

def stage1_subgoal_constraint1(end_effector, keypoints):
    return np.linalg.norm(end_effector - keypoints[0])

grasp_keypoints = [0, -1]
release_keypoints = [-1, 0]
