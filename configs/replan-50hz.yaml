# Re-planning the pen demo at about 50 Hz (`rekep run --config configs/replan-50hz.yaml`, or to `rekep eval`).
# Beyond configs/fast-replanning.yaml's smaller budgets it leaves the reference's cost terms in two places:
# - 30 collision points per solve instead of the reference's 60 (farthest-point sampled): the paper's count
#   (appendix A.8, "a maximum of 30 points"); the collision sums are most of a path solve's time;
# - the reachability cost's IK restarts in closed form (robot::PandaClosedForm over bands of joint 7) instead of
#   numeric descents: a pose that needs restarts or fails is answered far more cheaply, and such poses are most of
#   stage 2's first sub-goal solve (the reorientation) at small budgets.
# And the path's first solve gets 500 objective calls (a stage's sub-goal 1000, as the other preset).
# The sub-goal polish after annealing (subgoal_solver.polish, on by default) is off: speed over the last fraction
# of a percent of a first solve's objective.
# Success rates and planning times with this preset: docs/benchmarks.md ("Planning time in the demo",
# "Presets in the loop").
subgoal_solver:
  polish:
    max_evaluations: 0
  annealing:
    max_evaluations: 1000
  max_collision_points: 30
path_solver:
  annealing:
    max_evaluations: 500
  max_collision_points: 30
ik:
  closed_form_reachability: true
