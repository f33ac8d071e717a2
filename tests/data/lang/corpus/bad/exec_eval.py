# expect: 5: 'eval' is not allowed
num_stages = 1

def stage1_subgoal_constraint1(end_effector, keypoints):
    return eval("np.linalg.norm(end_effector - keypoints[0])")

grasp_keypoints = [-1]
release_keypoints = [-1]
