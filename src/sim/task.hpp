// A task is data (tasks/<name>/task.yaml): scene, instruction, workspace, cameras, objects with the pose ranges
// `eval` draws from, annotated keypoints in the objects' own frames, the success criterion and disturbances.
// load_task(dir) reads and checks it; errors name the file and the key (sim::TaskError).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace rekep::sim {

class TaskError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TaskArm {
  std::string prefix;                                   // name prefix of the arm's bodies/joints/actuators
  Eigen::Vector3d base_position = Eigen::Vector3d::Zero();  // m, world
  double base_yaw = 0.0;                                // rad, about world z
};

struct TaskCamera {
  std::string name;  // camera name in the scene MJCF
  int width = 640, height = 480;  // pixels
};

struct PoseRange {                    // uniform draws for `eval`, applied to the scene's default pose
  Eigen::Vector2d x{0, 0}, y{0, 0};   // m, world position of the body
  Eigen::Vector2d yaw{0, 0};          // rad, rotation about world z composed onto the default orientation
};

struct TaskObject {
  std::string name;  // object name (also the MJCF body name, a free body)
  std::optional<PoseRange> pose_range;
};

struct TaskKeypoint {
  int object = -1;                         // index into Task::objects
  Eigen::Vector3d local = Eigen::Vector3d::Zero();  // m, in the object's body frame
};

// The pen-in-holder criterion as data: `object`'s axis within max_tilt of vertical, its lower end inside the
// container's opening (radius about the container's z axis, between bottom and rim heights), and released.
struct SuccessCriterion {
  int object = -1, container = -1;          // indices into Task::objects
  Eigen::Vector3d axis{0, 0, 1};            // unit, object frame
  Eigen::Vector3d end_a{0, 0, 0}, end_b{0, 0, 0};  // m, the object's two ends, object frame
  double max_tilt = 0.0;                    // rad
  double opening_radius = 0.0;              // m, container frame
  double bottom_height = 0.0, rim_height = 0.0;  // m, container frame z
  bool released = true;                     // the object must not be held
};

struct Waypoint {
  std::optional<Eigen::Vector3d> offset;    // m, world, relative to the pose when the disturbance starts
  std::optional<Eigen::Vector3d> position;  // m, world, absolute
  double yaw = 0.0;                         // rad, about world z, relative to the start orientation
  std::optional<Eigen::Vector3d> euler;     // rad, absolute orientation (Euler "xyz" extrinsic, as SciPy)
  bool initial = false;                     // the object's pose when the run began (no other key with it)
};

// Moves `object` through `waypoints` (piecewise linear / slerp, equal time each) during `duration` seconds,
// starting `start` seconds after the env enters `stage`; once per run. `release` first drops it from the
// gripper (and keeps it released while moving); `require_grasped` skips it unless the object is held then.
// Where the object has a pose_range, an axis (x, y) in which an offset waypoint would leave the range is mirrored
// for all the disturbance's waypoints, so the object is moved as far but stays where the arm reaches.
struct Disturbance {
  int stage = 1;  // 1-based, as the program's stages
  int object = -1;
  double start = 0.0, duration = 0.0;  // s, simulated
  bool release = false, require_grasped = false;
  std::vector<Waypoint> waypoints;
};

struct Task {
  std::filesystem::path dir;        // folder of task.yaml
  std::string name, instruction;
  std::filesystem::path scene;      // absolute path of the scene MJCF (objects, table, cameras, lights)
  std::filesystem::path program;    // absolute path of the cached program (may not exist), or empty
  Eigen::Vector3d workspace_min = Eigen::Vector3d::Zero(), workspace_max = Eigen::Vector3d::Zero();  // m
  std::vector<TaskArm> arms;
  std::vector<TaskCamera> cameras;
  std::string vlm_camera, record_camera;
  std::vector<TaskObject> objects;
  double min_object_separation = 0.0;  // m, between drawn object positions (xy)
  std::vector<TaskKeypoint> keypoints;
  std::optional<SuccessCriterion> success;
  std::vector<Disturbance> disturbances;
  // The task's `config:` section, YAML text in the format of `rekep config --dump` (empty if none): settings this
  // task needs over the defaults; a user's --config file goes over it (app::task_config).
  std::string config_yaml;

  int object_index(const std::string& name) const;  // -1 if unknown
};

// Reads `dir`/task.yaml. Throws TaskError naming the file and the offending key or value.
Task load_task(const std::filesystem::path& dir);

}  // namespace rekep::sim
