# A test task for the success condition kinds (tests/sim/test_conditions.cpp); not a benchmark task.
name: conditions
instruction: put the block in the tray
scene: scene.xml
workspace: {min: [-0.45, -0.45, 0.692], max: [0.10, 0.45, 1.20]}
arms:
  - base: [-0.70, 0.0, 0.685]
cameras:
  - {name: top, width: 64, height: 48}
vlm_camera: top
record_camera: top
objects:
  - name: block
  - name: tray
success:
  - name: block_in_tray
    kind: inside_region
    object: block
    points: [[0.04, 0, 0], [-0.04, 0, 0]]  # the block's ends, block frame
    frame: tray
    min: [-0.08, -0.08, 0.0]
    max: [0.08, 0.08, 0.06]
    released: true
  - name: tray_still
    kind: not_disturbed
    bodies: [tray]
    max_displacement: 0.01
    max_rotation_deg: 5
    max_contact_force: 5
  - name: beads_in_tray
    kind: particles_in
    particles: bead
    frame: tray
    min: [-0.08, -0.08, 0.0]
    max: [0.08, 0.08, 0.06]
    min_fraction: 0.6
  - name: block_along_x
    kind: aligned
    object: block
    points: [[-0.04, 0, 0], [0.04, 0, 0]]
    frame: tray
    line_point: [0, 0, 0.03]
    line_direction: [1, 0, 0]
    max_distance: 0.02
    max_angle_deg: 10
  - name: block_flat
    kind: upright
    object: block
    axis: [0, 0, 1]
    max_tilt_deg: 20
    frame: tray
    near_radius: 0.12
