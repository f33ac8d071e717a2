# keypoints: 4
# expect: 8: mean of an empty array
num_stages = 1

def stage1_subgoal_constraint1(end_effector, keypoints):
    """The height of the gripper above the mean height of no points."""
    offsets = end_effector[2:] - end_effector[2]
    return end_effector[2] - np.mean(offsets[1:])

grasp_keypoints = [-1]
release_keypoints = [-1]
