# The pen-in-holder task with two Pandas (the bimanual path: one 12-variable sub-goal solve with self-collision).
# The left arm does the pen task; the right arm, across the table, keeps its gripper beside the holder, so the
# two grippers meet above the holder in the last stage. Same scene, keypoints and criterion as tasks/pen.
# Read by sim::load_task (src/sim/task.hpp). Lengths in metres, angles in degrees where the key says _deg.
name: pen_two_arms
instruction: (bimanual) with the left arm, reorient the white pen and drop it upright into the black pen holder; keep the right gripper beside the holder
scene: ../pen/scene.xml       # the pen task's scene
program: program.md           # the cached VLM answer (the program's keypoints are `keypoints` below)
workspace:                    # the end-effector box; the table top lies just below its floor
  min: [-0.45, -0.45, 0.692]
  max: [0.10, 0.45, 1.20]
arms:
  - prefix: "left_"
    base: [-0.70, 0.0, 0.685] # Panda link0 on the table, facing +x (where the pen task's arm stands)
  - prefix: "right_"
    base: [0.25, 0.15, 0.685] # across the table, facing -x
    yaw_deg: 180
cameras:
  - {name: vlm, width: 640, height: 480}
  - {name: record, width: 640, height: 480}
  - {name: top, width: 640, height: 480}
vlm_camera: vlm
record_camera: record
objects:                      # free bodies of scene.xml; `eval` draws poses from the ranges (seeded)
  - name: pen
    pose_range: {x: [-0.32, -0.20], y: [-0.24, -0.10], yaw_deg: [-30, 30]}
  - name: holder
    pose_range: {x: [-0.28, -0.14], y: [0.10, 0.22], yaw_deg: [0, 0]}
min_object_separation: 0.20
keypoints:                    # the program's keypoints, in the objects' own frames
  - {object: pen, position: [0, 0, -0.07]}        # 0: tail end of the pen (grey cap)
  - {object: pen, position: [0, 0, 0.07]}         # 1: the end to grasp
  - {object: holder, position: [0, 0, 0.008]}     # 2: centre of the holder's bottom
  - {object: holder, position: [0.053, 0, 0.11]}  # 3-6: rim points at 90 degrees (mean = rim centre)
  - {object: holder, position: [0, 0.053, 0.11]}
  - {object: holder, position: [-0.053, 0, 0.11]}
  - {object: holder, position: [0, -0.053, 0.11]}
success:                      # pen upright in the holder, released
  object: pen
  axis: [0, 0, 1]             # pen axis, pen frame
  ends: [[0, 0, -0.07], [0, 0, 0.07]]
  max_tilt_deg: 15
  container: holder
  opening_radius: 0.05        # holder inner radius, about the holder's z axis
  bottom_height: 0.008        # holder frame z of the bottom's top face
  rim_height: 0.11
  released: true
config:                       # this task's settings over the defaults (a user's --config file goes over these)
  keypoint_proposer:
    min_dist_bt_keypoints: 0.04  # m; the reference's 0.06 merges the 14 cm pen's candidates into one mark,
                                 # 0.04 keeps one at each end, which the program's constraints need
  path_solver:                # the pen task's denser control poses (why: tasks/pen/task.yaml)
    opt_pos_step_size: 0.12
    opt_rot_step_size: 0.45
