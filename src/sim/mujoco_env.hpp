// The MuJoCo world of a task (tasks/<name>/task.yaml): agent::Environment for the simulator.
//
// Control (paper A.2): an end-effector target is clipped to the workspace, interpolated from the current pose
// in 5 mm / 1° steps, each step turned into joint targets by IK (seeded from the last command) and sent at
// 20 Hz to the arm's joint position servos (with gravity compensation, as a joint impedance controller);
// physics runs at the scene's timestep (2 ms). Assisted grasping: while the gripper is closing, an object that
// a finger touches, or that lies between the fingers once they have closed, is welded to the hand (MuJoCo
// equality, activated at run time); opening releases it. An Action's `open` is applied before the motion, its
// `close` after the last interpolated pose is commanded (then gripper_time passes), so a grasp motion closes
// the fingers around what lies between them at the end. Keypoints follow their object by ground truth.
// The ESDF (scene without robot and held objects) is sampled from the geoms' exact signed distances and cached:
// it is recomputed only when an object moved by more than esdf_move_tolerance or the grasp state changed.
//
// Stages and disturbances: the agent calls set_stage(s) (1-based, the program's stage) whenever it enters a
// stage; the task's disturbances fire from it (simulated time since that call), once per run (with the task's
// disturbance_choice one_per_trial, only the one a seeded reset drew). A task's person (task.yaml `person`) holds
// cloth nodes from reset on, moving them along its scripted waypoints by simulated time since reset.
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "agent/environment.hpp"
#include "robot/config.hpp"
#include "robot/ik.hpp"
#include "sim/config.hpp"
#include "sim/task.hpp"

struct mjModel_;
struct mjData_;

namespace rekep::sim {

// The bounds a condition holds one measured value to (its units): passes when min <= value <= max.
struct Limit {
  std::string key;
  double min = -INFINITY, max = INFINITY;
};

// One condition of the task's criterion as measured: its values by name (m, deg, N, fractions), the limits of
// those the condition bounds, and why it failed.
struct ConditionReport {
  std::string name, kind;
  bool passed = false;
  std::vector<std::pair<std::string, double>> measured;
  std::vector<Limit> limits;  // task.yaml's thresholds, by measured key; a key without a limit is information
  std::string message;        // "<name> (<kind>): what failed, with the measured values"; empty when it passed
  double value(const std::string& key) const;  // a measured value; throws std::out_of_range if not measured
};

// The file a recording is written to and how (MujocoEnv::start_video).
struct VideoFile {
  std::filesystem::path path;
  std::string codec;  // the FourCC: "avc1", "VP90" or "mp4v"
  std::string note;   // the codec in words, and why a fallback was needed
};

struct SuccessReport {
  bool success = false;                     // every condition passed
  std::vector<ConditionReport> conditions;  // in task.yaml's order
  std::string message;                      // the failed conditions' messages joined by "; "; empty on success
};

class MujocoEnv : public agent::Environment {
 public:
  // Builds the task's scene with its arm(s) (robot::compose_mjcf) and the grasp welds, and resets it to the
  // scene's poses. `ik[i]` solves arm i in the world frame (size = task arms). Throws TaskError/ModelError.
  MujocoEnv(Task task, std::vector<std::shared_ptr<const robot::InverseKinematics>> ik, SimConfig config = {});
  ~MujocoEnv() override;

  // agent::Environment
  int num_arms() const override;
  agent::Workspace workspace() const override;
  math::Points3 register_keypoints(const math::Points3& keypoints) override;
  agent::Observation observe() override;
  agent::ActionReport execute(const agent::Action& action) override;
  void open_gripper(int arm) override;
  void close_gripper(int arm) override;
  void sleep(double seconds) override;
  bool is_grasping(int object) const override;
  std::vector<perception::CameraFrame> capture(const std::vector<std::string>& cameras = {}) override;

  // Back to the scene's poses (no seed) or poses drawn from the task's ranges (seeded, reproducible); arms at
  // their reset posture, grippers open, nothing held, stage 0, disturbances re-armed, keypoints unregistered.
  void reset(std::optional<std::uint64_t> seed = std::nullopt);
  void set_stage(int stage);  // 1-based stage the agent is in; 0 = none
  // The task's annotated keypoints (object frames) in world now, K × 3.
  math::Points3 annotated_keypoints() const;
  // The task's criterion now (conditions measured over the run read what was recorded since reset); throws
  // TaskError if it has none.
  SuccessReport check_success() const;

  math::Pose object_pose(int object) const;                  // world pose of an object's body
  void set_object_pose(int object, const math::Pose& pose);  // teleport (velocity zeroed)
  int object_id(const std::string& name) const;              // throws std::invalid_argument if unknown

  // Records `camera` (the task's record camera if empty) at config video_fps while time passes; stop_video()
  // closes it. The codec is chosen when it starts, the first whose encoder OpenCV's FFmpeg backend opens:
  // H.264 (`avc1`, at `mp4`), VP9 (`VP90`, at `mp4` with extension .webm), MPEG-4 Part 2 (`mp4v`, at `mp4`;
  // browsers do not play it). Returns the file and codec; throws std::runtime_error naming the codecs tried
  // when none opens.
  VideoFile start_video(const std::filesystem::path& mp4, const std::string& camera = "");
  void stop_video();
  void save_png(const std::string& camera, const std::filesystem::path& png);
  // A still of `camera` (the task's record camera if empty), width × height pixels, rendered from a copy of the
  // state as the video's frames are (taking one does not change the run); JPEG or PNG by the file's extension,
  // its folder created. Throws std::runtime_error naming the file when it cannot be written.
  void save_still(const std::filesystem::path& image, int width, int height, const std::string& camera = "");
  // One frame of a camera at any resolution up to the largest of the task's cameras and the video.
  perception::CameraFrame render(const std::string& camera, int width, int height, bool segmentation = true);

  const Task& task() const;
  const SimConfig& config() const;
  double time() const;         // s, simulated
  long physics_steps() const;  // since reset
  const mjModel_* model() const;
  const mjData_* data() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One robot::PandaIk per arm of the task (size task.arms), each at its arm's base placement, with `ik`.
std::vector<std::shared_ptr<const robot::InverseKinematics>> make_panda_iks(const Task& task,
                                                                            const robot::IkConfig& ik);
// The controller's IK settings: `base` (the planner's, config section `ik`) with the tolerances of `config`
// (env.ik_position_tolerance, m; env.ik_orientation_tolerance, rad).
robot::IkConfig controller_ik_config(const SimConfig& config, robot::IkConfig base = {});
// The task's world with Panda arms whose controller solves with make_panda_iks(task, controller_ik_config(config, ik)).
std::unique_ptr<MujocoEnv> make_panda_env(Task task, SimConfig config = {}, const robot::IkConfig& ik = {});

}  // namespace rekep::sim
