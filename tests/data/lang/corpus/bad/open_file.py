# expect: 5: 'open' is not allowed
num_stages = 1

def stage1_subgoal_constraint1(end_effector, keypoints):
    f = open("/tmp/x", "w")
    return np.linalg.norm(end_effector - keypoints[0])

grasp_keypoints = [-1]
release_keypoints = [-1]
