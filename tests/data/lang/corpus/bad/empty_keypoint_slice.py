# keypoints: 3
# expect: 7: slice keypoints[3:7] is out of range: 3 keypoints
num_stages = 1

def stage1_subgoal_constraint1(end_effector, keypoints):
    """The gripper at the centre of keypoints 3 to 6, of which the scene has none."""
    return np.linalg.norm(end_effector - np.mean(keypoints[3:7], axis=0))

grasp_keypoints = [-1]
release_keypoints = [-1]
