# expect: 6: syntax error: expected ':'
num_stages = 1

def stage1_subgoal_constraint1(end_effector, keypoints):
    return np.linalg.norm(end_effector - keypoints[0]) if True else 0
def stage1_subgoal_constraint2(end_effector, keypoints)
    return 0

grasp_keypoints = [0]
release_keypoints = [-1]
