// Knobs of the sub-goal (A.8) and path (A.9) solvers: every weight, margin, budget and tolerance, with the
// reference's values (subgoal_solver.py, path_solver.py, config.yaml) as defaults. Where the paper differs
// the paper's choice is an option; reference-behaviour.md §2–§3 lists the sources.
#pragma once

#include "config/fields.hpp"

namespace rekep::solve {

// How reachability enters the objective. `descents`: the reference's IK descent count (1 when solved from the
// seed … ik_max_descents on failure) plus the reset-posture regulariser; `none`: both dropped (the reference's
// "disable the reachability cost" advice, `--no-reachability`).
enum class Reachability { descents, none };

// The executed path the path solver returns. `spline`: the reference's (_process_path): the position and rotation
// splines through the control poses sampled at linear_interpolation_steps(start, goal) parameters, a count from
// the straight start–goal distance, so a path that detours gets samples far apart, and the controller moves
// straight between them. `dense_spline`: the same splines sampled so that consecutive samples are at most the
// dense step apart along the spline (arc length and turned angle). `polyline`: the path the objective checked,
// lerp/slerp between the control poses, sampled at the dense step.
enum class ExecutedPath { spline, dense_spline, polyline };

// How a warm path solve starts. `reference`: the previous solution's last n control poses (path_solver.py), so
// while the pose count stays the same the first pose can be one the arm has already passed, and the new path
// leads back to it. `shift`: the reference's, except where its first pose lies behind the new start along the
// previous solution: then that solution's rest past the point nearest the start, its n interior poses spaced
// evenly along it (model-predictive control's shifted warm start).
enum class WarmStart { reference, shift };

// Dual annealing (SciPy's generalised simulated annealing, Xiang et al. 1997) with SLSQP local searches.
struct AnnealingConfig {
  int max_evaluations = 5000;        // objective calls in one global solve (SciPy maxfun; local searches count)
  int max_iterations = 1000;         // global iterations (SciPy maxiter)
  double initial_temp = 5230.0;      // SciPy initial_temp
  double restart_temp_ratio = 2e-5;  // re-anneal when T < initial_temp · ratio
  double visit_param = 2.62;         // visiting-distribution parameter q_v
  double accept = -5.0;              // acceptance parameter q_a
  int seed = 0;                      // the generator is seeded per solve: same inputs, same result
  bool lazy_rejection = true;        // evaluate a candidate only until its cost makes its rejection certain
                                     // (the acceptance probability is exactly 0 past a threshold): same result,
                                     // fewer IK solves and ESDF lookups (optimize.hpp, BoundedObjective)
  bool reuse_local_searches = true;  // a local search from a point searched from before reuses that run's
                                     // result and evaluation count (the objective is a function of x alone)

  template <class V>
  void visit(V& v) {
    v("max_evaluations", max_evaluations, "objective calls in a global solve (scipy maxfun)", config::at_least(1));
    v("max_iterations", max_iterations, "global iterations (scipy maxiter)", config::at_least(1));
    v("initial_temp", initial_temp, "initial temperature", config::above(0.01).up_to(5e4));
    v("restart_temp_ratio", restart_temp_ratio, "re-annealing temperature ratio", config::above(0).below(1));
    v("visit", visit_param, "visiting distribution parameter", config::above(1).up_to(3));
    v("accept", accept, "acceptance distribution parameter", config::above(-1e4).up_to(-5));
    v("seed", seed, "random seed of the annealer", config::non_negative);
    v("lazy_rejection", lazy_rejection, "stop evaluating candidates once rejection is certain (same result)");
    v("reuse_local_searches", reuse_local_searches, "reuse a local search started from the same point (same result)");
  }
};

// NLopt LD_SLSQP, the Kraft algorithm SciPy's SLSQP wraps; gradients are analytic here.
struct LocalSearchConfig {
  int max_evaluations = 200;  // objective+gradient calls (stands in for SciPy's maxiter 200)
  double ftol_abs = 1e-6;     // SciPy's SLSQP `ftol` (absolute change of the objective)
  bool bounded = true;        // pass the [−1,1] bounds to the local search inside annealing (the reference
                              // does not: scipy drops them when minimizer_kwargs is given; its quirk 2)

  template <class V>
  void visit(V& v) {
    v("max_evaluations", max_evaluations, "SLSQP objective+gradient calls", config::at_least(1));
    v("ftol_abs", ftol_abs, "SLSQP absolute objective tolerance", config::positive);
    v("bounded", bounded, "bounds passed to the local search inside annealing (reference: no)");
  }
};

// After a sub-goal solve's dual annealing: one more SLSQP run from its best point in which the reset-posture
// term has a gradient too, by forward differences of the IK's answers (the other terms' gradients stay
// analytic). Not in the paper or the reference (whose SciPy finite differences do see the term). Why: the reset
// term follows the IK's joints smoothly within a branch, but the annealing's local searches treat it as constant
// (a difference at every SLSQP step would double their IK solves), so they stop where the pose terms alone
// balance, above what a long multi-start finds. The polish trades the reset term against the pose terms. Its
// ftol is tighter than the local searches' SciPy 1e-6 because the optimum sits on kinks of the constraint and
// collision hinges, where SLSQP's steps are small: at 1e-6 it can stop after its first iteration. About 6 IK
// solves per gradient; warm solves are not polished (their budget). Objectives and cost: docs/benchmarks.md.
struct PolishConfig {
  int max_evaluations = 100;  // objective calls (with or without gradient); 0: no polish (the reference)
  double ftol_abs = 1e-7;     // SLSQP absolute objective tolerance (1e-6 stops it early, above)
  double step = 1e-3;         // forward-difference step of the reset term, in normalised variables

  template <class V>
  void visit(V& v) {
    v("max_evaluations", max_evaluations, "objective calls of the polish after annealing (0 = off, the reference)",
      config::non_negative);
    v("ftol_abs", ftol_abs, "the polish's SLSQP absolute objective tolerance", config::positive);
    v("step", step, "forward-difference step of the reset-posture term (normalised variables)",
      config::above(0).up_to(1));
  }
};

struct SubgoalSolverConfig {
  AnnealingConfig annealing;
  LocalSearchConfig local;
  PolishConfig polish;                 // global solves with reachability only
  int max_collision_points = 60;       // farthest-point sampled down to this many
  double constraint_tolerance = 1e-4;  // a constraint counts as satisfied at ≤ this
  double collision_weight = 0.8;
  double collision_margin = 0.10;     // m, added to the ESDF value (inside positive)
  double init_pose_weight = 1.0;      // ‖p − p_ee‖ + init_pose_rot_weight · angle(R, R_ee)
  double init_pose_rot_weight = 1.5;  // m/rad
  double reachability_weight = 1.0;   // × number of IK descents
  int ik_max_descents = 20;           // cost of a failed IK
  // Descents added when the IK solves the pose only after a restart, not by descending from the current joints:
  // the arm would have to change IK branch (a joint-space swing of whatever the hand holds) to get there. Up to
  // ik_restart_cost / constraint_weight (5 cm at the defaults) of constraint violation is traded for staying on
  // the branch. 0 in the reference, whose Lula restarts from random joints, so a pose off the branch costs it
  // several descents; ours restart nearest the current joints (robot/panda_ik.hpp) and solve at the first, which
  // priced a branch change at one. pour_tea: the pour reached past joint 7's limit on the grasp's branch
  // (docs/benchmarks.md). Charged in grasp stages too: charged only while holding, the pen task lost seed 2.
  double ik_restart_cost = 10.0;
  double reset_weight = 0.2;   // × clip(‖q − q_reset‖ (wrist roll excluded), 0, reset_clip)
  double reset_clip = 3.0;     // rad; also the cost of a failed IK
  double grasp_weight = 10.0;  // grasp stages: × (1 − x_axis · (0, 0, −1))
  // Grasp stages: × (y_axis · object axis)², fingers closing across the object to grasp. Not in the reference
  // (OmniGibson's assisted grasp holds at any yaw; the paper takes grasps from a grasp detector): our stand-in
  // for the detector's choice of yaw. 0 = the reference's behaviour.
  double grasp_axis_weight = 5.0;
  double constraint_weight = 200.0;  // × Σ max(0, c) over sub-goal and path constraints
  // While the arm holds an object: × its tilt since the grasp (rad): the angle between the world's up and the up
  // it had when grasped, as the hand at the sub-goal carries it; turning about the vertical is free. Not in the
  // paper or the reference. Why: a program names only the freedoms its task needs (the tape's direction and
  // height, not its roll about its own axis; the book's top edge, not its lean; where the teapot's spout points,
  // not how far it leans sideways), and the reachability and reset terms chose what was left free, so objects
  // were set down rolled or leaning, and the teapot poured sideways (tape_box, stow_book, pour_tea variants;
  // docs/benchmarks.md). Objects rest upright on tables; this keeps them so where no constraint asks otherwise.
  // Tilt, not the whole rotation: a rotation prior trades yaw for roll wherever a program's direction uses a
  // point off the object's axis (the tape's dispenser top: a 100° yaw solved 15° rolled). One vector: an object
  // turned upright from lying (the pen) has its grasp-time up horizontal, so tipping about that vector is free;
  // the constraints that turned it hold it there. Sub-goals only: the path's poses are the path solver's.
  // 0 = off (the reference).
  double held_tilt_weight = 3.0;
  // A solution that misses the constraint tolerance gets one more SLSQP run from it with constraint_weight this
  // many times larger, kept when that makes it feasible. Not in the reference (1 = off). Why: constraints written
  // as squares or 1 − cos² (a VLM's usual "parallel", "along") have zero slope at their optimum, so the linear
  // terms beside them (init pose, held tilt, reset) hold them ~1e-4 violated at weight 200; the solution is
  // infeasible, is not kept as the warm start, and every iteration solves from scratch and lands elsewhere
  // (tape_box three_stages_hover_then_lay seed 2 turned the tape over; the same loop turned both hands in
  // pack_shoes seed 6, tasks/pack_shoes/task.yaml).
  double refine_constraint_factor = 100.0;
  double consistency_weight = 0.0;      // paper A.8: × distance to the previous solution (reference: absent)
  double consistency_rot_weight = 1.5;  // m/rad
  double self_collision_weight = 1.0;   // two arms: × Σ max(0, self_collision_margin − ‖a − b‖)
  // m. The points are the hand's surface (and a held object's) farthest-point sampled to max_collision_points,
  // about 3 cm apart on a Panda hand: two hands whose samples keep 5 cm apart can still overlap between them
  // (pen_two_arms seed 1 at 0.05, in a build where the arms collided physically: the hands met above the holder
  // and the left one stopped 4-6 cm short). 0.08 leaves the sampling's gap and about 5 cm.
  double self_collision_margin = 0.08;
  double self_collision_tolerance = 0.01;  // m, two arms' points closer than this make a solution infeasible
  double nonfinite_penalty = 1.0;          // a constraint returning NaN/inf counts as this violation
  Reachability reachability = Reachability::descents;
  bool paper_initial_guess = false;  // paper: x0 = centre of the bounds; reference: the current pose

  template <class V>
  void visit(V& v) {
    v("annealing", annealing, "dual annealing (first solve of a stage)");
    v("local", local, "SLSQP (warm solves and annealing's local searches)");
    v("polish", polish, "SLSQP after annealing with the reset term's gradient by finite differences");
    v("max_collision_points", max_collision_points, "collision points after farthest-point sampling",
      config::at_least(1));
    v("constraint_tolerance", constraint_tolerance, "constraint value counted as satisfied", config::non_negative);
    v("collision_weight", collision_weight, "scene collision weight", config::non_negative);
    v("collision_margin", collision_margin, "m, margin added to the ESDF", config::non_negative);
    v("init_pose_weight", init_pose_weight, "weight of the distance to the current pose", config::non_negative);
    v("init_pose_rot_weight", init_pose_rot_weight, "m/rad, rotation part of that distance", config::non_negative);
    v("reachability_weight", reachability_weight, "weight of the IK descent count", config::non_negative);
    v("ik_max_descents", ik_max_descents, "IK descent count charged on failure", config::at_least(1));
    v("ik_restart_cost", ik_restart_cost, "descents added when only a restart solves the IK (another branch)",
      config::non_negative);
    v("reset_weight", reset_weight, "weight of the reset-posture regulariser", config::non_negative);
    v("reset_clip", reset_clip, "rad, clip of the reset-posture distance", config::positive);
    v("grasp_weight", grasp_weight, "top-down approach preference in grasp stages", config::non_negative);
    v("grasp_axis_weight", grasp_axis_weight, "grasp stages: fingers closing across the object's axis (0 = reference)",
      config::non_negative);
    v("constraint_weight", constraint_weight, "weight of constraint violations", config::non_negative);
    v("held_tilt_weight", held_tilt_weight, "per rad of a held object's tilt since its grasp (0 = reference)",
      config::non_negative);
    v("refine_constraint_factor", refine_constraint_factor,
      "constraint weight factor of one more local run from an infeasible solution (1 = off, the reference)",
      config::at_least(1.0));
    v("consistency_weight", consistency_weight, "paper: distance to the previous solution", config::non_negative);
    v("consistency_rot_weight", consistency_rot_weight, "m/rad, rotation part of that distance", config::non_negative);
    v("self_collision_weight", self_collision_weight, "two arms: pairwise point-distance penalty",
      config::non_negative);
    v("self_collision_margin", self_collision_margin, "m, distance below which arm points collide",
      config::non_negative);
    v("self_collision_tolerance", self_collision_tolerance, "m, closest arm points a feasible solution allows",
      config::non_negative);
    v("nonfinite_penalty", nonfinite_penalty, "violation charged for a NaN/inf constraint value", config::positive);
    v("reachability", reachability, "reachability cost",
      config::Choices<Reachability>{{Reachability::descents, "descents"}, {Reachability::none, "none"}});
    v("paper_initial_guess", paper_initial_guess, "x0 = centre of the bounds (paper) instead of the current pose");
  }
};

struct PathSolverConfig {
  AnnealingConfig annealing;  // first solve: pure annealing (no local search), as the reference
  LocalSearchConfig local;
  bool global_local_search = false;  // the reference's path annealing runs no local search
  int max_collision_points = 60;
  double constraint_tolerance = 1e-4;
  double opt_pos_step_size = 0.20;  // m, control-point density
  double opt_rot_step_size = 0.78;  // rad
  int min_control_points = 3;       // including start and goal
  int max_control_points = 6;
  double opt_interpolate_pos_step_size = 0.02;  // m, dense checking step
  double opt_interpolate_rot_step_size = 0.10;  // rad
  double collision_weight = 0.5;
  double collision_margin = 0.20;        // m
  double collision_ignore_radius = 0.0;  // m, paper: 0.05 (skip samples this close to start/goal); reference: 0
  // Not in the reference (false): a collision point (hand or held object) within the margin of the scene at the
  // path's start or goal is charged only beyond the straight blend of its depths there, less how far it is from
  // the same blend of its positions there: max(0, d(p) − max(−margin, (1 − s)·d_start + s·d_goal − ‖p − p_s‖)),
  // p_s = (1 − s)·p_start + s·p_goal, s the sample's share of the path. Other points pay the margin, as in the
  // reference. Why: a motion in place near the scene paid the 0.20 m margin at every sample and was lifted off it
  // (pour_tea's teapot, tilted over the cup, rose 10–19 cm above its goal and tilted while far from the cup;
  // docs/benchmarks.md). A point that moves as its ends' blend does may stay as near the scene as they are; one
  // that strays gains at most what it strays (the ESDF changes no faster than the distance), so leaving the
  // motion's line for clearance stops paying, while straying nearer the scene pays twice. Depths alone (a blend
  // or the smaller of the two, tried) forgave a point near something else along the way: a pen grasped on the
  // table swept its holder over. Off by default: over seeds 0–49 it gave pen 47, pour_tea 48, recycle_can 44,
  // tape_box 48, stow_book 46 against 47, 49, 48, 49, 44 without (recycle_can's can arrives lower over the hole,
  // the release descent takes it to just over the rim, and let go there it catches), and pour_tea's four-stage
  // program 9/10 against 8/10 (docs/benchmarks.md).
  bool forgive_end_clearance = false;
  // Not in the reference: × Σ max(0, ESDF + penetration_clearance) over the same samples and points, a steep
  // term for points (hand and held object) inside the scene or within the clearance of it. The collision term's
  // 0.20 m margin charges a path through a thin wall about as much as one passing beside it; this one does not.
  // With the samples opt_interpolate_pos_step_size apart, a wall thicker than that step less twice the clearance
  // cannot be skipped between two samples (0.02 − 2 · 0.03 < 0: any wall). 0 = the reference (the default).
  // Within penetration_ramp of the start or the goal (end-effector distance), where the hand or the held object
  // is necessarily near what it grasps or is placed on, the clearance shrinks linearly to 0 at the end pose.
  double penetration_weight = 0.0;      // the reference's; the stow_book task asks for 20
  double penetration_clearance = 0.03;  // m
  double penetration_ramp = 0.0;        // m
  double length_weight = 4.0;
  double length_rot_weight = 1.0;    // m/rad
  double reachability_weight = 1.0;  // × IK descents per control point (start and goal included)
  int ik_max_descents = 20;
  double constraint_weight = 200.0;
  double consistency_weight = 0.0;      // paper A.9: × mean distance to the previous dense path
  double table_clearance_weight = 0.0;  // paper A.9: × Σ max(0, table_clearance − (z − table_z))
  double table_clearance = 0.0;         // m
  double table_z = 0.0;                 // m, world height of the table top
  // Two arms (paper A.9; the reference has one arm): × Σ max(0, margin − ‖p − q‖) over the pairs of this arm's
  // dense samples and the other arm's planned positions. End-effector points stand for the grippers, so the
  // margin is a gripper's width (the sub-goal's 5 cm is between the arms' collision points).
  double self_collision_weight = 1.0;
  double self_collision_margin = 0.10;  // m
  // Two arms' paths solved together (solve_paths_together, path.hpp): rounds of alternating solves, each arm
  // against the other's latest path (the first against the other's straight line); 1 = arm 0, then arm 1.
  int bimanual_rounds = 2;
  double warm_noise = 0.01;  // normalised std of the noise on poses appended to a warm start
  double nonfinite_penalty = 1.0;
  Reachability reachability = Reachability::descents;
  ExecutedPath executed_path = ExecutedPath::spline;  // the reference's; the stow_book task asks for polyline
  // Not the reference's: with it the hand went back and forth between two poses for 300 s in tape_box seeds 2
  // and 17 (each re-plan's path began by returning to the previous one's first pose; docs/benchmarks.md).
  WarmStart warm_start = WarmStart::shift;

  template <class V>
  void visit(V& v) {
    v("annealing", annealing, "dual annealing (first solve of a stage)");
    v("local", local, "SLSQP (warm solves)");
    v("global_local_search", global_local_search, "local searches inside the first (annealing) solve");
    v("max_collision_points", max_collision_points, "collision points after farthest-point sampling",
      config::at_least(1));
    v("constraint_tolerance", constraint_tolerance, "constraint value counted as satisfied", config::non_negative);
    v("opt_pos_step_size", opt_pos_step_size, "m, control-point spacing", config::positive);
    v("opt_rot_step_size", opt_rot_step_size, "rad, control-point spacing", config::positive);
    v("min_control_points", min_control_points, "control points, start and goal included (lower clip)",
      config::at_least(2));
    v("max_control_points", max_control_points, "control points, start and goal included (upper clip)",
      config::at_least(2));
    v("opt_interpolate_pos_step_size", opt_interpolate_pos_step_size, "m, dense sample step", config::positive);
    v("opt_interpolate_rot_step_size", opt_interpolate_rot_step_size, "rad, dense sample step", config::positive);
    v("collision_weight", collision_weight, "scene collision weight", config::non_negative);
    v("collision_margin", collision_margin, "m, margin added to the ESDF", config::non_negative);
    v("collision_ignore_radius", collision_ignore_radius, "m, samples this close to start/goal skip collision",
      config::non_negative);
    v("forgive_end_clearance", forgive_end_clearance,
      "points near the scene at an end charged only beyond the blend of their end depths less their stray");
    v("penetration_weight", penetration_weight,
      "weight of points inside the scene or within penetration_clearance of it (0 = reference)", config::non_negative);
    v("penetration_clearance", penetration_clearance, "m, distance from the scene the penetration term starts at",
      config::non_negative);
    v("penetration_ramp", penetration_ramp,
      "m, end-effector distance from start/goal over which that clearance "
      "grows from 0",
      config::non_negative);
    v("length_weight", length_weight, "path length weight", config::non_negative);
    v("length_rot_weight", length_rot_weight, "m/rad, rotation part of the length", config::non_negative);
    v("reachability_weight", reachability_weight, "weight of the IK descent count per control point",
      config::non_negative);
    v("ik_max_descents", ik_max_descents, "IK descent count charged on failure", config::at_least(1));
    v("constraint_weight", constraint_weight, "weight of path-constraint violations", config::non_negative);
    v("consistency_weight", consistency_weight, "paper: distance to the previous dense path", config::non_negative);
    v("table_clearance_weight", table_clearance_weight, "paper: table clearance weight", config::non_negative);
    v("table_clearance", table_clearance, "m, wanted height above the table", config::non_negative);
    v("table_z", table_z, "m, table top height (world)", config::finite);
    v("self_collision_weight", self_collision_weight, "two arms: weight of the path-vs-other-arm's-path term",
      config::non_negative);
    v("self_collision_margin", self_collision_margin, "m, end-effector distance below which the paths collide",
      config::non_negative);
    v("bimanual_rounds", bimanual_rounds, "two arms: rounds of alternating path solves (each vs the other's path)",
      config::at_least(1));
    v("warm_noise", warm_noise, "normalised std of noise on poses appended to a warm start", config::non_negative);
    v("nonfinite_penalty", nonfinite_penalty, "violation charged for a NaN/inf constraint value", config::positive);
    v("reachability", reachability, "reachability cost",
      config::Choices<Reachability>{{Reachability::descents, "descents"}, {Reachability::none, "none"}});
    v("executed_path", executed_path,
      "the path executed: the checked lerp/slerp segments (polyline), the splines through the control poses "
      "sampled densely along them (dense_spline), or at the start-goal distance's count (spline, the reference)",
      config::Choices<ExecutedPath>{{ExecutedPath::spline, "spline"},
                                    {ExecutedPath::dense_spline, "dense_spline"},
                                    {ExecutedPath::polyline, "polyline"}});
    v("warm_start", warm_start,
      "a warm solve starts from the previous control poses past the point nearest the start (shift) or from the "
      "last n of them (reference)",
      config::Choices<WarmStart>{{WarmStart::reference, "reference"}, {WarmStart::shift, "shift"}});
  }
  template <class C>
  void check(C& c) const {
    c.ordered("min_control_points", min_control_points, "max_control_points", max_control_points, true);
  }
};

}  // namespace rekep::solve
