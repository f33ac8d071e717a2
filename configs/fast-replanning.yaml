# Faster re-planning than the reference's budgets, for users who re-plan at a high rate (pass it with
# `rekep run --config configs/fast-replanning.yaml`, or to `rekep eval`). A stage's first sub-goal and path solves
# get 1000 objective calls of dual annealing instead of the reference's 5000, and the reachability cost's IK
# restarts are solved in closed form (robot::PandaClosedForm) instead of by numeric descents.
# Measured on the 2-core VM, 2026-12-15 (README, "Faster re-planning"): pen 80/80 on seeds 0-79, disturbed 29/30,
# pen_two_arms 30/30; the demo's planning p50 9-11 ms / p95 67-86 ms against 48 / 160 ms with the defaults.
subgoal_solver:
  annealing:
    max_evaluations: 1000
path_solver:
  annealing:
    max_evaluations: 1000
ik:
  closed_form_reachability: true
