// A task is data (tasks/<name>/task.yaml): scene, instruction, workspace, cameras, objects with the pose ranges
// `eval` draws from, annotated keypoints in the objects' own frames, the success criterion and disturbances.
// load_task(dir) reads and checks it; errors name the file and the key (sim::TaskError).
#pragma once

#include <Eigen/Core>
#include <cmath>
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
  std::string prefix;                                       // name prefix of the arm's bodies/joints/actuators
  Eigen::Vector3d base_position = Eigen::Vector3d::Zero();  // m, world
  double base_yaw = 0.0;                                    // rad, about world z
};

struct TaskCamera {
  std::string name;               // camera name in the scene MJCF
  int width = 640, height = 480;  // pixels
};

struct PoseRange {                   // uniform draws for `eval`, applied to the scene's default pose
  Eigen::Vector2d x{0, 0}, y{0, 0};  // m, world position of the body
  Eigen::Vector2d yaw{0, 0};         // rad, rotation about world z composed onto the default orientation
};

struct TaskObject {
  std::string name;  // object name (also the MJCF body name, a free body)
  std::optional<PoseRange> pose_range;
  std::string carries;  // name prefix of free bodies (not objects) that a drawn pose moves along (tea in a pot)
};

struct TaskKeypoint {
  int object = -1;                                  // index into Task::objects, or -1 with `body`
  std::string body;                                 // or a cloth's node (MJCF body name), which it follows
  Eigen::Vector3d local = Eigen::Vector3d::Zero();  // m, in the object's (node's) body frame
};

// Part of a cloth turned in the table plane at a seeded reset: the nodes of rows [rows], columns [cols] turned
// about the point `pivot` (row, column; fractions allowed) by an angle drawn from `yaw` (small deformations of a
// sleeve, the neck, the hem). The cloth's tendons pull what the turn stretched back while the scene settles.
struct ClothDeformation {
  Eigen::Vector2i rows{0, 0}, cols{0, 0};  // node grid indices, inclusive
  Eigen::Vector2d pivot{0, 0};             // (row, column)
  Eigen::Vector2d yaw{0, 0};               // rad, uniform range
};

// A cloth (MuJoCo 2.2.2: element bodies joined by tendons, as composite type="grid" makes): the scene's bodies
// of the worldbody named <prefix><row>_<col>, each translating on three slide joints, a grid cell being four
// nodes (r, c), (r+1, c), (r+1, c+1), (r, c+1) that all exist. A closing gripper attaches the node nearest its
// fingers; the cloth is left out of the ESDF (no collision cost for deformables, as the paper's).
struct TaskCloth {
  std::string prefix;  // e.g. "sweater_"
  std::vector<ClothDeformation> deformations;
};

// One named condition of a task's success criterion, measured from physics (MujocoEnv::check_success). The kinds:
//  upright_in_container: `object`'s axis within max_tilt of vertical and its lower end inside the container's
//    opening (radius about the container's z axis, between bottom and rim heights); the pen-in-holder test.
//  inside_region: every one of `points` (object frame) inside the box [box_min, box_max] of `frame`'s frame.
//  not_disturbed: over the whole run, each of `bodies` (MJCF body names) moved less than max_displacement /
//    max_rotation from where it was at reset (a scripted disturbance of it starts a new reference pose), and
//    the contact force between the robot (its arms and what they hold) and them stayed below max_contact_force.
//  particles_in: at least min_fraction of the free bodies named `particles`* lie inside the box of `frame`.
//  aligned: each of `points` (object frame) within max_distance of the line (line_point, line_direction) of
//    `frame`'s frame, and the direction from the first to the last point within max_angle of that line.
//  upright: over the whole run, `object`'s axis stays within max_tilt of vertical whenever its origin is farther
//    than near_radius (horizontal) from `frame`'s origin (it may tilt only near it: the teapot over the cup).
//  no_self_collision (two arms): over the whole run, no overlap between one arm's side and the other's, a side
//    being the arm's collision geoms (links, hand, fingers) and the object it holds (the paper's bimanual
//    self-collision), found after every physics step by MuJoCo's narrow phase (the arm model's geoms do not
//    collide with another arm's in the physics). Measured: the deepest overlap, its time and geoms, and the
//    simulated time spent overlapping.
//  cloth_coverage: the area the cloth `cloth` covers on the table (sim/cloth.hpp covered_area: its grid cells
//    projected onto the table plane, their union) at most max_fraction of the area it covered at reset; the
//    cloth released by both grippers.
//  held_near: at the end the arm `arm` (its prefix) holds the cloth node `body` (the one it took; a gripper holds
//    one node), and that node lies within max_distance of the cloth node `near` (a corner brought to the
//    person's corner: tasks/collaborative_fold).
enum class ConditionKind {
  upright_in_container,
  inside_region,
  not_disturbed,
  particles_in,
  aligned,
  upright,
  no_self_collision,
  cloth_coverage,
  held_near
};

const char* kind_name(ConditionKind k);

struct SuccessCondition {
  std::string name;  // as task.yaml names it (default: the kind's name)
  ConditionKind kind = ConditionKind::upright_in_container;
  int object = -1;                                     // index into Task::objects: the measured object (-1: none)
  int frame = -1;                                      // index into Task::objects: the reference frame (container, …)
  bool released = false;                               // the object must not be held at the end
  Eigen::Vector3d axis{0, 0, 1};                       // unit, object frame (upright_in_container, upright)
  Eigen::Vector3d end_a{0, 0, 0}, end_b{0, 0, 0};      // m, object frame: the two ends (upright_in_container)
  double max_tilt = 0.0;                               // rad (upright_in_container, upright)
  double opening_radius = 0.0;                         // m, frame's frame (upright_in_container)
  double bottom_height = 0.0, rim_height = 0.0;        // m, frame's z (upright_in_container)
  std::vector<Eigen::Vector3d> points;                 // m, object frame (inside_region, aligned)
  Eigen::Vector3d box_min{0, 0, 0}, box_max{0, 0, 0};  // m, frame's frame (inside_region, particles_in)
  std::vector<std::string> bodies;                     // MJCF body names (not_disturbed)
  double max_displacement = INFINITY;                  // m (not_disturbed)
  double max_rotation = INFINITY;                      // rad (not_disturbed)
  double max_contact_force = INFINITY;  // N, robot (arms, held objects) against the bodies (not_disturbed)
  std::string particles;                // name prefix of the particle bodies (particles_in)
  double min_fraction = 0.0;            // (particles_in)
  Eigen::Vector3d line_point{0, 0, 0}, line_direction{1, 0, 0};  // m / unit, frame's frame (aligned)
  double max_distance = 0.0;                                     // m (aligned)
  double max_angle = 0.0;                                        // rad (aligned)
  double near_radius = 0.0;                                      // m, horizontal (upright)
  int cloth = -1;                                                // index into Task::cloths (cloth_coverage)
  double max_fraction = 1.0;                                     // of the area at reset (cloth_coverage)
  int arm = -1;                                                  // index into Task::arms (held_near)
  std::string body, near;                                        // cloth nodes' MJCF body names (held_near)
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
  int stage = 1;                       // 1-based, as the program's stages
  int object = -1;                     // index into Task::objects, or -1 with `body`
  std::string body;                    // or a cloth's node (MJCF body name): pulled along the waypoints (position only)
  double start = 0.0, duration = 0.0;  // s, simulated
  bool release = false, require_grasped = false;
  std::vector<Waypoint> waypoints;
};

// A person's hand (scripted) holding a cloth node from reset to the end of the run: the node is moved kinematically
// (as a disturbance moves it) from where it lay once reset() placed the cloth, through `waypoints` (each an offset
// from that place plus the person's seeded shift, reached at its time, piecewise linear), and held at the last. A
// disturbance of the node takes over while it runs; the hand then holds the node where the disturbance left it.
struct HandWaypoint {
  double time = 0.0;                                 // s, simulated, since reset (increasing along the list)
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // m, world, from the node's place at reset
};

struct PersonHand {
  std::string body;  // the cloth node held (MJCF body name <prefix><row>_<col>)
  std::vector<HandWaypoint> waypoints;
};

// The person (task.yaml `person`): their hands, and one uniform draw per seeded reset added to every hand's
// waypoint offsets (where the person stands and how high they lift; zero for an unseeded reset).
struct Person {
  Eigen::Vector2d shift_x{0, 0}, shift_y{0, 0}, shift_z{0, 0};  // m, ranges
  std::vector<PersonHand> hands;
};

// Where `hand`'s node is at time t (s since reset): the path from `start` (at time 0) through the waypoints (start +
// shift + offset, each at its time), linear between them, held at the last.
Eigen::Vector3d hand_position(const PersonHand& hand, const Eigen::Vector3d& start, const Eigen::Vector3d& shift,
                              double t);

struct Task {
  std::filesystem::path dir;  // folder of task.yaml
  std::string name, instruction;
  std::filesystem::path scene;    // absolute path of the scene MJCF (objects, table, cameras, lights)
  std::filesystem::path program;  // absolute path of the cached program (may not exist), or empty
  Eigen::Vector3d workspace_min = Eigen::Vector3d::Zero(), workspace_max = Eigen::Vector3d::Zero();  // m
  std::vector<TaskArm> arms;
  std::vector<TaskCamera> cameras;
  std::string vlm_camera, record_camera;
  std::vector<TaskObject> objects;
  double min_object_separation = 0.0;  // m, between drawn object positions (xy)
  std::vector<TaskCloth> cloths;
  Person person;  // no hands: no person
  std::vector<TaskKeypoint> keypoints;
  std::vector<SuccessCondition> success;  // all must hold; empty: the task has no criterion
  std::vector<Disturbance> disturbances;
  // false (the pen task's default): a disturbed run applies every disturbance; true (`disturbance_choice:
  // one_per_trial`, as the paper's A.4.1 trials): a seeded reset arms one of them, drawn from the seed.
  bool one_disturbance_per_trial = false;
  // The task's `config:` section, YAML text in the format of `rekep config --dump` (empty if none): settings this
  // task needs over the defaults; a user's --config file goes over it (app::task_config).
  std::string config_yaml;

  int object_index(const std::string& name) const;  // -1 if unknown
  int cloth_index(const std::string& body) const;   // the cloth whose prefix starts `body`, -1 if none
};

// Reads `dir`/task.yaml. Throws TaskError naming the file and the offending key or value.
Task load_task(const std::filesystem::path& dir);
// The same from task.yaml's text: `dir` is the folder its paths (scene, program) are relative to.
Task parse_task(const std::string& yaml, const std::filesystem::path& dir);

}  // namespace rekep::sim
