# expect: 4: must return a scalar cost
num_stages = 1

def stage1_subgoal_constraint1(end_effector, keypoints):
    return end_effector - keypoints[0]

grasp_keypoints = [-1]
release_keypoints = [-1]
