"""Drive the simulator from Python (as a notebook would): reset the pen task with a seed, move the gripper,
save a camera frame, then run the task's cached program through ReKep's loop and print its summary.
    python3 drive_sim.py [OUT_FOLDER]"""
import os
import sys
import tempfile

import numpy as np

import rekep

out = sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="rekep_drive_")
env = rekep.Env("pen")
env.reset(seed=1)
obs = env.observe()
print("annotated keypoints (world, m):\n", np.round(env.annotated_keypoints(), 3))
target = obs["arms"][0]["ee_pose"].copy()
target[:3] += [0.0, 0.0, 0.05]
report = env.step(target, precise=True)
print(f"moved up 5 cm: reached {report['reached']}, error {report['position_error'] * 1000:.1f} mm, "
      f"t = {env.time:.2f} s")
frame = env.capture()[0]
np.save(os.path.join(out, f"{frame['camera']}_rgb.npy"), frame["rgb"])
print(f"camera {frame['camera']}: {frame['rgb'].shape} rgb, depth {np.nanmin(frame['depth']):.2f} m nearest")

config = os.path.join(out, "short.yaml")
with open(config, "w") as f:
    f.write("main:\n  max_iterations: 3\n")    # a short demonstration run; drop it for the whole task
summary = rekep.run_trial("pen", config_file=config, seed=1, out=os.path.join(out, "run"))
print({k: summary[k] for k in ("completed", "success", "stages_visited", "iterations", "sim_s", "out")})
