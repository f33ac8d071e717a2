# keypoints: 5
# expect: 6: keypoint index 7 is out of range: 5 keypoints
num_stages = 1

def stage1_subgoal_constraint1(end_effector, keypoints):
    return np.linalg.norm(end_effector - keypoints[7])

grasp_keypoints = [-1]
release_keypoints = [-1]
