#include "sim/mujoco_env.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <random>
#include <sstream>
#include <stdexcept>

#include "robot/gripper.hpp"
#include "robot/mjcf.hpp"
#include "robot/panda_ik.hpp"
#include "sim/geometry.hpp"
#include "sim/renderer.hpp"

namespace rekep::sim {

namespace {

namespace fs = std::filesystem;
constexpr int kArmDof = 7;
constexpr double kOpenWidth = 0.08;  // m, the Panda hand's full opening

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw TaskError(p.string() + ": cannot open the scene file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

math::Pose body_pose(const mjData* d, int body) {
  math::Pose p;
  p.position = Eigen::Vector3d(d->xpos[3 * body], d->xpos[3 * body + 1], d->xpos[3 * body + 2]);
  p.orientation = math::Quat(d->xquat[4 * body], d->xquat[4 * body + 1], d->xquat[4 * body + 2],
                             d->xquat[4 * body + 3]);
  return p;
}

// The pose in a free joint's qpos (at address qpos) / set it there with zero velocity (dof: its dof address).
math::Pose read_free(const mjData* d, int qpos) {
  math::Pose p;
  p.position = Eigen::Vector3d(d->qpos[qpos], d->qpos[qpos + 1], d->qpos[qpos + 2]);
  p.orientation = math::Quat(d->qpos[qpos + 3], d->qpos[qpos + 4], d->qpos[qpos + 5], d->qpos[qpos + 6]);
  return p;
}

void write_free(mjData* d, int qpos, int dof, const math::Pose& p) {
  for (int i = 0; i < 3; ++i) d->qpos[qpos + i] = p.position[i];
  const math::Quat q = p.orientation.normalized();
  d->qpos[qpos + 3] = q.w();
  d->qpos[qpos + 4] = q.x();
  d->qpos[qpos + 5] = q.y();
  d->qpos[qpos + 6] = q.z();
  for (int i = 0; i < 6; ++i) d->qvel[dof + i] = 0;
}

math::Pose site_pose(const mjData* d, int site) {
  Eigen::Matrix3d R;
  for (int i = 0; i < 9; ++i) R(i / 3, i % 3) = d->site_xmat[9 * site + i];
  math::Pose p;
  p.position = Eigen::Vector3d(d->site_xpos[3 * site], d->site_xpos[3 * site + 1], d->site_xpos[3 * site + 2]);
  p.orientation = math::Quat(R).normalized();
  return p;
}

bool is_primitive(int type) {
  return type == mjGEOM_SPHERE || type == mjGEOM_CAPSULE || type == mjGEOM_CYLINDER || type == mjGEOM_BOX;
}

Primitive primitive(const mjModel* m, const mjData* d, int g) {
  Primitive p;
  switch (m->geom_type[g]) {
    case mjGEOM_SPHERE: p.shape = Shape::sphere; break;
    case mjGEOM_CAPSULE: p.shape = Shape::capsule; break;
    case mjGEOM_CYLINDER: p.shape = Shape::cylinder; break;
    default: p.shape = Shape::box; break;
  }
  p.size = Eigen::Vector3d(m->geom_size[3 * g], m->geom_size[3 * g + 1], m->geom_size[3 * g + 2]);
  for (int i = 0; i < 9; ++i) p.world_R(i / 3, i % 3) = d->geom_xmat[9 * g + i];
  p.world_t = Eigen::Vector3d(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]);
  return p;
}

std::string geom_name(const mjModel* m, int g) {
  const char* n = mj_id2name(m, mjOBJ_GEOM, g);
  return n ? n : "#" + std::to_string(g);
}

bool collides(const mjModel* m, int g) { return m->geom_contype[g] != 0 || m->geom_conaffinity[g] != 0; }

// True when body b is `ancestor` or below it.
bool in_subtree(const mjModel* m, int b, int ancestor) {
  for (; b > 0; b = m->body_parentid[b])
    if (b == ancestor) return true;
  return ancestor == 0;
}

robot::ArmPlacement placement(const TaskArm& a) {
  robot::ArmPlacement p;
  p.prefix = a.prefix;
  p.base.position = a.base_position;
  p.base.orientation = math::Quat(Eigen::AngleAxisd(a.base_yaw, Eigen::Vector3d::UnitZ()));
  return p;
}

}  // namespace

struct MujocoEnv::Impl {
  struct Arm {
    robot::ArmNames names;
    std::shared_ptr<const robot::InverseKinematics> ik;
    int qpos[kArmDof] = {}, dof[kArmDof] = {}, act[kArmDof] = {};
    int finger_qpos[2] = {}, gripper_act = -1, ee_site = -1, hand_body = -1, base_body = -1;
    std::vector<int> finger_geoms;                  // collision geoms of the fingers
    Eigen::Matrix3Xd gripper_points;                // m, EE frame: robot::gripper_collision_points (open hand)
    Eigen::Vector3d pad_half{0.0225, 0.01, 0.01};  // m, half extent of the finger pads in the EE frame (x, -, z)
    std::vector<int> weld;                          // equality id per object
    Eigen::VectorXd q_cmd;
    double grip_cmd = kOpenWidth;
    double closing_since = -1;  // s, time the close command started; -1 = not closing
    int held = -1;
    explicit Arm(const std::string& prefix) : names(prefix) {}
  };
  struct Object {
    int body = -1, qpos = -1, dof = -1;
    std::vector<int> geoms;                   // collision geoms
    std::vector<int> contype;                 // their contype as the scene defines it
    double released_at = -1;                  // s, time of the last release (-1: none pending)
    std::vector<Eigen::Vector3d> surface;     // body frame, for collision points while held
  };
  struct Keypoint {
    int object = -1;
    Eigen::Vector3d local;  // body frame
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
  mjData* video_data = nullptr;  // scratch copy of d that video frames are rendered from
  std::vector<Arm> arms;
  std::vector<Object> objects;
  std::vector<int> geom_object;          // per geom: object id or -1
  std::vector<int> static_geoms;         // ESDF geoms that are not objects (table, …)
  std::vector<int> camera_ids;           // per task camera
  int substeps = 25;
  long steps = 0;
  int stage = 0;
  double stage_start = 0;
  std::vector<DisturbanceState> disturbances;
  std::vector<bool> grasp_blocked;       // per object: a release disturbance is moving it
  std::vector<bool> scripted;            // per object: a disturbance is moving it now
  // Per success condition, what is measured over the run (since reset): not_disturbed's bodies and maxima,
  // upright's largest tilt away from its frame object, particles_in's bodies.
  struct Monitor {
    std::vector<int> bodies;              // body ids (not_disturbed, particles_in)
    std::vector<int> body_object;         // per body: its object index or -1 (not_disturbed)
    std::vector<char> watched_geom;       // per geom: in a watched body's subtree (not_disturbed)
    std::vector<math::Pose> reference;    // per body: pose at reset or after a scripted disturbance of it
    double displacement = 0, rotation = 0, force = 0;  // maxima since reset: m, rad, N
    double force_time = 0;                // s, when the largest contact force acted (not_disturbed)
    std::string force_pair;               // the two geoms of that contact, robot side first
    double tilt = 0;                      // upright: largest tilt since reset while away from the frame object, rad
    double contact_time = 0;              // s, simulated time with the arms overlapping (no_self_collision)
    int contacts = 0;                     // physics steps with an overlap (no_self_collision)
    double depth = 0;                     // m, deepest overlap since reset (no_self_collision)
  };
  std::vector<Monitor> monitors;          // per task.success entry
  struct Carried {
    int object = -1, qpos = -1, dof = -1;  // the carrying object; the carried body's free joint addresses
  };
  std::vector<Carried> carried;           // bodies that follow their object's drawn pose at reset
  std::vector<char> arm_geom;             // per geom: part of an arm (its bodies below the arm's base)
  std::vector<int> geom_arm;              // per geom: the index of the arm it belongs to, or -1
  std::vector<std::vector<int>> arm_collision_geoms;  // per arm: its collision geoms (no_self_collision)
  std::vector<math::Pose> initial_poses;  // per object: its pose once reset() settled (waypoint `initial`)
  std::vector<Keypoint> keypoints;
  std::shared_ptr<const scene::Esdf> esdf;
  std::vector<math::Pose> esdf_poses;    // object poses the cached ESDF was built for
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

  // ---- construction ----
  void build() {
    if (task.arms.size() != arms.size())
      throw std::invalid_argument("MujocoEnv: task has " + std::to_string(task.arms.size()) + " arms but " +
                                  std::to_string(arms.size()) + " IK solvers were given");
    std::string scene = read_file(task.scene);
    // Grasp welds (inactive), one per arm and object, added to the scene before the arms are composed in.
    std::string welds = "<equality>";
    for (const TaskArm& a : task.arms)
      for (const TaskObject& o : task.objects)
        welds += "<weld name=\"" + a.prefix + "grasp_" + o.name + "\" body1=\"" + a.prefix + "hand\" body2=\"" +
                 o.name + "\" active=\"false\"/>";
    welds += "</equality>";
    const std::size_t end = scene.rfind("</mujoco>");
    if (end == std::string::npos) throw TaskError(task.scene.string() + ": not an MJCF document (no </mujoco>)");
    scene.insert(end, welds);
    std::vector<robot::ArmPlacement> placements;
    for (const TaskArm& a : task.arms) placements.push_back(placement(a));
    model = robot::load_mjcf(robot::compose_mjcf(scene, task.scene.string(), placements), task.scene.string());
    d = mj_makeData(m());
    const mjModel* mm = m();
    const auto id = [&](int type, const std::string& name, const char* what) {
      const int i = mj_name2id(mm, type, name.c_str());
      if (i < 0) throw TaskError(task.scene.string() + ": the composed scene has no " + what + " '" + name + "'");
      return i;
    };
    substeps = std::max(1, int(std::lround(1.0 / (cfg.command_rate * mm->opt.timestep))));

    for (std::size_t a = 0; a < arms.size(); ++a) {
      Arm& arm = arms[a];
      if (!arm.ik || arm.ik->dof() != kArmDof)
        throw std::invalid_argument("MujocoEnv: arm " + std::to_string(a) + " needs a 7-DoF IK solver");
      for (int j = 0; j < kArmDof; ++j) {
        const int jn = id(mjOBJ_JOINT, arm.names.joint(j + 1), "joint");
        arm.qpos[j] = mm->jnt_qposadr[jn];
        arm.dof[j] = mm->jnt_dofadr[jn];
        arm.act[j] = id(mjOBJ_ACTUATOR, arm.names.actuator(j + 1), "actuator");
      }
      for (int f = 0; f < 2; ++f)
        arm.finger_qpos[f] = mm->jnt_qposadr[id(mjOBJ_JOINT, arm.names.finger_joint[f], "joint")];
      arm.gripper_act = id(mjOBJ_ACTUATOR, arm.names.gripper, "actuator");
      arm.ee_site = id(mjOBJ_SITE, arm.names.ee, "site");
      arm.hand_body = id(mjOBJ_BODY, arm.names.hand, "body");
      arm.base_body = id(mjOBJ_BODY, arm.names.base, "body");
      const int f0 = id(mjOBJ_BODY, arm.names.finger_body[0], "body");
      const int f1 = id(mjOBJ_BODY, arm.names.finger_body[1], "body");
      for (int g = 0; g < mm->ngeom; ++g) {
        if (!collides(mm, g)) continue;
        const int b = mm->geom_bodyid[g];
        if (b == f0 || b == f1) {
          arm.finger_geoms.push_back(g);
          // Pad extent from the finger box: length along the approach axis, width across.
          if (mm->geom_type[g] == mjGEOM_BOX)
            arm.pad_half = Eigen::Vector3d(mm->geom_size[3 * g + 2], 0, mm->geom_size[3 * g]);
        }
      }
      arm.gripper_points = robot::gripper_collision_points().points;
      for (const TaskObject& o : task.objects) arm.weld.push_back(id(mjOBJ_EQUALITY, task.arms[a].prefix + "grasp_" + o.name, "equality"));
    }

    geom_object.assign(mm->ngeom, -1);
    for (std::size_t i = 0; i < task.objects.size(); ++i) {
      Object o;
      o.body = id(mjOBJ_BODY, task.objects[i].name, "body");
      const int j = mm->body_jntadr[o.body];
      if (mm->body_parentid[o.body] != 0 || mm->body_jntnum[o.body] < 1 || mm->jnt_type[j] != mjJNT_FREE)
        throw TaskError(task.scene.string() + ": object '" + task.objects[i].name +
                        "' must be a body of the worldbody with a free joint");
      o.qpos = mm->jnt_qposadr[j];
      o.dof = mm->jnt_dofadr[j];
      for (int g = 0; g < mm->ngeom; ++g) {
        if (!in_subtree(mm, mm->geom_bodyid[g], o.body)) continue;
        geom_object[g] = int(i);
        if (!collides(mm, g)) continue;
        if (!is_primitive(mm->geom_type[g]))
          throw TaskError(task.scene.string() + ": geom '" + geom_name(mm, g) +
                          "' of object '" + task.objects[i].name +
                          "': only sphere, capsule, cylinder and box geoms are supported");
        o.geoms.push_back(g);
        o.contype.push_back(mm->geom_contype[g]);
      }
      if (o.geoms.empty()) throw TaskError(task.scene.string() + ": object '" + task.objects[i].name + "' has no collision geoms");
      objects.push_back(std::move(o));
    }
    arm_geom.assign(mm->ngeom, 0);
    geom_arm.assign(mm->ngeom, -1);
    for (int g = 0; g < mm->ngeom; ++g) {
      const int b = mm->geom_bodyid[g];
      bool robot = false;
      for (std::size_t a = 0; a < arms.size(); ++a)
        if (in_subtree(mm, b, arms[a].base_body)) robot = true, geom_arm[g] = int(a);
      arm_geom[g] = robot;
      // Free bodies that are not task objects (a pour's particles) move with what holds them: not in the ESDF.
      const int root = mm->body_rootid[b];
      const bool loose = root > 0 && mm->body_jntnum[root] > 0 && mm->jnt_type[mm->body_jntadr[root]] == mjJNT_FREE;
      if (robot || loose || geom_object[g] >= 0 || !collides(mm, g) || mm->geom_type[g] == mjGEOM_PLANE) continue;
      if (!is_primitive(mm->geom_type[g]))
        throw TaskError(task.scene.string() + ": geom '" + geom_name(mm, g) +
                        "': only plane, sphere, capsule, cylinder and box geoms are supported in the scene");
      static_geoms.push_back(g);
    }
    arm_collision_geoms.assign(arms.size(), {});
    for (int g = 0; g < mm->ngeom; ++g)
      if (geom_arm[g] >= 0 && collides(mm, g)) arm_collision_geoms[geom_arm[g]].push_back(g);
    for (const TaskCamera& c : task.cameras) camera_ids.push_back(id(mjOBJ_CAMERA, c.name, "camera"));
    grasp_blocked.assign(objects.size(), false);
    scripted.assign(objects.size(), false);
    build_carried();
    build_monitors();
  }
  // Free bodies of the worldbody that are not task objects and whose names start with `prefix`.
  std::vector<int> loose_bodies(const std::string& prefix) const {
    const mjModel* mm = m();
    std::vector<int> out;
    for (int b = 1; b < mm->nbody; ++b) {
      const char* n = mj_id2name(mm, mjOBJ_BODY, b);
      const bool free = mm->body_parentid[b] == 0 && mm->body_jntnum[b] > 0 && mm->jnt_type[mm->body_jntadr[b]] == mjJNT_FREE;
      if (free && n && std::string(n).rfind(prefix, 0) == 0 && task.object_index(n) < 0) out.push_back(b);
    }
    return out;
  }
  void build_carried() {
    for (std::size_t i = 0; i < task.objects.size(); ++i) {
      if (task.objects[i].carries.empty()) continue;
      for (int b : loose_bodies(task.objects[i].carries)) {
        const int j = m()->body_jntadr[b];
        carried.push_back({int(i), m()->jnt_qposadr[j], m()->jnt_dofadr[j]});
      }
      if (carried.empty() || carried.back().object != int(i))
        throw TaskError((task.dir / "task.yaml").string() + ": objects[" + std::to_string(i) + "].carries: no free body of the scene is named '" +
                        task.objects[i].carries + "…'");
    }
  }
  void build_monitors() {
    const mjModel* mm = m();
    const std::string file = (task.dir / "task.yaml").string();
    for (std::size_t i = 0; i < task.success.size(); ++i) {
      const SuccessCondition& c = task.success[i];
      const std::string where = file + ": success[" + std::to_string(i) + "] (" + c.name + ")";
      Monitor mon;
      if (c.kind == ConditionKind::not_disturbed) {
        mon.watched_geom.assign(mm->ngeom, 0);
        for (const std::string& name : c.bodies) {
          const int b = mj_name2id(mm, mjOBJ_BODY, name.c_str());
          if (b <= 0) throw TaskError(where + ".bodies: the scene has no body '" + name + "'");
          mon.bodies.push_back(b);
          mon.body_object.push_back(task.object_index(name));
          for (int g = 0; g < mm->ngeom; ++g) mon.watched_geom[g] |= in_subtree(mm, mm->geom_bodyid[g], b);
        }
      } else if (c.kind == ConditionKind::particles_in) {
        mon.bodies = loose_bodies(c.particles);
        if (mon.bodies.empty())
          throw TaskError(where + ".particles: no free body of the scene is named '" + c.particles + "…'");
      }
      monitors.push_back(std::move(mon));
    }
  }
  // Starts the run's measurements: reference poses now, maxima zero.
  void reset_monitors() {
    for (Monitor& mon : monitors) {
      mon.reference.clear();
      for (int b : mon.bodies) mon.reference.push_back(body_pose(d, b));
      mon.displacement = mon.rotation = mon.force = mon.tilt = mon.force_time = mon.contact_time = mon.depth = 0;
      mon.contacts = 0;
      mon.force_pair.clear();
    }
  }
  // A geom of an arm or of an object an arm holds (what "the robot pushed it" counts).
  bool robot_side(int g) const {
    if (arm_geom[g]) return true;
    const int o = geom_object[g];
    return o >= 0 && std::any_of(arms.begin(), arms.end(), [&](const Arm& a) { return a.held == o; });
  }
  // The arm whose side geom g is on (its own links, or the object it holds), or -1 (no_self_collision).
  int arm_side(int g) const {
    if (geom_arm[g] >= 0) return geom_arm[g];
    const int o = geom_object[g];
    if (o < 0) return -1;
    for (std::size_t a = 0; a < arms.size(); ++a)
      if (arms[a].held == o) return int(a);
    return -1;
  }
  std::string geom_label(int g) const {  // unnamed geoms (the arm's meshes) by their body
    const char* b = mj_id2name(m(), mjOBJ_BODY, m()->geom_bodyid[g]);
    return geom_name(m(), g) + " (" + (b ? b : "?") + ")";
  }
  // After each physics step: the maxima of not_disturbed, upright and no_self_collision.
  void update_monitors() {
    for (std::size_t i = 0; i < monitors.size(); ++i) {
      Monitor& mon = monitors[i];
      const SuccessCondition& c = task.success[i];
      if (c.kind == ConditionKind::not_disturbed) {
        for (std::size_t k = 0; k < mon.bodies.size(); ++k) {
          const int o = mon.body_object[k];
          if (o >= 0 && scripted[o]) continue;  // a scripted disturbance is moving it: not the arm's doing
          const math::Pose p = body_pose(d, mon.bodies[k]);
          mon.displacement = std::max(mon.displacement, (p.position - mon.reference[k].position).norm());
          mon.rotation = std::max(mon.rotation, math::rotation_distance(p.orientation, mon.reference[k].orientation));
        }
        for (int k = 0; k < d->ncon; ++k) {
          const int g1 = d->contact[k].geom1, g2 = d->contact[k].geom2;
          if (!((robot_side(g1) && mon.watched_geom[g2]) || (robot_side(g2) && mon.watched_geom[g1]))) continue;
          mjtNum f[6];
          mj_contactForce(m(), d, k, f);
          const double fn = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
          if (fn <= mon.force) continue;
          mon.force = fn;
          mon.force_time = d->time;
          const bool first = robot_side(g1) && mon.watched_geom[g2];
          mon.force_pair = geom_label(first ? g1 : g2) + " on " + geom_label(first ? g2 : g1);
        }
      } else if (c.kind == ConditionKind::no_self_collision) {
        // The arm model's geoms do not collide with another arm's (contype 2, conaffinity 1: an arm never touches
        // itself, so neither another arm), so overlaps are found here by MuJoCo's narrow phase, pair by pair.
        std::array<std::vector<int>, 2> side;
        for (int a = 0; a < 2 && a < int(arms.size()); ++a) {
          side[a] = arm_collision_geoms[a];
          if (arms[a].held >= 0)
            side[a].insert(side[a].end(), objects[arms[a].held].geoms.begin(), objects[arms[a].held].geoms.end());
        }
        double deepest = 0;
        int pair[2] = {-1, -1};
        mjContact con[mjMAXCONPAIR];
        for (int g1 : side[0])
          for (int g2 : side[1]) {
            const Eigen::Map<const Eigen::Vector3d> p1(d->geom_xpos + 3 * g1), p2(d->geom_xpos + 3 * g2);
            if ((p1 - p2).norm() > m()->geom_rbound[g1] + m()->geom_rbound[g2]) continue;
            int a = g1, b = g2;
            if (m()->geom_type[a] > m()->geom_type[b]) std::swap(a, b);
            const mjfCollision f = mjCOLLISIONFUNC[m()->geom_type[a]][m()->geom_type[b]];
            if (!f) continue;
            const int n = f(m(), d, con, a, b, 0);
            for (int k = 0; k < n; ++k)
              if (con[k].dist < 0 && -con[k].dist > deepest) deepest = -con[k].dist, pair[0] = g1, pair[1] = g2;
          }
        if (pair[0] >= 0) {
          ++mon.contacts;
          mon.contact_time += m()->opt.timestep;
          if (deepest > mon.depth) {
            mon.depth = deepest;
            mon.force_time = d->time;
            mon.force_pair = geom_label(pair[0]) + " and " + geom_label(pair[1]);
          }
        }
      } else if (c.kind == ConditionKind::upright) {
        const math::Pose p = free_pose(c.object);
        if (c.frame >= 0 && (p.position - free_pose(c.frame).position).head<2>().norm() <= c.near_radius) continue;
        mon.tilt = std::max(mon.tilt, std::acos(std::clamp((p.orientation * c.axis).z(), -1.0, 1.0)));
      }
    }
  }
  // A scripted disturbance of `object` ended: where it left it is the new reference of not_disturbed.
  void rebase_monitors(int object) {
    for (Monitor& mon : monitors)
      for (std::size_t k = 0; k < mon.body_object.size(); ++k)
        if (mon.body_object[k] == object) mon.reference[k] = body_pose(d, mon.bodies[k]);
  }

  // ---- state ----
  math::Pose ee(int a) const { return site_pose(d, arms[a].ee_site); }
  double opening(int a) const { return d->qpos[arms[a].finger_qpos[0]] + d->qpos[arms[a].finger_qpos[1]]; }
  Eigen::VectorXd joints(int a) const {
    Eigen::VectorXd q(kArmDof);
    for (int j = 0; j < kArmDof; ++j) q[j] = d->qpos[arms[a].qpos[j]];
    return q;
  }
  void apply_ctrl() {
    for (Arm& arm : arms) {
      for (int j = 0; j < kArmDof; ++j) d->ctrl[arm.act[j]] = arm.q_cmd[j];
      d->ctrl[arm.gripper_act] = arm.grip_cmd;
    }
  }
  void set_free_pose(int object, const math::Pose& p) { write_free(d, objects[object].qpos, objects[object].dof, p); }
  math::Pose free_pose(int object) const { return read_free(d, objects[object].qpos); }

  // ---- grasping ----
  // Releasing an object: the weld goes off, and for gripper_time the object does not collide with the arm
  // (contype 0 keeps its contacts with the table and other objects, whose contype it still meets through its
  // conaffinity). A welded object sits pressed into the finger pads; without this window the stored
  // penetration kicks it out of the hand when the weld lets go.
  void release(int a) {
    Arm& arm = arms[a];
    if (arm.held >= 0) {
      m()->eq_active[arm.weld[arm.held]] = 0;
      Object& o = objects[arm.held];
      for (int g : o.geoms) m()->geom_contype[g] = 0;
      o.released_at = d->time;
    }
    arm.held = -1;
  }
  void restore_released_contacts(bool now = false) {
    for (Object& o : objects) {
      if (o.released_at < 0 || (!now && d->time - o.released_at < cfg.gripper_time)) continue;
      for (std::size_t i = 0; i < o.geoms.size(); ++i) m()->geom_contype[o.geoms[i]] = o.contype[i];
      o.released_at = -1;
    }
  }
  void weld(int a, int object) {
    Arm& arm = arms[a];
    for (std::size_t b = 0; b < arms.size(); ++b)
      if (arms[b].held == object) release(int(b));
    const math::Pose hand = body_pose(d, arm.hand_body), obj = body_pose(d, objects[object].body);
    const math::Pose rel = hand.inverse() * obj;  // object in the hand frame
    mjtNum* data = m()->eq_data + mjNEQDATA * arm.weld[object];
    // 2.2.2 weld layout: anchor (3), relpose position (3), relpose quaternion w x y z (4), torquescale.
    for (int i = 0; i < 3; ++i) data[i] = 0;
    for (int i = 0; i < 3; ++i) data[3 + i] = rel.position[i];
    data[6] = rel.orientation.w();
    data[7] = rel.orientation.x();
    data[8] = rel.orientation.y();
    data[9] = rel.orientation.z();
    data[10] = 1;
    m()->eq_active[arm.weld[object]] = 1;
    arm.held = object;
    // Hold the fingers where they touch (a light squeeze): a servo driving them into the welded object would
    // store contact energy that flings it away on release.
    arm.grip_cmd = std::max(0.0, opening(a) - 0.002);
  }
  double object_sdf(int object, const Eigen::Vector3d& p) const {
    double best = -1e9;
    for (int g : objects[object].geoms) best = std::max(best, signed_distance(primitive(m(), d, g), p));
    return best;
  }
  // Any point of the closing region (finger pads' span × the current opening) within grasp_margin of the object.
  bool between_fingers(int a, int object) const {
    const Arm& arm = arms[a];
    const math::Pose e = ee(a);
    const double half_open = opening(a) / 2;
    constexpr int nx = 5, ny = 9, nz = 3;
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < ny; ++j)
        for (int k = 0; k < nz; ++k) {
          const Eigen::Vector3d local(-2 * arm.pad_half.x() * i / (nx - 1), half_open * (2.0 * j / (ny - 1) - 1),
                                      arm.pad_half.z() * (2.0 * k / (nz - 1) - 1));
          if (object_sdf(object, e * local) >= -cfg.grasp_margin) return true;
        }
    return false;
  }
  bool finger_touches(int a, int object) const {
    const Arm& arm = arms[a];
    for (int c = 0; c < d->ncon; ++c) {
      const int g1 = d->contact[c].geom1, g2 = d->contact[c].geom2;
      const bool f1 = std::find(arm.finger_geoms.begin(), arm.finger_geoms.end(), g1) != arm.finger_geoms.end();
      const bool f2 = std::find(arm.finger_geoms.begin(), arm.finger_geoms.end(), g2) != arm.finger_geoms.end();
      if ((f1 && geom_object[g2] == object) || (f2 && geom_object[g1] == object)) return true;
    }
    return false;
  }
  // Assisted grasp: a closing gripper welds an object between its fingers once a finger touches it or the
  // fingers have been closing for gripper_time.
  void update_grasps() {
    for (std::size_t a = 0; a < arms.size(); ++a) {
      Arm& arm = arms[a];
      if (arm.closing_since < 0 || arm.held >= 0) continue;
      const bool closed_long = d->time - arm.closing_since >= cfg.gripper_time - 1e-9;
      for (std::size_t o = 0; o < objects.size(); ++o) {
        if (grasp_blocked[o] || !between_fingers(int(a), int(o))) continue;
        if (closed_long || finger_touches(int(a), int(o))) {
          weld(int(a), int(o));
          break;
        }
      }
    }
  }

  // ---- time ----
  // Per axis, +1 or -1: -1 in x or y where one of the disturbance's offsets from `start` would take the object
  // outside its pose_range (and the mirrored ones would not), so it is moved the same distance the other way.
  Eigen::Vector3d offset_signs(const Disturbance& dd, const Eigen::Vector3d& start) const {
    Eigen::Vector3d sign = Eigen::Vector3d::Ones();
    const auto& range = task.objects[dd.object].pose_range;
    if (!range) return sign;
    for (int axis = 0; axis < 2; ++axis) {
      const Eigen::Vector2d& r = axis == 0 ? range->x : range->y;
      const auto leaves = [&](double sgn) {
        for (const Waypoint& w : dd.waypoints) {
          if (!w.offset) continue;
          const double v = start[axis] + sgn * (*w.offset)[axis];
          if (v < r[0] - 1e-9 || v > r[1] + 1e-9) return true;
        }
        return false;
      };
      if (leaves(1) && !leaves(-1)) sign[axis] = -1;
    }
    return sign;
  }
  void apply_disturbances() {
    for (std::size_t i = 0; i < disturbances.size(); ++i) {
      DisturbanceState& s = disturbances[i];
      const Disturbance& dd = task.disturbances[i];
      if (s.done) continue;
      if (!s.active) {
        if (stage != dd.stage || d->time - stage_start < dd.start - 1e-12) continue;
        const bool held = std::any_of(arms.begin(), arms.end(), [&](const Arm& a) { return a.held == dd.object; });
        if (dd.require_grasped && !held) {
          s.done = true;
          continue;
        }
        s.active = true;
        s.t0 = d->time;
        const math::Pose start = free_pose(dd.object);
        const Eigen::Vector3d sign = offset_signs(dd, start.position);
        s.poses = {start};
        for (const Waypoint& w : dd.waypoints) {
          math::Pose p = w.initial ? initial_poses[dd.object] : math::Pose{};
          if (!w.initial) {
            p.position = w.position ? *w.position : start.position + sign.cwiseProduct(w.offset.value_or(Eigen::Vector3d::Zero()));
            p.orientation = w.euler ? math::euler_xyz_to_quat(*w.euler)
                                    : math::Quat(Eigen::AngleAxisd(w.yaw, Eigen::Vector3d::UnitZ())) * start.orientation;
          }
          s.poses.push_back(p);
        }
        if (dd.release) grasp_blocked[dd.object] = true;
        scripted[dd.object] = true;
      }
      if (dd.release)
        for (std::size_t a = 0; a < arms.size(); ++a)
          if (arms[a].held == dd.object) release(int(a));
      const int n = int(s.poses.size()) - 1;
      const double u = std::clamp((d->time - s.t0) / dd.duration, 0.0, 1.0) * n;
      const int seg = std::min(int(u), n - 1);
      set_free_pose(dd.object, math::interpolate(s.poses[seg], s.poses[seg + 1], u - seg));
      if (u >= n) {
        s.active = false;
        s.done = true;
        grasp_blocked[dd.object] = false;
        scripted[dd.object] = false;
        rebase_monitors(dd.object);
      }
    }
  }
  void step_once() {
    apply_disturbances();
    // Gravity and Coriolis compensation of the arm (as a joint impedance controller on a real Panda).
    for (const Arm& arm : arms)
      for (int j = 0; j < kArmDof; ++j) d->qfrc_applied[arm.dof[j]] = d->qfrc_bias[arm.dof[j]];
    mj_step(m(), d);
    ++steps;
    update_monitors();
    if (video.isOpened() && d->time + 1e-9 >= next_frame) {
      write_video_frame();
      next_frame += 1.0 / cfg.video_fps;
    }
  }
  void command_period() {
    apply_ctrl();
    for (int k = 0; k < substeps; ++k) step_once();
    restore_released_contacts();
    update_grasps();
  }
  // Joint-space motion of one arm's command to q, no joint faster than cfg.reconfigure_speed, the others
  // proportionally (a straight line in joint space); the other arms hold their commands.
  void reconfigure(int a, const Eigen::VectorXd& q) {
    const Eigen::VectorXd from = arms[a].q_cmd;
    const double per_period = cfg.reconfigure_speed / cfg.command_rate;
    const int n = std::max(1, int(std::ceil((q - from).cwiseAbs().maxCoeff() / per_period)));
    for (int k = 1; k <= n; ++k) {
      arms[a].q_cmd = from + (q - from) * (double(k) / n);
      command_period();
    }
  }
  void run_for(double seconds) {
    const double t_end = d->time + seconds;
    while (d->time < t_end - 1e-9) command_period();
  }

  // ---- rendering ----
  Renderer& render() {
    if (!renderer) {
      int w = cfg.video_width, h = cfg.video_height;
      for (const TaskCamera& c : task.cameras) {
        w = std::max(w, c.width);
        h = std::max(h, c.height);
      }
      // Segmentation ids: objects by index, the arms' geoms perception::kRobotSegment, the rest -1.
      std::vector<int> segment = geom_object;
      for (int g = 0; g < m()->ngeom; ++g)
        for (const Arm& arm : arms)
          if (in_subtree(m(), m()->geom_bodyid[g], arm.base_body)) segment[g] = perception::kRobotSegment;
      renderer = std::make_unique<Renderer>(m(), w, h, std::move(segment));
    }
    return *renderer;
  }
  int camera(const std::string& name) const {
    const int c = mj_name2id(m(), mjOBJ_CAMERA, name.c_str());
    if (c < 0) {
      std::string names;
      for (int i = 0; i < m()->ncam; ++i) names += std::string(names.empty() ? "" : ", ") + mj_id2name(m(), mjOBJ_CAMERA, i);
      throw std::invalid_argument("unknown camera '" + name + "' (the scene has: " + names + ")");
    }
    return c;
  }
  std::pair<int, int> resolution(int cam) const {
    for (std::size_t i = 0; i < camera_ids.size(); ++i)
      if (camera_ids[i] == cam) return {task.cameras[i].width, task.cameras[i].height};
    return {640, 480};
  }
  void write_video_frame() {
    // Rendered from a copy of the state: computing anything on `d` between steps (mj_forward's solver warm
    // start, the kinematics the grasp checks read) would make a recorded run drift from the same run unrecorded.
    if (!video_data) video_data = mj_makeData(m());
    mj_copyData(video_data, m(), d);
    mj_kinematics(m(), video_data);
    mj_comPos(m(), video_data);
    mj_camlight(m(), video_data);
    const perception::CameraFrame f =
        render().render(video_data, video_camera, cfg.video_width, cfg.video_height, false);
    cv::Mat bgr;
    cv::cvtColor(f.rgb, bgr, cv::COLOR_RGB2BGR);
    video.write(bgr);
  }

  // ---- ESDF ----
  std::shared_ptr<const scene::Esdf> scene_esdf() {
    std::vector<math::Pose> poses;
    std::vector<int> held;
    for (std::size_t o = 0; o < objects.size(); ++o) poses.push_back(body_pose(d, objects[o].body));
    for (const Arm& a : arms) held.push_back(a.held);
    bool stale = !esdf || held != esdf_held;
    for (std::size_t o = 0; !stale && o < objects.size(); ++o)
      stale = (poses[o].position - esdf_poses[o].position).norm() > cfg.esdf_move_tolerance ||
              math::rotation_distance(poses[o].orientation, esdf_poses[o].orientation) > 10 * cfg.esdf_move_tolerance;
    if (!stale) return esdf;
    std::vector<Primitive> prims;
    for (int g : static_geoms) prims.push_back(primitive(m(), d, g));
    for (std::size_t o = 0; o < objects.size(); ++o) {
      if (std::find(held.begin(), held.end(), int(o)) != held.end()) continue;
      for (int g : objects[o].geoms) prims.push_back(primitive(m(), d, g));
    }
    // Largest first: the table's distance then prunes most of the small geoms (union_signed_distance).
    std::sort(prims.begin(), prims.end(),
              [](const Primitive& a, const Primitive& b) { return a.bounding_radius() > b.bounding_radius(); });
    const scene::GridSpec spec = scene::GridSpec::covering(task.workspace_min, task.workspace_max, cfg.esdf_voxel_size);
    esdf = std::make_shared<const scene::Esdf>(scene::Esdf::from_function(spec, [&](const Eigen::Vector3d& p) {
      return prims.empty() ? -1.0 : union_signed_distance(prims, p);
    }));
    esdf_poses = poses;
    esdf_held = held;
    return esdf;
  }
};

MujocoEnv::MujocoEnv(Task task, std::vector<std::shared_ptr<const robot::InverseKinematics>> ik, SimConfig config)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.task = std::move(task);
  s.cfg = config;
  for (std::size_t a = 0; a < ik.size(); ++a) {
    s.arms.emplace_back(a < s.task.arms.size() ? s.task.arms[a].prefix : "");
    s.arms.back().ik = ik[a];
  }
  s.build();
  reset();
}

MujocoEnv::~MujocoEnv() = default;

int MujocoEnv::num_arms() const { return int(impl_->arms.size()); }

agent::Workspace MujocoEnv::workspace() const { return {impl_->task.workspace_min, impl_->task.workspace_max}; }

void MujocoEnv::reset(std::optional<std::uint64_t> seed) {
  Impl& s = *impl_;
  mjModel* m = s.m();
  mj_resetData(m, s.d);
  s.steps = 0;
  s.restore_released_contacts(true);
  for (Impl::Arm& arm : s.arms) {
    for (int w : arm.weld) m->eq_active[w] = 0;
    arm.held = -1;
    arm.closing_since = -1;
    arm.q_cmd = arm.ik->reset_posture();
    for (int j = 0; j < kArmDof; ++j) s.d->qpos[arm.qpos[j]] = arm.q_cmd[j];
    for (int f = 0; f < 2; ++f) s.d->qpos[arm.finger_qpos[f]] = kOpenWidth / 2;
    arm.grip_cmd = kOpenWidth;
  }
  if (seed) {
    std::mt19937_64 rng(*seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const auto draw = [&](const Eigen::Vector2d& r) { return r[0] + (r[1] - r[0]) * u(rng); };
    std::vector<math::Pose> defaults;
    for (std::size_t o = 0; o < s.objects.size(); ++o) defaults.push_back(s.free_pose(int(o)));
    for (int attempt = 0;; ++attempt) {
      if (attempt == 1000)
        throw TaskError(s.task.dir.string() + "/task.yaml: min_object_separation cannot be met by the pose ranges");
      std::vector<math::Pose> poses = defaults;
      for (std::size_t o = 0; o < s.objects.size(); ++o) {
        const auto& r = s.task.objects[o].pose_range;
        if (!r) continue;
        poses[o].position.x() = draw(r->x);
        poses[o].position.y() = draw(r->y);
        poses[o].orientation = math::Quat(Eigen::AngleAxisd(draw(r->yaw), Eigen::Vector3d::UnitZ())) * defaults[o].orientation;
      }
      bool ok = true;
      for (std::size_t a = 0; a < poses.size(); ++a)
        for (std::size_t b = a + 1; b < poses.size(); ++b)
          ok = ok && (poses[a].position - poses[b].position).head<2>().norm() >= s.task.min_object_separation;
      if (!ok) continue;
      for (std::size_t o = 0; o < poses.size(); ++o) s.set_free_pose(int(o), poses[o]);
      // Carried bodies keep their scene pose relative to their object.
      for (const Impl::Carried& c : s.carried)
        write_free(s.d, c.qpos, c.dof, poses[c.object] * defaults[c.object].inverse() * read_free(s.d, c.qpos));
      break;
    }
  }
  s.apply_ctrl();
  mj_forward(m, s.d);
  s.reset_monitors();  // measured from here while the objects settle, then afresh once they rest
  s.stage = 0;
  s.stage_start = 0;
  s.disturbances.assign(s.task.disturbances.size(), {});
  if (s.task.one_disturbance_per_trial && s.disturbances.size() > 1) {
    // One disturbance a trial, drawn from the seed (its own stream: the pose draws stay as they were).
    const std::size_t keep = seed ? std::mt19937_64(*seed ^ 0x9e3779b97f4a7c15ULL)() % s.disturbances.size() : 0;
    for (std::size_t i = 0; i < s.disturbances.size(); ++i) s.disturbances[i].done = i != keep;
  }
  s.grasp_blocked.assign(s.objects.size(), false);
  s.scripted.assign(s.objects.size(), false);
  s.keypoints.clear();
  s.esdf.reset();
  s.run_for(0.2);  // let the objects settle on the table
  s.reset_monitors();
  s.initial_poses.clear();
  for (std::size_t o = 0; o < s.objects.size(); ++o) s.initial_poses.push_back(s.free_pose(int(o)));
}

void MujocoEnv::set_stage(int stage) {
  if (stage == impl_->stage) return;
  impl_->stage = stage;
  impl_->stage_start = impl_->d->time;
}

math::Points3 MujocoEnv::register_keypoints(const math::Points3& keypoints) {
  Impl& s = *impl_;
  mj_forward(s.m(), s.d);
  math::Points3 snapped(keypoints.rows(), 3);
  std::vector<Impl::Keypoint> registered;
  for (Eigen::Index i = 0; i < keypoints.rows(); ++i) {
    const Eigen::Vector3d p = keypoints.row(i).transpose();
    if (!p.allFinite()) throw std::invalid_argument("register_keypoints: keypoint " + std::to_string(i) + " is not finite");
    double best = std::numeric_limits<double>::infinity();
    Eigen::Vector3d best_point = p;
    int best_object = -1;
    for (std::size_t o = 0; o < s.objects.size(); ++o)
      for (int g : s.objects[o].geoms) {
        const Eigen::Vector3d c = closest_surface_point(primitive(s.m(), s.d, g), p);
        if ((c - p).norm() < best) {
          best = (c - p).norm();
          best_point = c;
          best_object = int(o);
        }
      }
    const math::Pose body = body_pose(s.d, s.objects[best_object].body);
    registered.push_back({best_object, body.inverse() * best_point});
    snapped.row(i) = best_point.transpose();
  }
  s.keypoints = std::move(registered);
  return snapped;
}

math::Points3 MujocoEnv::annotated_keypoints() const {
  const Impl& s = *impl_;
  math::Points3 k(s.task.keypoints.size(), 3);
  for (std::size_t i = 0; i < s.task.keypoints.size(); ++i)
    k.row(i) = (object_pose(s.task.keypoints[i].object) * s.task.keypoints[i].local).transpose();
  return k;
}

agent::Observation MujocoEnv::observe() {
  Impl& s = *impl_;
  mj_forward(s.m(), s.d);
  agent::Observation obs;
  obs.time = s.d->time;
  for (std::size_t a = 0; a < s.arms.size(); ++a) {
    agent::ArmState st;
    st.ee_pose = s.ee(int(a));
    st.joints = s.joints(int(a));
    st.gripper_opening = s.opening(int(a));
    st.held_object = s.arms[a].held;
    obs.arms.push_back(st);
  }
  obs.keypoints.resize(s.keypoints.size(), 3);
  for (std::size_t i = 0; i < s.keypoints.size(); ++i) {
    const Impl::Keypoint& k = s.keypoints[i];
    obs.keypoints.row(i) = (body_pose(s.d, s.objects[k.object].body) * k.local).transpose();
    obs.keypoint_object.push_back(k.object);
  }
  obs.keypoint_valid.assign(s.keypoints.size(), true);
  obs.esdf = s.scene_esdf();
  for (std::size_t a = 0; a < s.arms.size(); ++a) {
    const Impl::Arm& arm = s.arms[a];
    std::vector<Eigen::Vector3d> pts;
    const math::Pose e = obs.arms[a].ee_pose;  // the hand's points (fingers open: the conservative set)
    for (Eigen::Index i = 0; i < arm.gripper_points.cols(); ++i) pts.push_back(e * Eigen::Vector3d(arm.gripper_points.col(i)));
    if (arm.held >= 0) {
      const Impl::Object& o = s.objects[arm.held];
      const int per = std::max(4, s.cfg.held_object_points / int(o.geoms.size()));
      for (int g : o.geoms) {
        const auto p = surface_samples(primitive(s.m(), s.d, g), per);
        pts.insert(pts.end(), p.begin(), p.end());
      }
    }
    math::Points3 P(pts.size(), 3);
    for (std::size_t i = 0; i < pts.size(); ++i) P.row(i) = pts[i].transpose();
    obs.collision_points.push_back(std::move(P));
  }
  return obs;
}

agent::ActionReport MujocoEnv::execute(const agent::Action& action) {
  Impl& s = *impl_;
  if (int(action.targets.size()) != num_arms())
    throw std::invalid_argument("execute: " + std::to_string(action.targets.size()) + " targets for " +
                                std::to_string(num_arms()) + " arms");
  agent::ActionReport rep;
  std::vector<math::Pose> targets = action.targets;
  for (std::size_t a = 0; a < targets.size(); ++a) {
    math::Pose& t = targets[a];
    if (!t.position.allFinite() || !t.orientation.coeffs().allFinite() || t.orientation.norm() < 1e-9) {
      rep.message = "arm " + std::to_string(a) + ": non-finite target";
      return rep;
    }
    t.orientation.normalize();
    const Eigen::Vector3d c = t.position.cwiseMax(s.task.workspace_min).cwiseMin(s.task.workspace_max);
    rep.clipped = rep.clipped || (c - t.position).norm() > 1e-12;
    t.position = c;
  }
  if (action.gripper == agent::Gripper::open)
    for (std::size_t a = 0; a < s.arms.size(); ++a) {
      s.release(int(a));
      s.arms[a].grip_cmd = kOpenWidth;
      s.arms[a].closing_since = -1;
    }
  if (!action.via.empty() && action.via.size() != targets.size())
    throw std::invalid_argument("execute: " + std::to_string(action.via.size()) + " via lists for " +
                                std::to_string(num_arms()) + " arms");
  mj_forward(s.m(), s.d);
  // Each arm's chain: its current pose, the via poses, the target; each leg interpolated at the controller's
  // steps (paper A.2). All arms advance together: step k of n is the same fraction of every arm's steps.
  std::vector<std::vector<math::Pose>> chain(s.arms.size());
  std::vector<std::vector<double>> leg_steps(s.arms.size());
  std::vector<double> total_steps(s.arms.size(), 0.0);
  int n = 1;
  for (std::size_t a = 0; a < s.arms.size(); ++a) {
    chain[a].push_back(s.ee(int(a)));
    if (!action.via.empty())
      for (math::Pose v : action.via[a]) {
        if (!v.position.allFinite() || !v.orientation.coeffs().allFinite() || v.orientation.norm() < 1e-9) continue;
        v.orientation.normalize();
        v.position = v.position.cwiseMax(s.task.workspace_min).cwiseMin(s.task.workspace_max);
        chain[a].push_back(v);
      }
    chain[a].push_back(targets[a]);
    for (std::size_t j = 0; j + 1 < chain[a].size(); ++j) {
      const double dp = (chain[a][j + 1].position - chain[a][j].position).norm();
      const double dr = math::rotation_distance(chain[a][j + 1].orientation, chain[a][j].orientation);
      leg_steps[a].push_back(std::max({dp / s.cfg.interpolate_pos_step, dr / s.cfg.interpolate_rot_step, 1e-9}));
      total_steps[a] += leg_steps[a].back();
    }
    n = std::max(n, int(std::ceil(total_steps[a] - 1e-9)));
  }
  const auto along = [&](std::size_t a, double fraction) {  // the pose `fraction` of the way along arm a's chain
    if (leg_steps[a].size() == 1) return math::interpolate(chain[a][0], chain[a][1], fraction);
    double rest = fraction * total_steps[a];
    for (std::size_t j = 0; j < leg_steps[a].size(); ++j) {
      if (rest <= leg_steps[a][j] || j + 1 == leg_steps[a].size())
        return math::interpolate(chain[a][j], chain[a][j + 1], std::clamp(rest / leg_steps[a][j], 0.0, 1.0));
      rest -= leg_steps[a][j];
    }
    return chain[a].back();
  };
  std::vector<std::string> ik_failure(s.arms.size());
  for (int k = 1; k <= n; ++k) {
    for (std::size_t a = 0; a < s.arms.size(); ++a) {
      Impl::Arm& arm = s.arms[a];
      const math::Pose p = k == n ? targets[a] : along(a, double(k) / n);
      const robot::IkResult r = arm.ik->solve(p, arm.q_cmd);
      const bool valid = r.q.size() == kArmDof && r.q.allFinite();
      bool near = valid && (r.q - arm.q_cmd).cwiseAbs().maxCoeff() <= s.cfg.max_joint_jump;
      if (valid && !near && r.success && action.reconfigure) {
        // The pose lies on another IK branch than the arm's (the seed's descent met a joint limit): move there
        // through joint space at reconfigure_speed, as a position-controlled arm would, then go on along the
        // path. Without it the arm stays where the branch ends and every later action fails the same way.
        if (s.cfg.reconfigure_via_reset) s.reconfigure(int(a), arm.ik->reset_posture());
        s.reconfigure(int(a), r.q);
        ++rep.reconfigurations;
        near = true;
      }
      if (near) arm.q_cmd = r.q;
      if ((!r.success || !near) && ik_failure[a].empty()) {
        std::ostringstream m;
        m << "arm " << a << ": target unreachable at step " << k << "/" << n << " (IK "
          << (near ? "" : "jump refused, ") << "position error " << r.position_error << " m, orientation error "
          << r.orientation_error << " rad)";
        ik_failure[a] = m.str();
      }
    }
    s.command_period();
  }
  // Close once the last pose is commanded, so the object is between the open fingers when they close.
  if (action.gripper == agent::Gripper::close) {
    for (Impl::Arm& arm : s.arms) {
      if (arm.held < 0) arm.grip_cmd = 0;
      if (arm.closing_since < 0) arm.closing_since = s.d->time;
    }
    s.run_for(s.cfg.gripper_time);
  }
  const double ptol = action.precise ? s.cfg.precise_position_tolerance : s.cfg.position_tolerance;
  const double rtol = action.precise ? s.cfg.precise_rotation_tolerance : s.cfg.rotation_tolerance;
  const auto errors = [&] {
    mj_forward(s.m(), s.d);
    double pe = 0, re = 0;
    for (std::size_t a = 0; a < s.arms.size(); ++a) {
      const math::Pose e = s.ee(int(a));
      pe = std::max(pe, (e.position - targets[a].position).norm());
      re = std::max(re, math::rotation_distance(e.orientation, targets[a].orientation));
    }
    return std::pair{pe, re};
  };
  const double t_end = s.d->time + s.cfg.settle_time;
  auto [pe, re] = errors();
  while ((pe > ptol || re > rtol) && s.d->time < t_end - 1e-9) {
    s.command_period();
    std::tie(pe, re) = errors();
  }
  rep.position_error = pe;
  rep.orientation_error = re;
  rep.reached = pe <= ptol && re <= rtol;
  for (const std::string& f : ik_failure)
    if (!f.empty()) rep.message += (rep.message.empty() ? "" : "; ") + f;
  if (!rep.reached && rep.message.empty()) {
    std::ostringstream m;
    m << "not reached within " << s.cfg.settle_time << " s (position error " << pe << " m, orientation error " << re
      << " rad)";
    rep.message = m.str();
  }
  if (rep.reached) rep.message.clear();
  return rep;
}

void MujocoEnv::open_gripper(int arm) {
  Impl& s = *impl_;
  if (arm < 0 || arm >= num_arms()) throw std::out_of_range("open_gripper: no arm " + std::to_string(arm));
  s.release(arm);
  s.arms[arm].grip_cmd = kOpenWidth;
  s.arms[arm].closing_since = -1;
  s.run_for(s.cfg.gripper_time);
}

void MujocoEnv::close_gripper(int arm) {
  Impl& s = *impl_;
  if (arm < 0 || arm >= num_arms()) throw std::out_of_range("close_gripper: no arm " + std::to_string(arm));
  if (s.arms[arm].held < 0) s.arms[arm].grip_cmd = 0;
  if (s.arms[arm].closing_since < 0) s.arms[arm].closing_since = s.d->time;
  s.run_for(s.cfg.gripper_time);
}

void MujocoEnv::sleep(double seconds) {
  if (!(seconds >= 0) || !std::isfinite(seconds)) throw std::invalid_argument("sleep: seconds must be >= 0 and finite");
  impl_->run_for(seconds);
}

bool MujocoEnv::is_grasping(int object) const {
  return std::any_of(impl_->arms.begin(), impl_->arms.end(), [&](const Impl::Arm& a) { return a.held == object && object >= 0; });
}

std::vector<perception::CameraFrame> MujocoEnv::capture(const std::vector<std::string>& cameras) {
  Impl& s = *impl_;
  std::vector<int> ids;
  if (cameras.empty())
    for (int c = 0; c < s.m()->ncam; ++c) ids.push_back(c);
  for (const std::string& n : cameras) ids.push_back(s.camera(n));
  mj_forward(s.m(), s.d);
  std::vector<perception::CameraFrame> frames;
  for (int c : ids) {
    const auto [w, h] = s.resolution(c);
    frames.push_back(s.render().render(s.d, c, w, h, true));
  }
  return frames;
}

double ConditionReport::value(const std::string& key) const {
  for (const auto& [k, v] : measured)
    if (k == key) return v;
  throw std::out_of_range("condition '" + name + "' measured no '" + key + "'");
}

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

// Distance (m) of p outside the box [lo, hi]; 0 inside.
double outside_box(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  return (lo - p).cwiseMax(p - hi).cwiseMax(0.0).norm();
}

std::string vec_text(const Eigen::Vector3d& v) {
  std::ostringstream o;
  o << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return o.str();
}

}  // namespace

SuccessReport MujocoEnv::check_success() const {
  const Impl& s = *impl_;
  if (s.task.success.empty()) throw TaskError(s.task.dir.string() + "/task.yaml: the task has no 'success' criterion");
  SuccessReport report;
  for (std::size_t i = 0; i < s.task.success.size(); ++i) {
    const SuccessCondition& c = s.task.success[i];
    const Impl::Monitor& mon = s.monitors[i];
    ConditionReport r;
    r.name = c.name;
    r.kind = kind_name(c.kind);
    std::ostringstream m;  // what failed, "; "-separated
    const math::Pose obj = c.object >= 0 ? object_pose(c.object) : math::Pose{};
    const math::Pose frame = c.frame >= 0 ? object_pose(c.frame) : math::Pose{};
    switch (c.kind) {
      case ConditionKind::upright_in_container: {
        const double tilt = std::acos(std::clamp(std::abs((obj.orientation * c.axis).z()), 0.0, 1.0));
        const Eigen::Vector3d a = obj * c.end_a, b = obj * c.end_b;
        const Eigen::Vector3d lower = frame.inverse() * (a.z() < b.z() ? a : b);
        r.measured = {{"tilt_deg", tilt * kRadToDeg}, {"lower_end_radius", lower.head<2>().norm()}, {"lower_end_height", lower.z()}};
        if (tilt > c.max_tilt) m << "tilted " << tilt * kRadToDeg << " deg from vertical (max " << c.max_tilt * kRadToDeg << "); ";
        if (lower.head<2>().norm() > c.opening_radius)
          m << "lower end " << lower.head<2>().norm() << " m from the container axis (opening radius " << c.opening_radius << "); ";
        if (lower.z() < c.bottom_height - 0.005 || lower.z() > c.rim_height)
          m << "lower end at height " << lower.z() << " m (opening spans " << c.bottom_height << ".." << c.rim_height << "); ";
        break;
      }
      case ConditionKind::inside_region: {
        double worst = -1;
        Eigen::Vector3d worst_local = Eigen::Vector3d::Zero();
        for (const Eigen::Vector3d& p : c.points) {
          const Eigen::Vector3d local = frame.inverse() * (obj * p);
          const double out = outside_box(local, c.box_min, c.box_max);
          if (out > worst) worst = out, worst_local = local;
        }
        r.measured = {{"outside", worst}, {"worst_x", worst_local.x()}, {"worst_y", worst_local.y()}, {"worst_z", worst_local.z()}};
        if (worst > 0)
          m << "a point is " << worst << " m outside the region (at " << vec_text(worst_local) << " in "
            << s.task.objects[c.frame].name << "'s frame; region " << vec_text(c.box_min) << ".." << vec_text(c.box_max) << "); ";
        break;
      }
      case ConditionKind::not_disturbed:
        r.measured = {{"displacement", mon.displacement}, {"rotation_deg", mon.rotation * kRadToDeg}, {"contact_force", mon.force},
                      {"contact_force_time_s", mon.force_time}};
        if (mon.displacement > c.max_displacement) m << "moved " << mon.displacement << " m (max " << c.max_displacement << "); ";
        if (mon.rotation > c.max_rotation)
          m << "turned " << mon.rotation * kRadToDeg << " deg (max " << c.max_rotation * kRadToDeg << "); ";
        if (mon.force > c.max_contact_force)
          m << "the arm pushed them with " << mon.force << " N (max " << c.max_contact_force << ") at " << mon.force_time
            << " s, " << mon.force_pair << "; ";
        break;
      case ConditionKind::particles_in: {
        int in = 0;
        for (int b : mon.bodies) in += outside_box(frame.inverse() * body_pose(s.d, b).position, c.box_min, c.box_max) == 0;
        const double fraction = double(in) / double(mon.bodies.size());
        r.measured = {{"fraction", fraction}, {"inside", in}, {"particles", double(mon.bodies.size())}};
        if (fraction < c.min_fraction)
          m << in << " of " << mon.bodies.size() << " particles inside (" << fraction << ", min " << c.min_fraction << "); ";
        break;
      }
      case ConditionKind::aligned: {
        const Eigen::Vector3d& u = c.line_direction;
        double worst = 0;
        for (const Eigen::Vector3d& p : c.points) {
          const Eigen::Vector3d v = frame.inverse() * (obj * p) - c.line_point;
          worst = std::max(worst, (v - v.dot(u) * u).norm());
        }
        const Eigen::Vector3d dir = (frame.inverse().orientation * (obj.orientation * (c.points.back() - c.points.front()))).normalized();
        const double angle = std::acos(std::clamp(std::abs(dir.dot(u)), 0.0, 1.0));
        r.measured = {{"distance", worst}, {"angle_deg", angle * kRadToDeg}};
        if (worst > c.max_distance) m << "a point lies " << worst << " m from the line (max " << c.max_distance << "); ";
        if (angle > c.max_angle) m << "at " << angle * kRadToDeg << " deg to the line (max " << c.max_angle * kRadToDeg << "); ";
        break;
      }
      case ConditionKind::no_self_collision:
        r.measured = {{"depth", mon.depth}, {"contact_time_s", mon.contact_time},
                      {"contact_steps", double(mon.contacts)}, {"depth_time_s", mon.force_time}};
        if (mon.contacts > 0)
          m << "the arms overlapped for " << mon.contact_time << " s, deepest " << mon.depth << " m at "
            << mon.force_time << " s (" << mon.force_pair << "); ";
        break;
      case ConditionKind::upright:
        r.measured = {{"max_tilt_deg", mon.tilt * kRadToDeg}};
        if (mon.tilt > c.max_tilt)
          m << "tilted up to " << mon.tilt * kRadToDeg << " deg (max " << c.max_tilt * kRadToDeg << ")"
            << (c.frame >= 0 ? " away from " + s.task.objects[c.frame].name : std::string()) << "; ";
        break;
    }
    if (c.released && c.object >= 0 && is_grasping(c.object)) m << "still held; ";
    std::string failed = m.str();
    r.passed = failed.empty();
    if (!r.passed) {
      failed.resize(failed.size() - 2);
      r.message = c.name + " (" + r.kind + "): " + failed;
      report.message += (report.message.empty() ? "" : "; ") + r.message;
    }
    report.conditions.push_back(std::move(r));
  }
  report.success = report.message.empty();
  return report;
}

math::Pose MujocoEnv::object_pose(int object) const {
  if (object < 0 || object >= int(impl_->objects.size())) throw std::out_of_range("object_pose: no object " + std::to_string(object));
  return impl_->free_pose(object);
}

void MujocoEnv::set_object_pose(int object, const math::Pose& pose) {
  if (object < 0 || object >= int(impl_->objects.size())) throw std::out_of_range("set_object_pose: no object " + std::to_string(object));
  impl_->set_free_pose(object, pose);
  mj_forward(impl_->m(), impl_->d);
}

int MujocoEnv::object_id(const std::string& name) const {
  const int i = impl_->task.object_index(name);
  if (i < 0) throw std::invalid_argument("unknown object '" + name + "' in task '" + impl_->task.name + "'");
  return i;
}

VideoFile MujocoEnv::start_video(const fs::path& mp4, const std::string& camera) {
  Impl& s = *impl_;
  s.video_camera = s.camera(camera.empty() ? s.task.record_camera : camera);
  s.render();
  // Browser-playable first (H.264 in MP4, then VP9 in WebM); MPEG-4 Part 2 only when neither encoder exists.
  struct Candidate {
    const char* fourcc;
    const char* extension;
    const char* description;
  };
  static constexpr Candidate kCandidates[] = {{"avc1", ".mp4", "H.264 (avc1) in MP4"},
                                              {"VP90", ".webm", "VP9 in WebM"},
                                              {"mp4v", ".mp4", "MPEG-4 Part 2 (mp4v) in MP4, which browsers do not play"}};
  std::string tried;
  for (const Candidate& c : kCandidates) {
    fs::path file = mp4;
    file.replace_extension(c.extension);
    const char* f = c.fourcc;
    s.video.open(file.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc(f[0], f[1], f[2], f[3]), s.cfg.video_fps,
                 cv::Size(s.cfg.video_width, s.cfg.video_height));
    if (s.video.isOpened()) {
      s.next_frame = s.d->time;
      std::string note = c.description;
      if (!tried.empty()) note += " (OpenCV's FFmpeg backend has no encoder for " + tried + ")";
      return {file, c.fourcc, note};
    }
    fs::remove(file);  // a failed open may leave an empty file behind
    tried += (tried.empty() ? "" : ", ") + std::string(c.description);
  }
  throw std::runtime_error(mp4.string() + ": cannot open a video file for writing: OpenCV's FFmpeg backend has "
                           "no encoder for " + tried);
}

perception::CameraFrame MujocoEnv::render(const std::string& camera, int width, int height, bool segmentation) {
  Impl& s = *impl_;
  const int c = s.camera(camera);
  mj_forward(s.m(), s.d);
  return s.render().render(s.d, c, width, height, segmentation);
}

void MujocoEnv::stop_video() { impl_->video.release(); }

void MujocoEnv::save_png(const std::string& camera, const fs::path& png) {
  const perception::CameraFrame f = capture({camera}).front();
  cv::Mat bgr;
  cv::cvtColor(f.rgb, bgr, cv::COLOR_RGB2BGR);
  if (!cv::imwrite(png.string(), bgr)) throw std::runtime_error(png.string() + ": cannot write the PNG");
}

const Task& MujocoEnv::task() const { return impl_->task; }
const SimConfig& MujocoEnv::config() const { return impl_->cfg; }
double MujocoEnv::time() const { return impl_->d->time; }
long MujocoEnv::physics_steps() const { return impl_->steps; }
const mjModel* MujocoEnv::model() const { return impl_->m(); }
const mjData* MujocoEnv::data() const { return impl_->d; }

std::vector<std::shared_ptr<const robot::InverseKinematics>> make_panda_iks(const Task& task,
                                                                             const robot::IkConfig& ik) {
  std::vector<std::shared_ptr<const robot::InverseKinematics>> iks;
  for (const TaskArm& a : task.arms)
    iks.push_back(std::make_shared<const robot::PandaIk>(std::make_shared<const robot::PandaModel>(placement(a)), ik));
  return iks;
}

robot::IkConfig controller_ik_config(const SimConfig& config, robot::IkConfig base) {
  base.position_tolerance = config.ik_position_tolerance;
  base.orientation_tolerance = config.ik_orientation_tolerance;
  return base;
}

std::unique_ptr<MujocoEnv> make_panda_env(Task task, SimConfig config, const robot::IkConfig& ik) {
  auto iks = make_panda_iks(task, controller_ik_config(config, ik));
  return std::make_unique<MujocoEnv>(std::move(task), std::move(iks), config);
}

}  // namespace rekep::sim
