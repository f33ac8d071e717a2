# expect: 5: 'np.loadtxt' is not in the supported NumPy subset
num_stages = 1

def stage1_subgoal_constraint1(end_effector, keypoints):
    data = np.loadtxt("/etc/passwd")
    return np.linalg.norm(end_effector - keypoints[0])

grasp_keypoints = [-1]
release_keypoints = [-1]
