# Stow book (paper A.4.1): grasp a book standing on a side table and stow it upright in the 15 cm gap among the
# books on a shelf, without pushing the shelf or the placed books. Two stages. Read by sim::load_task
# (src/sim/task.hpp). Lengths in metres, angles in degrees where the key says _deg.
# STATUS (2026-12-23, evening): seeds 0-49 44/50 (`rekep eval --task stow_book --trials 50`), seeds 0-9 9/10,
# disturbed 10/10, the variant programs of tests/data/programs/stow_book 10/10 and 8/10, with the loop's held-tilt
# term (the book's lean, which no program here constrains, now stays as grasped; docs/benchmarks.md, "Seeds 0-49
# after the held-object tilt"); most failures left are IK branch changes with the book held. Before it: 45/50,
# 10/10, 10/10, variants 9/10 and 6/10 (docs/benchmarks.md, "Seeds 0-49 after the branch-change cost"), with the
# paper's consistency term (config below). Before that (2026-12-18):
# 8/10, disturbed 8/10, variants 5/10 and 2/10. Failures then, from the logs (docs/benchmarks.md, section Tasks):
# - seeds 4 and 7: the path climbs over the shelf's back (the end-effector up to 8 cm behind the back board) and
#   comes down diagonally towards the gap; the held book's back end lands on the back board (80-180 N) and the
#   controller's last targets are not reached. Near the goal the book is 8 mm from the back board, so the
#   penetration term (below) pays there whatever the path, and does not steer the last stretch.
# - the book let go 5-18 deg tilted about its top edge (disturbed seed 3, the variants): the hand rolls while
#   carrying and no program can constrain that roll (every keypoint lies on the top edge); it leans 30-37 deg
#   against a placed book. three_stages_lift_lower: the wrist turns 52-70 deg over in the 45 cm lift and the
#   forearm hits the side wall while lowering.
# What this round changed (general options, off by default, on here; docs/departures.md): before it, 7/10 (fails 2,
# 4, 7): seeds 2 and 7 the book's lower edge cut the side wall shelf_side_ny in the path's last segment, between
# two spline samples 18 cm apart (the reference samples the spline at the start-goal distance's count, 5 cm
# steps, and the path had detoured), with the book's bottom below the wall's top. Now (a) the arm moves along
# the segments the path cost checked, at its 2 cm steps (path_solver.executed_path: polyline); (b) a steep cost
# on points within 3 cm of the scene (path_solver.penetration_weight 100): the 0.20 m collision margin alone
# charged a path through the 1.2 cm wall about as much as one over it; (c) control poses 0.12 m apart (as the pen
# task): with the reference's 0.20 m the 0.4 m carry got one intermediate pose, and up-over-down needs two.
# Seed 2 passes now and seed 7 fails on the back board instead of the side wall; (a) alone and (a) with (b) at
# weight 20 without (c) left both failing; (a)+(b)+(c) at weight 20: 7/10 (fails 4, 5 on the back board, 9 leaning).
# Tried and reverted this round: (d) a release approach in the loop (the path ending above the sub-goal where the
# held book keeps 5 cm from the scene, 26-27 cm up, then straight down to the sub-goal): 4/10: the path to the
# raised point still crosses the side wall low (penetration cost 86-115 accepted by the annealing), and the
# shelf, knocked, fails the sub-goal re-check; (e) the penetration clearance shrinking to 0 within 10 cm of the
# start and goal: 6/10. Earlier rounds tried side walls only as tall as the tallest placed book (5/10) and a
# release path ending 10-20 cm over the sub-goal without (a) (2/10: the controller cut the spline's corners).
# path_solver.collision_weight (the 0.20 m margin term) swept over this config: 0.1 gives 10/10, disturbed 4/10,
# variants 7/10 and 6/10; 0.25 gives 5/10 and 4/10 disturbed; the default 0.5 is kept (docs/benchmarks.md).
# Not yet understood: why the annealing accepts paths low over the side wall or behind the back board when one
# over the middle of the shelf costs only a little more length; the next thing to look at is the reachability
# term (IK descents) of high intermediate poses, and the 0.20 m margin term's pull away from the shelf.
# Stand-ins: a one-level shelf, open at the top (a top board would leave no room above the books for a top-down
# placing motion at the Panda's reach), its placed books fixed to it (bodies of the shelf's subtree), so what the
# robot must not push is the shelf object: its displacement and the contact force of the arm and the held book
# on any of its geoms, measured at every physics step. The book stands (a 3 cm book lying flat is 14 cm across,
# wider than the Panda hand's 8 cm opening). Its keypoints lie on its top edge: their principal axis is the
# book's depth, so the loop's grasp-axis term (solve::SubgoalProblem::grasp_axis) closes the fingers across its
# thickness; with one at the bottom the axis would be vertical and leave the closing direction free.
# Figures: docs/benchmarks.md, section Tasks.
name: stow_book
instruction: put the red book from the side table into the gap among the books on the shelf, standing upright, without bumping the shelf or the other books
scene: scene.xml              # generated by gen_scene.py
program: program.md           # written for the project from the task's overlay (not a VLM's answer)
workspace:                    # the end-effector box; the table top lies just below its floor
  min: [-0.45, -0.45, 0.692]
  max: [0.10, 0.45, 1.20]
arms:
  - prefix: ""
    base: [-0.70, 0.0, 0.685] # Panda link0 on the table, facing +x
cameras:
  - {name: vlm, width: 640, height: 480}
  - {name: record, width: 640, height: 480}
  - {name: top, width: 640, height: 480}
vlm_camera: vlm
record_camera: record
objects:                      # free bodies of scene.xml; `eval` draws poses from the ranges (seeded)
  - name: book                # on the side table (0.28 m square, centred at -0.30, -0.24)
    pose_range: {x: [-0.36, -0.24], y: [-0.30, -0.18], yaw_deg: [-30, 30]}
  - name: shelf               # its open front towards the arm (-x)
    pose_range: {x: [-0.22, -0.14], y: [0.14, 0.24], yaw_deg: [-20, 20]}
min_object_separation: 0.30
keypoints:                    # the program's keypoints, in the objects' own frames
  - {object: book, position: [-0.07, 0, 0.10]}            # 0: top of the book's spine (towards the arm)
  - {object: book, position: [0, 0, 0.10]}                # 1: middle of the book's top edge
  - {object: book, position: [0.07, 0, 0.10]}             # 2: back end of the top edge
  - {object: shelf, position: [0, 0, 0.015]}              # 3: shelf board, middle of the gap
  - {object: shelf, position: [0.073, 0, 0.12]}           # 4: shelf back, middle of the gap
  - {object: shelf, position: [-0.005, -0.095, 0.173]}    # 5: top of the placed book left of the gap
  - {object: shelf, position: [-0.005, 0.092, 0.181]}     # 6: top of the placed book right of the gap
success:
  - name: book_in_gap         # the book's corners inside the gap, released
    kind: inside_region
    object: book
    points: [[0.07, 0.015, 0.1], [0.07, -0.015, 0.1], [-0.07, 0.015, 0.1], [-0.07, -0.015, 0.1],
             [0.07, 0.015, -0.1], [0.07, -0.015, -0.1], [-0.07, 0.015, -0.1], [-0.07, -0.015, -0.1]]
    frame: shelf
    min: [-0.09, -0.075, 0.0]
    max: [0.073, 0.075, 0.26]
    released: true
  - name: book_standing       # standing in the gap: its vertical axis within 10 deg of upright, near the gap's middle
    kind: aligned
    object: book
    points: [[0, 0, -0.1], [0, 0, 0.1]]
    frame: shelf
    line_point: [0, 0, 0.1]
    line_direction: [0, 0, 1]
    max_distance: 0.07
    max_angle_deg: 10
  - name: shelf_untouched     # the arm and the held book never push the shelf or its books
    kind: not_disturbed
    bodies: [shelf]
    max_displacement: 0.01
    max_rotation_deg: 3
    max_contact_force: 20
disturbance_choice: one_per_trial  # as the paper's trials: one of the set below, drawn from the seed
disturbances:                 # a human's hand moving things
  - stage: 1                  # while approaching the book: slide it across the side table and turn it
    object: book
    start_s: 0.5
    duration_s: 0.8
    waypoints:
      - {offset: [0.05, -0.04, 0], yaw_deg: 25}
  - stage: 2                  # while carrying: take the book out of the gripper and stand it back on the side table
    object: book
    require_grasped: true
    release: true
    start_s: 0.4
    duration_s: 0.6
    waypoints:
      - {position: [-0.28, -0.22, 0.8655], euler_deg: [0, 0, -15]}
  - stage: 2                  # while carrying: push the shelf along the table
    object: shelf
    start_s: 0.5
    duration_s: 0.5
    waypoints:
      - {offset: [0.0, 0.05, 0], yaw_deg: 10}
config:                       # this task's settings over the defaults (a user's --config file goes over these)
  path_solver:
    executed_path: polyline   # the arm moves along the lerp/slerp segments the path cost checked (via poses at
                              # its 2 cm steps), not straight between spline samples up to 18 cm apart
    penetration_weight: 100   # a steep cost for the hand or the held book within 3 cm of the scene: the 0.20 m
    penetration_clearance: 0.03  # collision margin alone charges a path through the 1.2 cm side wall about as
                              # much as one over it
    opt_pos_step_size: 0.12   # denser control poses (as the pen task): with the reference's 0.20 m the 0.4 m
    opt_rot_step_size: 0.45   # carry gets one intermediate pose, and up, over the wall and down needs two
  subgoal_solver:
    consistency_weight: 3.0   # the paper's A.8 consistency (distance to the previous sub-goal; the reference has
                              # none): the program leaves the book's roll about its top edge free, and a re-plan
                              # mid-carry, its init-pose term pulling toward the hand's tilt there (36-89 deg),
                              # moved the sub-goal from 3-8 deg to 12-22 deg off vertical; let go so, the book
                              # leaned 29-39 deg on a placed book (10 of seeds 0-49). Seeds 0-49 37/50 -> 45/50.
