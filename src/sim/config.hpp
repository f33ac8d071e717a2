// Settings of the MuJoCo simulation (sim::MujocoEnv): control as the paper's A.2, assisted grasping, ESDF,
// video. Defaults are the paper's values where it gives them (20 Hz, 5 mm / 1° interpolation).
#pragma once

#include "config/fields.hpp"

namespace rekep::sim {

struct SimConfig {
  double command_rate = 20.0;           // Hz, joint-target commands (physics runs at the scene's timestep)
  double interpolate_pos_step = 0.005;  // m, interpolation step of an end-effector target (paper A.2)
  double interpolate_rot_step = 0.017453292519943295;  // rad (1°)
  double settle_time = 1.0;                            // s, longest wait after the last interpolated pose
  double position_tolerance = 0.02;                    // m, "reached" for ordinary actions
  double rotation_tolerance = 0.09;                    // rad
  double precise_position_tolerance = 0.005;           // m, "reached" for precise actions (last of a path)
  double precise_rotation_tolerance = 0.035;           // rad
  double ik_position_tolerance = 0.001;                // m, IK tolerance of the controller (tighter than the planner's)
  double ik_orientation_tolerance = 0.005;             // rad
  double max_joint_jump = 0.5;     // rad, an IK answer further than this from the last command is not
                                   // stepped to: the arm re-configures to it through joint space instead
  double reconfigure_speed = 1.0;  // rad/s, fastest joint of such a re-configuration
  // Re-configure through the reset posture (the arm raised above the table) instead of straight across in joint
  // space, which sweeps the forearm through whatever lies between the two branches, unless the straight line keeps
  // the hand within straight_hand_position / straight_hand_rotation of where it is and moves no link farther than
  // straight_sweep (near the shoulder's singularity joints 1 and 3 turn against each other and the hand barely
  // moves; through the reset posture a held object would swing round with the hand).
  bool reconfigure_via_reset = true;
  double straight_hand_position = 0.05;       // m
  double straight_hand_rotation = 0.35;       // rad (20°)
  double straight_sweep = 0.15;               // m, any link of the arm
  double gripper_time = 0.5;                  // s, open_gripper / close_gripper duration
  double grasp_margin = 0.003;                // m, an object "lies between the fingers" within this distance
  double esdf_voxel_size = 0.01;              // m
  double esdf_move_tolerance = 0.005;         // m, object motion that makes the cached ESDF stale (×10 rad)
  int held_object_points = 40;                // collision points sampled on a held object's surface
  double video_fps = 30.0;                    // frames per simulated second
  int video_width = 640, video_height = 480;  // pixels

  template <class V>
  void visit(V& v) {
    v("command_rate", command_rate, "Hz, joint-target command rate", config::positive);
    v("interpolate_pos_step", interpolate_pos_step, "m, end-effector interpolation step", config::positive);
    v("interpolate_rot_step", interpolate_rot_step, "rad, end-effector interpolation step", config::positive);
    v("settle_time", settle_time, "s, longest wait for the arm after the last interpolated pose", config::non_negative);
    v("position_tolerance", position_tolerance, "m, target reached (ordinary action)", config::positive);
    v("rotation_tolerance", rotation_tolerance, "rad, target reached (ordinary action)", config::positive);
    v("precise_position_tolerance", precise_position_tolerance, "m, target reached (precise action)", config::positive);
    v("precise_rotation_tolerance", precise_rotation_tolerance, "rad, target reached (precise action)",
      config::positive);
    v("ik_position_tolerance", ik_position_tolerance, "m, IK tolerance of the controller", config::positive);
    v("ik_orientation_tolerance", ik_orientation_tolerance, "rad, IK tolerance of the controller", config::positive);
    v("max_joint_jump", max_joint_jump, "rad, largest joint change of one IK step; beyond it, re-configure",
      config::positive);
    v("reconfigure_speed", reconfigure_speed, "rad/s, fastest joint while re-configuring to another IK branch",
      config::positive);
    v("reconfigure_via_reset", reconfigure_via_reset, "re-configure through the reset posture (else straight)");
    v("straight_hand_position", straight_hand_position,
      "m, a re-configuration goes straight when the hand stays this near (and straight_hand_rotation)",
      config::non_negative);
    v("straight_hand_rotation", straight_hand_rotation, "rad, see straight_hand_position", config::non_negative);
    v("straight_sweep", straight_sweep, "m, farthest any link may move on a straight re-configuration",
      config::non_negative);
    v("gripper_time", gripper_time, "s, duration of open/close", config::non_negative);
    v("grasp_margin", grasp_margin, "m, distance at which an object counts as between the fingers",
      config::non_negative);
    v("esdf_voxel_size", esdf_voxel_size, "m, ESDF voxel edge", config::positive);
    v("esdf_move_tolerance", esdf_move_tolerance, "m, object motion that triggers an ESDF recompute",
      config::non_negative);
    v("held_object_points", held_object_points, "collision points on a held object", config::at_least(1));
    v("video_fps", video_fps, "frames per simulated second", config::positive);
    v("video_width", video_width, "pixels", config::at_least(1));
    v("video_height", video_height, "pixels", config::at_least(1));
  }
};

}  // namespace rekep::sim
