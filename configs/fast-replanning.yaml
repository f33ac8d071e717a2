# Faster re-planning than the reference's budgets, for users who re-plan at a high rate (pass it with
# `rekep run --config configs/fast-replanning.yaml`, or to `rekep eval`): a stage's first sub-goal and path solves
# get 1000 objective calls of dual annealing instead of the reference's 5000.
# Measured on the 2-core VM, 2026-12-15 evening (README, "Faster re-planning"): pen 80/80 on seeds 0-79,
# disturbed 30/30, pen_two_arms 30/30, as with the defaults; the median over trials of each trial's planning p95
# 50 ms against 102 ms with the defaults (two arms 75 against 186 ms). configs/replan-50hz.yaml goes further (the
# paper's 30 collision points, closed-form IK restarts): demo planning p95 about 20 ms.
# Without the sub-goal polish after annealing (subgoal_solver.polish, on by default since 2026-12-17): speed over
# the last fraction of a percent of a first solve's objective; the figures above were measured without it.
subgoal_solver:
  polish:
    max_evaluations: 0
  annealing:
    max_evaluations: 1000
path_solver:
  annealing:
    max_evaluations: 1000
