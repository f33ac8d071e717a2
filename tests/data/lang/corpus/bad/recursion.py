# expect: 7: recursive call to 'dist' is not allowed
num_stages = 1

def dist(keypoints, n):
    if n == 0:
        return 0.0
    return dist(keypoints, n - 1) + np.linalg.norm(keypoints[n] - keypoints[0])

def stage1_subgoal_constraint1(end_effector, keypoints):
    return dist(keypoints, 3)

grasp_keypoints = [-1]
release_keypoints = [-1]
