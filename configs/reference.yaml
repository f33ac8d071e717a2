# The reference's behaviour: every default of the project that departs from the authors' released code turned
# off (docs/departures.md lists each, why it is on by default, its measured effect and its key).
#   rekep run --config configs/reference.yaml        rekep eval --task pen --trials 50 --config configs/reference.yaml
# A user's --config goes over a task's own `config` (tasks/<name>/task.yaml), so this file also puts back the
# reference's path control-pose spacing that the pen task makes denser.
# What cannot be turned off: the project's IK (the reference runs Lula's CCD + BFGS), the A.2 controller in
# MuJoCo (the reference drives OmniGibson), analytic gradients (the reference's SciPy uses finite differences).
main:
  subgoal_recheck_tolerance: 0       # no re-check of the sub-goal constraints before a stage ends
  release_descent: 0                 # release where the sub-goal left the gripper, no descent first
subgoal_solver:
  grasp_axis_weight: 0               # no preference for fingers across the object's axis
  ik_restart_cost: 0                 # a pose only an IK restart reaches costs its descents, nothing more
  held_tilt_weight: 0                # a held object's tilt since its grasp costs nothing
  refine_constraint_factor: 1        # no second local run from a solution just outside the tolerance
  polish:
    max_evaluations: 0               # no SLSQP polish with the reset term's gradient after annealing
  local:
    bounded: false                   # annealing's local searches without the [-1, 1] bounds (scipy's quirk)
path_solver:
  opt_pos_step_size: 0.20            # m between control poses (the pen task asks for 0.12)
  opt_rot_step_size: 0.78            # rad (the pen task asks for 0.45)
  warm_start: reference              # a warm path solve starts from the last solution's last n control poses
ik:
  closed_form_failure_test: false    # a failed seed descent always gets its numeric restarts
env:
  reconfigure_via_reset: false       # an IK branch change goes straight across in joint space
