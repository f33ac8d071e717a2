// What the agent (Algorithm 1) needs of a world, and nothing more. The MuJoCo simulator (sim::MujocoEnv)
// implements it; a real robot implements it the same way (a robot team: read this file, nothing else).
//
// Frames and units: world frame, metres, radians, seconds. The end-effector frame is the reference's: origin at
// the fingertip centre, +x the approach direction (fingers point along +x), +y the closing direction.
// Arms are numbered 0 … num_arms()−1 (bimanual: 0 = left, 1 = right).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "math/pose.hpp"
#include "math/sampling.hpp"
#include "perception/camera.hpp"
#include "scene/esdf.hpp"

namespace rekep::agent {

struct ArmState {
  math::Pose ee_pose;          // end-effector frame in world
  Eigen::VectorXd joints;      // rad, the arm's joints (7 for a Panda)
  double gripper_opening = 0;  // m, distance between the fingers
  int held_object = -1;        // object id held by this arm's gripper, -1 = none
};

struct Observation {
  double time = 0;                          // s since reset (simulated time in simulation)
  std::vector<ArmState> arms;               // one per arm
  math::Points3 keypoints;                  // K × 3, world; row i = keypoint i of the program
  std::vector<bool> keypoint_valid;         // K; false = lost (tracker found no match): the row keeps its last value
  std::vector<int> keypoint_object;         // K; object id owning each keypoint (the rigid group), -1 = unknown
  std::shared_ptr<const scene::Esdf> esdf;  // scene without robot and held objects; inside positive
  std::vector<math::Points3> collision_points;  // per arm: points on hand, fingers and the held object, world
};

enum class Gripper { keep, open, close };

struct Action {
  std::vector<math::Pose> targets;  // one end-effector target per arm (world); clipped to bounds() by the env
  // Empty, or one list per arm: poses (world) the controller passes through, in order, on its way to the
  // target, so that the motion follows a curve (the planned path between two of its samples) instead of the
  // straight line from the current pose. Clipped to bounds() as the targets.
  std::vector<std::vector<math::Pose>> via;
  Gripper gripper = Gripper::keep;  // applied to every arm (per-arm control: execute per arm)
  bool precise = false;             // the last action of a path: track to tight tolerances
  bool reconfigure = true;          // false: an arm whose motion would need another IK branch stops where its
                                    // branch ends instead of re-configuring (the release descent)
};

struct ActionReport {
  bool reached = false;          // all arms within tolerance of their (clipped) targets
  double position_error = 0;     // m, worst arm
  double orientation_error = 0;  // rad, worst arm
  bool clipped = false;          // a target lay outside the workspace and was clipped
  int reconfigurations = 0;      // times an arm left its IK branch through joint space (0 for most actions)
  std::string message;           // why not reached (unreachable, timeout, …); empty when reached
};

struct Workspace {
  Eigen::Vector3d min, max;  // m, world axis-aligned box the end-effector may move in
};

class Environment {
 public:
  virtual ~Environment() = default;

  virtual int num_arms() const = 0;
  virtual Workspace workspace() const = 0;

  // Registers the program's keypoints (world, K × 3) and attaches each to the nearest object surface, which it
  // then follows. Returns the (possibly snapped) positions. Throws std::invalid_argument on NaN rows.
  virtual math::Points3 register_keypoints(const math::Points3& keypoints) = 0;
  // Current state: arms, tracked keypoints, ESDF, collision points, grasp state.
  virtual Observation observe() = 0;
  // Moves every arm to its target (interpolated and tracked by the controller); returns when done or given up.
  virtual ActionReport execute(const Action& action) = 0;
  virtual void open_gripper(int arm) = 0;
  virtual void close_gripper(int arm) = 0;
  // Lets time pass with the arms holding still.
  virtual void sleep(double seconds) = 0;
  // True when `object` (an id from Observation::keypoint_object) is held by any gripper.
  virtual bool is_grasping(int object) const = 0;
  // Frames of the named cameras (all cameras if empty), rendered or captured now.
  virtual std::vector<perception::CameraFrame> capture(const std::vector<std::string>& cameras = {}) = 0;
};

}  // namespace rekep::agent
