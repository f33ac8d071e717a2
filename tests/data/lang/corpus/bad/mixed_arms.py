# expect: 1: mixes single-arm
num_stages = 1

def stage1_subgoal_constraint1(end_effector, keypoints):
    return np.linalg.norm(end_effector - keypoints[0])

def right_stage1_subgoal_constraint1(end_effector, keypoints):
    return np.linalg.norm(end_effector - keypoints[1])

grasp_keypoints = [[0, 1]]
release_keypoints = [[-1, -1]]
