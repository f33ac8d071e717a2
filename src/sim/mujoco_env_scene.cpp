// MujocoEnv, scene composition: the task's scene with the arms and grasp welds, the ids of what the run uses, and
// the ESDF of the static scene and the objects (the parts: mujoco_env_impl.hpp).
#include "sim/mujoco_env_impl.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "robot/gripper.hpp"

namespace rekep::sim {

using namespace internal;

namespace internal {

std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw TaskError(p.string() + ": cannot open the scene file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

math::Pose body_pose(const mjData* d, int body) {
  math::Pose p;
  p.position = Eigen::Vector3d(d->xpos[3 * body], d->xpos[3 * body + 1], d->xpos[3 * body + 2]);
  p.orientation =
      math::Quat(d->xquat[4 * body], d->xquat[4 * body + 1], d->xquat[4 * body + 2], d->xquat[4 * body + 3]);
  return p;
}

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

scene::Primitive primitive(const mjModel* m, const mjData* d, int g) {
  scene::Primitive p;
  switch (m->geom_type[g]) {
    case mjGEOM_SPHERE: p.shape = scene::Shape::sphere; break;
    case mjGEOM_CAPSULE: p.shape = scene::Shape::capsule; break;
    case mjGEOM_CYLINDER: p.shape = scene::Shape::cylinder; break;
    default: p.shape = scene::Shape::box; break;
  }
  p.size = Eigen::Vector3d(m->geom_size[3 * g], m->geom_size[3 * g + 1], m->geom_size[3 * g + 2]);
  for (int i = 0; i < 9; ++i) p.world_R(i / 3, i % 3) = d->geom_xmat[9 * g + i];
  p.world_t = Eigen::Vector3d(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]);
  return p;
}

std::string geom_name(const mjModel* m, int g) {
  if (const char* n = mj_id2name(m, mjOBJ_GEOM, g)) return n;
  // Appended, not "#" + to_string(g): GCC 12 warns a false -Wrestrict on that operator+ once it is inlined here.
  std::string id = "#";
  id += std::to_string(g);
  return id;
}

bool collides(const mjModel* m, int g) { return m->geom_contype[g] != 0 || m->geom_conaffinity[g] != 0; }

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

}  // namespace internal

void MujocoEnv::Impl::build() {
  if (task.arms.size() != arms.size())
    throw std::invalid_argument("MujocoEnv: task has " + std::to_string(task.arms.size()) + " arms but " +
                                std::to_string(arms.size()) + " IK solvers were given");
  std::string scene = read_file(task.scene);
  // Grasp welds (inactive), one per arm and object, added to the scene before the arms are composed in.
  std::string welds = "<equality>";
  for (const TaskArm& a : task.arms)
    for (const TaskObject& o : task.objects)
      welds += "<weld name=\"" + a.prefix + "grasp_" + o.name + "\" body1=\"" + a.prefix + "hand\" body2=\"" + o.name +
               "\" active=\"false\"/>";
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
    for (const TaskObject& o : task.objects)
      arm.weld.push_back(id(mjOBJ_EQUALITY, task.arms[a].prefix + "grasp_" + o.name, "equality"));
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
        throw TaskError(task.scene.string() + ": geom '" + geom_name(mm, g) + "' of object '" + task.objects[i].name +
                        "': only sphere, capsule, cylinder and box geoms are supported");
      o.geoms.push_back(g);
      o.contype.push_back(mm->geom_contype[g]);
    }
    if (o.geoms.empty())
      throw TaskError(task.scene.string() + ": object '" + task.objects[i].name + "' has no collision geoms");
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
std::vector<int> MujocoEnv::Impl::loose_bodies(const std::string& prefix) const {
  const mjModel* mm = m();
  std::vector<int> out;
  for (int b = 1; b < mm->nbody; ++b) {
    const char* n = mj_id2name(mm, mjOBJ_BODY, b);
    const bool free =
        mm->body_parentid[b] == 0 && mm->body_jntnum[b] > 0 && mm->jnt_type[mm->body_jntadr[b]] == mjJNT_FREE;
    if (free && n && std::string(n).rfind(prefix, 0) == 0 && task.object_index(n) < 0) out.push_back(b);
  }
  return out;
}

void MujocoEnv::Impl::build_carried() {
  for (std::size_t i = 0; i < task.objects.size(); ++i) {
    if (task.objects[i].carries.empty()) continue;
    for (int b : loose_bodies(task.objects[i].carries)) {
      const int j = m()->body_jntadr[b];
      carried.push_back({int(i), m()->jnt_qposadr[j], m()->jnt_dofadr[j]});
    }
    if (carried.empty() || carried.back().object != int(i))
      throw TaskError((task.dir / "task.yaml").string() + ": objects[" + std::to_string(i) +
                      "].carries: no free body of the scene is named '" + task.objects[i].carries + "…'");
  }
}

std::shared_ptr<const scene::Esdf> MujocoEnv::Impl::scene_esdf() {
  std::vector<math::Pose> poses;
  std::vector<int> held;
  for (std::size_t o = 0; o < objects.size(); ++o) poses.push_back(body_pose(d, objects[o].body));
  for (const Arm& a : arms) held.push_back(a.held);
  bool stale = !esdf || held != esdf_held;
  for (std::size_t o = 0; !stale && o < objects.size(); ++o)
    stale = (poses[o].position - esdf_poses[o].position).norm() > cfg.esdf_move_tolerance ||
            math::rotation_distance(poses[o].orientation, esdf_poses[o].orientation) > 10 * cfg.esdf_move_tolerance;
  if (!stale) return esdf;
  std::vector<scene::Primitive> prims;
  for (int g : static_geoms) prims.push_back(primitive(m(), d, g));
  for (std::size_t o = 0; o < objects.size(); ++o) {
    if (std::find(held.begin(), held.end(), int(o)) != held.end()) continue;
    for (int g : objects[o].geoms) prims.push_back(primitive(m(), d, g));
  }
  // Largest first: the table's distance then prunes most of the small geoms (union_signed_distance).
  std::sort(prims.begin(), prims.end(), [](const scene::Primitive& a, const scene::Primitive& b) {
    return a.bounding_radius() > b.bounding_radius();
  });
  const scene::GridSpec spec = scene::GridSpec::covering(task.workspace_min, task.workspace_max, cfg.esdf_voxel_size);
  esdf = std::make_shared<const scene::Esdf>(scene::Esdf::from_function(
      spec, [&](const Eigen::Vector3d& p) { return prims.empty() ? -1.0 : scene::union_signed_distance(prims, p); }));
  esdf_poses = poses;
  esdf_held = held;
  return esdf;
}

}  // namespace rekep::sim
