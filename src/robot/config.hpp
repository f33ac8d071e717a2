// Settings of the inverse kinematics (section `ik` of rekep::Config). Tolerances are the reference's
// (ik_solver.py: 0.01 m, 0.05 rad; 20 descents = the seed plus 19 restarts). The descent's own settings are the
// project's (the reference runs Lula's CCD + BFGS).
// error_damping and max_step: the Levenberg–Marquardt step is damped by w·½|e|² (w = error_damping) and bounded
// to max_step rad a joint. Heavier damping or a smaller bound (the earlier 1 and 0.4 rad) make descents toward
// far targets crawl. A stronger null-space pull than nullspace_gain keeps solutions nearer the reset posture but
// stops descents short of tight tolerances (Ik.SolvesFromANearbySeedAtTightTolerances).
// closed_form_failure_test (the solvers' reachability cost only, not the controller's IK): after a target's seed
// descent fails, the numeric restarts run only if PandaClosedForm solves the target at one of the 57 joint-7
// angles of the restart bands; otherwise the target counts as failed at once. Where the restarts run, the answer
// is theirs. The price: a target the restarts would solve only within the tolerances, with no exact solution at
// those angles, counts as unreachable.
// Figures for these settings (iterations, time, success in the loop): docs/benchmarks.md.
#pragma once

#include "config/fields.hpp"

namespace rekep::robot {

struct IkConfig {
  double position_tolerance = 0.01;       // m, success when |p_target − p(q)| ≤ this ...
  double orientation_tolerance = 0.05;    // rad, ... and the rotation distance ≤ this
  int max_iterations = 30;                // damped least-squares iterations per descent (fewer if it stalls)
  int num_restarts = 19;                  // descents after the seed's, from fixed pseudo-random joints
  double orientation_weight = 0.3;        // m/rad, weight of the rotation error against the position error
  double damping = 1e-3;                  // Levenberg–Marquardt damping floor (added to the error-based one)
  double error_damping = 0.1;             // weight w of the error-based damping w·½|e|² (Sugihara's W_E = w·I)
  double nullspace_gain = 0.05;           // pull toward the reset posture in the task's null space, at the first
                                          // iteration of a descent; it decays as 1 / (1 + iteration)
  double max_step = 1.0;                  // rad, largest joint change of one iteration
  int sampling_seed = 123456;             // seed of the restart joints (Lula's default)
  bool closed_form_reachability = false;  // the solvers' reachability restarts in closed form (PandaClosedForm)
                                          // over bands of joint 7 instead of numeric descents (PandaIk)
  bool closed_form_failure_test = true;   // the solvers' reachability: after a failed seed descent, numeric
                                          // restarts only if the closed form solves the target at some joint-7
                                          // angle of those bands (else a failure)

  template <class V>
  void visit(V& v) {
    v("position_tolerance", position_tolerance, "m, position error accepted as success", config::positive);
    v("orientation_tolerance", orientation_tolerance, "rad, rotation error accepted as success", config::positive);
    v("max_iterations", max_iterations, "iterations per descent", config::at_least(1));
    v("num_restarts", num_restarts, "descents after the seed's (fixed pseudo-random starts)", config::non_negative);
    v("orientation_weight", orientation_weight, "m/rad, rotation error weight in the least squares",
      config::non_negative);
    v("damping", damping, "damping floor of the least squares", config::positive);
    v("error_damping", error_damping, "weight of the error-based damping (1/2)|e|^2 of the least squares",
      config::non_negative);
    v("nullspace_gain", nullspace_gain, "pull toward the reset posture in the null space, per iteration",
      config::non_negative);
    v("max_step", max_step, "rad, largest joint change of one iteration", config::positive);
    v("sampling_seed", sampling_seed, "seed of the restart joints", config::non_negative);
    v("closed_form_reachability", closed_form_reachability,
      "reachability restarts by the closed-form IK over bands of joint 7 (false: numeric descents)");
    v("closed_form_failure_test", closed_form_failure_test,
      "reachability: no numeric restarts for a target the closed-form IK solves at no joint-7 angle of the bands");
  }
};

}  // namespace rekep::robot
