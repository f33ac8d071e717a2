// Settings of the closed loop (Algorithm 1): the reference's `main` section of config.yaml, same defaults.
#pragma once

#include <Eigen/Core>

#include "config/fields.hpp"
#include "math/bounds.hpp"

namespace rekep::agent {

// When a stage ends: the reference advances once the planned path is executed; the paper (Algorithm 1, line 7)
// once the end-effector is within `subgoal_epsilon` of the sub-goal.
enum class StageAdvance { path_exhausted, near_subgoal };
// Where observed keypoints and the ESDF come from (agent::PerceivedEnvironment): the environment's own answer
// (the simulator's ground truth, as the reference in simulation) or the paper's vision over its cameras.
enum class KeypointSource { ground_truth, tracker };
enum class EsdfSource { ground_truth, fused };

struct AgentConfig {
  double interpolate_pos_step_size = 0.05;                 // m, dense path step (reference _process_path)
  double interpolate_rot_step_size = 0.34;                 // rad, dense path step
  double grasp_depth = 0.10;                               // m, forward motion along the approach axis while closing
  double constraint_tolerance = 0.10;                      // path-constraint value above which the loop backtracks
  Eigen::Vector3d bounds_min = math::kReferenceBoundsMin;  // m, workspace (world frame); tasks override
  Eigen::Vector3d bounds_max = math::kReferenceBoundsMax;  // m
  double sdf_voxel_size = 0.01;                            // m
  int action_steps_per_iter = 5;                           // m of Algorithm 1: actions executed between re-plans
  int seed = 0;
  StageAdvance stage_advance = StageAdvance::path_exhausted;
  double subgoal_epsilon = 0.02;  // m, for stage_advance = near_subgoal (paper's ε; not given there)
  // Before a stage ends, its sub-goal constraints are evaluated again on a fresh observation (at the sub-goal
  // end-effector position: in grasp stages, the pre-grasp standoff ahead); if one exceeds this the world moved
  // during the last actions (a disturbance) and the loop re-plans instead, at most subgoal_recheck_max times a
  // stage. The loop re-plans the same way when the path's last action re-configured the arm and missed its target
  // (recycle_can: the branch change ran out of time and left the can 2 cm off the hole, under this tolerance).
  // Not in the reference, which ends a stage once its path is executed; <= 0 turns both off.
  double subgoal_recheck_tolerance = 0.03;
  int subgoal_recheck_max = 3;
  // Budgets that end a run which cannot finish (not in the reference, which loops until done).
  int max_iterations = 300;  // loop iterations in one run
  double max_time = 300.0;   // s of environment time in one run
  double final_sleep = 2.0;  // s waited after the last stage (the reference: 2 s)
  // Faults of the world that no re-plan mends end a run with their reason at once instead of at a budget: the
  // robot not moving while every action misses its target for this many iterations in a row (a frozen or
  // blocked arm), and a grasp stage's keypoint farther than grasp_reach_margin outside the workspace box (its
  // object fell off the table). Non-finite keypoints, arm states or ESDF cells end a run at once.
  int max_stalled_iterations = 10;
  double grasp_reach_margin = 0.10;  // m
  // Before a release, the arm lowers straight down while every collision point (hand and held object) keeps
  // release_clearance from the scene's ESDF, by at most release_descent, so the object is let go just above
  // what it lands on (a pen let go 3 cm or more above its holder's floor with 1° of tilt tips over and leans on
  // the wall, 20-30° from vertical). Not in the reference, which opens the gripper where the sub-goal left it;
  // release_descent 0 turns it off.
  double release_descent = 0.30;    // m, longest descent before a release
  double release_clearance = 0.01;  // m, distance from the scene every collision point keeps
  KeypointSource keypoint_source = KeypointSource::ground_truth;
  EsdfSource esdf_source = EsdfSource::ground_truth;

  template <class V>
  void visit(V& v) {
    v("interpolate_pos_step_size", interpolate_pos_step_size, "m, dense path position step", config::positive);
    v("interpolate_rot_step_size", interpolate_rot_step_size, "rad, dense path rotation step", config::positive);
    v("grasp_depth", grasp_depth, "m, approach motion while closing the gripper", config::non_negative);
    v("constraint_tolerance", constraint_tolerance, "path-constraint value above which the loop backtracks",
      config::non_negative);
    v("bounds_min", bounds_min, "m, workspace lower corner (world)", config::finite);
    v("bounds_max", bounds_max, "m, workspace upper corner (world)", config::finite);
    v("sdf_voxel_size", sdf_voxel_size, "m, ESDF voxel edge", config::positive);
    v("action_steps_per_iter", action_steps_per_iter, "actions executed between re-plans", config::at_least(1));
    v("seed", seed, "random seed of the run", config::non_negative);
    v("stage_advance", stage_advance, "when a stage ends",
      config::Choices<StageAdvance>{{StageAdvance::path_exhausted, "path_exhausted"},
                                    {StageAdvance::near_subgoal, "near_subgoal"}});
    v("subgoal_epsilon", subgoal_epsilon, "m, distance to the sub-goal that ends a stage (near_subgoal)",
      config::positive);
    v("subgoal_recheck_tolerance", subgoal_recheck_tolerance,
      "sub-goal constraint value that makes a finished stage re-plan (<= 0: off, as the reference)", config::finite);
    v("subgoal_recheck_max", subgoal_recheck_max, "re-plans a stage may take from that check", config::non_negative);
    v("max_iterations", max_iterations, "loop iterations after which a run gives up", config::at_least(1));
    v("max_time", max_time, "s of environment time after which a run gives up", config::positive);
    v("final_sleep", final_sleep, "s waited after the last stage before the run ends", config::non_negative);
    v("max_stalled_iterations", max_stalled_iterations,
      "iterations in a row with every action unreached and the robot still, after which a run ends",
      config::at_least(1));
    v("grasp_reach_margin", grasp_reach_margin,
      "m outside the workspace a grasp keypoint may lie before the run ends (its object is out of reach)",
      config::non_negative);
    v("release_descent", release_descent, "m, longest straight descent before a release (0: off, as the reference)",
      config::non_negative);
    v("release_clearance", release_clearance, "m, scene clearance the hand and held object keep while descending",
      config::non_negative);
    v("keypoint_source", keypoint_source, "observed keypoints: the environment's, or the vision tracker's (A.7)",
      config::Choices<KeypointSource>{{KeypointSource::ground_truth, "ground_truth"},
                                      {KeypointSource::tracker, "tracker"}});
    v("esdf_source", esdf_source, "collision ESDF: the environment's, or fused from its depth cameras (A.8)",
      config::Choices<EsdfSource>{{EsdfSource::ground_truth, "ground_truth"}, {EsdfSource::fused, "fused"}});
  }
  template <class C>
  void check(C& c) const {
    c.ordered("bounds_min", bounds_min, "bounds_max", bounds_max);
  }
};

}  // namespace rekep::agent
