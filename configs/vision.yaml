# The loop from cameras alone (`rekep run --config configs/vision.yaml`, or to `rekep eval`): keypoints from the
# rigid-object tracker (depth ICP per rigid group, the end-effector's motion for a held object, re-acquisition of
# lost objects; perception/rigid_tracker.hpp) and the collision ESDF fused from the depth cameras. The simulator's
# keypoints are only measured against (the run log's "track" events, summary.json's "tracking").
# Figures: docs/benchmarks.md ("Vision loop"), docs/perception.md.
main:
  keypoint_source: tracker
  esdf_source: fused
keypoint_tracker:
  method: rigid
