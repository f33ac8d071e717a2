# expect: 10: one [left, right] pair per stage
num_stages = 1

def left_stage1_subgoal_constraint1(end_effector, keypoints):
    return np.linalg.norm(end_effector - keypoints[0])

def right_stage1_subgoal_constraint1(end_effector, keypoints):
    return np.linalg.norm(end_effector - keypoints[1])

grasp_keypoints = [0]
release_keypoints = [[-1, -1]]
