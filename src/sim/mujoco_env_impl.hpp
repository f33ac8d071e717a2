// MujocoEnv's state and the steps its parts share. The class is written in parts, one file each:
//   mujoco_env.cpp          the Environment interface: reset (pose draws), keypoints, observation, accessors
//   mujoco_env_scene.cpp    scene composition (welds, arms, objects, geoms) and the scene's ESDF
//   mujoco_env_control.cpp  the A.2 controller: actions to IK to joint commands, physics steps, reconfiguration
//   mujoco_env_grasp.cpp    assisted grasping: weld on contact, release
//   mujoco_env_disturb.cpp  scripted disturbances
//   mujoco_env_success.cpp  the success criterion and what it measures during a run (monitors)
//   mujoco_env_video.cpp    cameras, offscreen rendering and video
// Internal to the sim part: installed with its headers, but not part of its interface (mujoco_env.hpp is).
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <array>
#include <memory>
#include <optional>
#include <random>
#include <opencv2/videoio.hpp>
#include <string>
#include <utility>
#include <vector>

#include "robot/mjcf.hpp"
#include "scene/esdf.hpp"
#include "scene/primitive.hpp"
#include "sim/mujoco_env.hpp"
#include "sim/renderer.hpp"

namespace rekep::sim {

// Shared by the parts of MujocoEnv (mujoco_env*.cpp).
namespace internal {

constexpr int kArmDof = 7;
constexpr double kOpenWidth = 0.08;  // m, the Panda hand's full opening

std::string read_file(const std::filesystem::path& p);
math::Pose body_pose(const mjData* d, int body);
// The pose in a free joint's qpos (at address qpos) / set it there with zero velocity (dof: its dof address).
math::Pose read_free(const mjData* d, int qpos);
void write_free(mjData* d, int qpos, int dof, const math::Pose& p);
math::Pose site_pose(const mjData* d, int site);
bool is_primitive(int type);
// Geom g as a signed-distance primitive at its current pose in d.
scene::Primitive primitive(const mjModel* m, const mjData* d, int g);
std::string geom_name(const mjModel* m, int g);
bool collides(const mjModel* m, int g);
// True when body b is `ancestor` or below it.
bool in_subtree(const mjModel* m, int b, int ancestor);
robot::ArmPlacement placement(const TaskArm& a);

}  // namespace internal

struct MujocoEnv::Impl {
  struct Arm {
    robot::ArmNames names;
    std::shared_ptr<const robot::InverseKinematics> ik;
    int qpos[internal::kArmDof] = {}, dof[internal::kArmDof] = {}, act[internal::kArmDof] = {};
    int finger_qpos[2] = {}, gripper_act = -1, ee_site = -1, hand_body = -1, base_body = -1;
    std::vector<int> finger_geoms;                 // collision geoms of the fingers
    Eigen::Matrix3Xd gripper_points;               // m, EE frame: robot::gripper_collision_points (open hand)
    Eigen::Vector3d pad_half{0.0225, 0.01, 0.01};  // m, half extent of the finger pads in the EE frame (x, -, z)
    std::vector<int> weld;                         // equality id per object
    Eigen::VectorXd q_cmd;
    double grip_cmd = internal::kOpenWidth;
    double closing_since = -1;  // s, time the close command started; -1 = not closing
    int held = -1;              // object id (a cloth node's: objects.size() + its index), -1 = none
    int cloth_grasp = -1;       // equality (connect, inactive until a grasp) attaching a cloth node to the hand
    explicit Arm(const std::string& prefix) : names(prefix) {}
  };
  struct Object {
    int body = -1, qpos = -1, dof = -1;
    std::vector<int> geoms;                // collision geoms
    std::vector<int> contype;              // their contype as the scene defines it
    double released_at = -1;               // s, time of the last release (-1: none pending)
    std::vector<Eigen::Vector3d> surface;  // body frame, for collision points while held
  };
  struct Keypoint {
    int object = -1;        // object id (a cloth node's included)
    Eigen::Vector3d local;  // body frame
  };
  // A cloth's element body: translates on three slide joints (world x, y, z), never turns.
  struct ClothNode {
    int body = -1, geom = -1, qpos = -1, dof = -1;  // qpos, dof: the x joint's (y, z follow)
    int cloth = -1, row = 0, col = 0;               // index into task.cloths; grid position
  };
  // A person's hand (task.person.hands): the node it holds, where that lay once reset() placed the cloth, and
  // where a disturbance of the node left it (held there from then on).
  struct Hand {
    int id = -1;                                      // the node's object id
    Eigen::Vector3d start = Eigen::Vector3d::Zero();  // m, world
    std::optional<Eigen::Vector3d> left_at;           // m, world
  };
  struct DisturbanceState {
    bool done = false, active = false;
    double t0 = 0;
    std::vector<math::Pose> poses;  // start, then one per waypoint
  };

  Task task;
  SimConfig cfg;
  robot::ModelPtr model;
  mjData* d = nullptr;
  // Scratch copy of d: video frames are rendered from it, straight re-configurations checked in it.
  mjData* video_data = nullptr;
  std::vector<Arm> arms;
  std::vector<Object> objects;
  std::vector<int> geom_object;  // per geom: object id (a cloth node's included) or -1
  // Object ids: task objects 0..objects.size()-1, then one per cloth node (cloth_nodes[id - objects.size()]).
  std::vector<ClothNode> cloth_nodes;
  std::vector<std::vector<std::array<int, 4>>> cloth_cells;  // per cloth: its grid cells (indices into cloth_nodes)
  std::vector<double> cloth_area0;                           // per cloth: m², the area it covered at reset
  std::vector<int> disturbance_target;                       // per task disturbance: its object id
  std::vector<int> keypoint_target;                          // per task keypoint: its object id
  std::vector<int> static_geoms;                             // ESDF geoms that are not objects (table, …)
  std::vector<int> camera_ids;                               // per task camera
  int substeps = 25;
  long steps = 0;
  int stage = 0;
  double stage_start = 0;
  std::vector<DisturbanceState> disturbances;
  std::vector<Hand> hands;                                 // per task.person hand
  Eigen::Vector3d person_shift = Eigen::Vector3d::Zero();  // m, the seeded reset's draw of task.person's shift
  std::vector<bool> grasp_blocked;                         // per object id: a release disturbance is moving it
  std::vector<bool> scripted;                              // per object id: a disturbance is moving it now
  // Per success condition, what is measured over the run (since reset): not_disturbed's bodies and maxima,
  // upright's largest tilt away from its frame object, particles_in's bodies.
  struct Monitor {
    std::vector<int> bodies;       // body ids (not_disturbed, particles_in; held_near: the node held, the one it meets)
    std::vector<int> body_object;  // per body: its object index or -1 (not_disturbed)
    std::vector<char> watched_geom;                    // per geom: in a watched body's subtree (not_disturbed)
    std::vector<math::Pose> reference;                 // per body: pose at reset or after a scripted disturbance of it
    double displacement = 0, rotation = 0, force = 0;  // maxima since reset: m, rad, N
    double force_time = 0;                             // s, when the largest contact force acted (not_disturbed)
    std::string force_pair;                            // the two geoms of that contact, robot side first
    double tilt = 0;          // upright: largest tilt since reset while away from the frame object, rad
    double contact_time = 0;  // s, simulated time with the arms overlapping (no_self_collision)
    int contacts = 0;         // physics steps with an overlap (no_self_collision)
    double depth = 0;         // m, deepest overlap since reset (no_self_collision)
  };
  std::vector<Monitor> monitors;  // per task.success entry
  struct Carried {
    int object = -1, qpos = -1, dof = -1;  // the carrying object; the carried body's free joint addresses
  };
  std::vector<Carried> carried;                       // bodies that follow their object's drawn pose at reset
  std::vector<char> arm_geom;                         // per geom: part of an arm (its bodies below the arm's base)
  std::vector<int> geom_arm;                          // per geom: the index of the arm it belongs to, or -1
  std::vector<std::vector<int>> arm_collision_geoms;  // per arm: its collision geoms (no_self_collision)
  std::vector<math::Pose> initial_poses;  // per object id: its pose once reset() settled (waypoint `initial`)
  std::vector<Keypoint> keypoints;
  std::shared_ptr<const scene::Esdf> esdf;
  std::vector<math::Pose> esdf_poses;  // object poses the cached ESDF was built for
  std::vector<int> esdf_held;
  std::unique_ptr<Renderer> renderer;
  cv::VideoWriter video;
  int video_camera = -1;
  double next_frame = 0;

  ~Impl() {
    if (video_data) mj_deleteData(video_data);
    if (d) mj_deleteData(d);
  }

  mjModel* m() const { return model.get(); }

  // ---- scene (mujoco_env_scene.cpp) ----
  void build();
  // Free bodies of the worldbody that are not task objects and whose names start with `prefix`.
  std::vector<int> loose_bodies(const std::string& prefix) const;
  void build_carried();
  // The cloth nodes of task.cloths (names <prefix><row>_<col>), their cells and per-arm grasp connects.
  void build_cloths();
  // Names (task keypoints, disturbances, the person's hands) to object ids.
  void build_targets();
  // The object id of the cloth node named `body`; throws TaskError naming task.yaml and `where` if there is none.
  int node_id(const std::string& body, const std::string& where) const;

  // ---- success monitors (mujoco_env_success.cpp) ----
  void build_monitors();
  // Starts the run's measurements: reference poses now, maxima zero.
  void reset_monitors();
  // A geom of an arm or of an object an arm holds (what "the robot pushed it" counts).
  bool robot_side(int g) const;
  // The arm whose side geom g is on (its own links, or the object it holds), or -1 (no_self_collision).
  int arm_side(int g) const;
  std::string geom_label(int g) const;  // unnamed geoms (the arm's meshes) by their body
  // After each physics step: the maxima of not_disturbed, upright and no_self_collision.
  void update_monitors();
  // A scripted disturbance of `object` ended: where it left it is the new reference of not_disturbed.
  void rebase_monitors(int object);

  // ---- state (inline; joints and apply_ctrl in mujoco_env_control.cpp) ----
  math::Pose ee(int a) const { return internal::site_pose(d, arms[a].ee_site); }
  double opening(int a) const { return d->qpos[arms[a].finger_qpos[0]] + d->qpos[arms[a].finger_qpos[1]]; }
  Eigen::VectorXd joints(int a) const;
  void apply_ctrl();
  void set_free_pose(int object, const math::Pose& p) {
    internal::write_free(d, objects[object].qpos, objects[object].dof, p);
  }
  math::Pose free_pose(int object) const { return internal::read_free(d, objects[object].qpos); }

  // ---- object ids, cloth nodes included (mujoco_env_scene.cpp) ----
  int num_ids() const { return int(objects.size() + cloth_nodes.size()); }
  int node_of(int id) const { return id >= int(objects.size()) ? id - int(objects.size()) : -1; }
  int body_of(int id) const { return node_of(id) >= 0 ? cloth_nodes[node_of(id)].body : objects[id].body; }
  // A free object's pose, or a cloth node's position (identity orientation: nodes never turn).
  math::Pose pose_of(int id) const;
  void set_pose_of(int id, const math::Pose& p);  // velocity zeroed; a node takes only the position
  double cloth_area(int cloth) const;             // m², now (sim/cloth.hpp covered_area)
  // Seeded reset: each of the cloths' deformations turns its part by a drawn angle (before the scene settles).
  void deform_cloths(std::mt19937_64& rng);

  // ---- grasping (mujoco_env_grasp.cpp) ----
  // Releasing an object: the weld goes off, and for gripper_time the object does not collide with the arm
  // (contype 0 keeps its contacts with the table and other objects, whose contype it still meets through its
  // conaffinity). A welded object sits pressed into the finger pads; without this window the stored
  // penetration kicks it out of the hand when the weld lets go.
  void release(int a);
  void restore_released_contacts(bool now = false);
  // Attaches `object` (an object id, a cloth node's included) to arm a's hand.
  void weld(int a, int object);
  void weld_object(int a, int object);  // a free object: its weld equality at the current relative pose
  void grasp_cloth(int a);              // a closing arm a attaches the cloth node a finger reaches (if any)
  double object_sdf(int object, const Eigen::Vector3d& p) const;
  // Any point of the closing region (finger pads' span × the current opening) within grasp_margin of the object.
  bool between_fingers(int a, int object) const;
  bool finger_touches(int a, int object) const;
  // Assisted grasp: a closing gripper welds an object between its fingers once a finger touches it or the
  // fingers have been closing for gripper_time.
  void update_grasps();

  // ---- disturbances (mujoco_env_disturb.cpp) ----
  // Per axis, +1 or -1: -1 in x or y where one of the disturbance's offsets from `start` would take the object
  // outside its pose_range (and the mirrored ones would not), so it is moved the same distance the other way.
  Eigen::Vector3d offset_signs(const Disturbance& dd, const Eigen::Vector3d& start) const;
  void apply_disturbances();
  // The person's hands: each node where hand_position puts it now, or where a disturbance left it; a node a
  // disturbance is moving is left to it.
  void apply_person();
  // Reset: the hands' start (the nodes as they lie now) and, seeded, the person's shift drawn from rng.
  void start_person(std::mt19937_64* rng);

  // ---- time: the controller's steps (mujoco_env_control.cpp) ----
  // One physics step: disturbances, gravity compensation, mj_step, the monitors, a video frame when one is due.
  void step_once();
  // One controller period (1 / command_rate): the commands applied, `substeps` physics steps, then released
  // objects' contacts restored and grasps updated.
  void command_period();
  // Joint-space motion of one arm's command to q, no joint faster than cfg.reconfigure_speed, the others
  // proportionally (a straight line in joint space); the other arms hold their commands.
  void reconfigure(int a, const Eigen::VectorXd& q);
  // Whether the straight joint-space line from arm a's command to q keeps its hand within cfg.straight_hand_position
  // and straight_hand_rotation of where it is and moves none of its links farther than cfg.straight_sweep (the
  // arm's kinematics along the line, in the scratch data).
  bool straight_reconfiguration_is_short(int a, const Eigen::VectorXd& q);
  void run_for(double seconds);  // command periods, commands held, for `seconds` of simulated time

  // ---- cameras and video (mujoco_env_video.cpp) ----
  Renderer& render();
  int camera(const std::string& name) const;
  std::pair<int, int> resolution(int cam) const;
  // BGR image of camera `cam` rendered from a copy of the state (video_data): leaves `d` as it is.
  cv::Mat frame_of_copy(int cam, int width, int height);
  void write_video_frame();

  // ---- the scene's ESDF (mujoco_env_scene.cpp) ----
  std::shared_ptr<const scene::Esdf> scene_esdf();
};

}  // namespace rekep::sim
