# Re-planning the pen demo at about 50 Hz (`rekep run --config configs/replan-50hz.yaml`; README, "Faster
# re-planning"): planning p95 17.5-18.5 ms per iteration on the 2-core VM in a slow phase, 20.6-31 ms in its slowest
# (the defaults 63-64 and 73-103 ms then), with the IK's earlier damping; with ik.error_damping 0.1 (2026-12-17)
# 29-36 ms in the slowest phase against 27-34 ms for the earlier damping, interleaved. Beyond
# configs/fast-replanning.yaml's smaller budgets it
# leaves the reference's cost terms in two places, both measured:
# - 30 collision points per solve instead of the reference's 60 (farthest-point sampled): the paper's count
#   (appendix A.8, "a maximum of 30 points"); the collision sums are most of a path solve's time;
# - the reachability cost's IK restarts in closed form (robot::PandaClosedForm over bands of joint 7) instead of
#   numeric descents: a pose that needs restarts or fails costs ~20x less to answer, which is most of stage 2's
#   first sub-goal solve (the reorientation) at small budgets.
# And the path's first solve gets 500 objective calls (a stage's sub-goal 1000, as the other preset).
# Measured on the 2-core VM, 2026-12-17 (rekep eval --jobs 2, seeds 0-79 / 0-29): pen 80/80, disturbed 30/30,
# pen_two_arms 29/30 (one pen left 18.5 deg off vertical; 30/30 with either other configuration).
# Without the sub-goal polish after annealing (subgoal_solver.polish, on by default since 2026-12-17): speed over
# the last fraction of a percent of a first solve's objective; the figures above were measured without it.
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
