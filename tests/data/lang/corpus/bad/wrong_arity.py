# expect: 4: exactly two parameters
num_stages = 1

def stage1_subgoal_constraint1(end_effector):
    return np.linalg.norm(end_effector)

grasp_keypoints = [-1]
release_keypoints = [-1]
