# expect: 6: while loops are not allowed
num_stages = 1

def stage1_subgoal_constraint1(end_effector, keypoints):
    d = np.linalg.norm(end_effector - keypoints[0])
    while d > 0:
        d = d - 0.1
    return d

grasp_keypoints = [-1]
release_keypoints = [-1]
