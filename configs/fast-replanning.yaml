# Faster re-planning than the reference's budgets, for users who re-plan at a high rate (pass it with
# `rekep run --config configs/fast-replanning.yaml`, or to `rekep eval`): a stage's first sub-goal and path solves
# get 1000 objective calls of dual annealing instead of the reference's 5000. Every cost term stays the
# reference's. configs/replan-50hz.yaml goes further (the paper's 30 collision points, closed-form IK restarts).
# The sub-goal polish after annealing (subgoal_solver.polish, on by default) is off: speed over the last fraction
# of a percent of a first solve's objective.
# Success rates and planning times with this preset: docs/benchmarks.md ("Presets in the loop").
subgoal_solver:
  polish:
    max_evaluations: 0
  annealing:
    max_evaluations: 1000
path_solver:
  annealing:
    max_evaluations: 1000
