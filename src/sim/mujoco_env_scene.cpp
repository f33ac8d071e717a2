// MujocoEnv, scene composition: the task's scene with the arms and grasp welds, the ids of what the run uses, and
// the ESDF of the static scene and the objects (the parts: mujoco_env_impl.hpp).
#include "sim/mujoco_env_impl.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "robot/gripper.hpp"
#include "sim/cloth.hpp"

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
  // One connect per arm for the cloths (a node translates only, so a point constraint; body2 is set at a grasp).
  if (!task.cloths.empty())
    for (const TaskArm& a : task.arms)
      welds += "<connect name=\"" + a.prefix + "grasp_cloth\" body1=\"" + a.prefix +
               "hand\" anchor=\"0 0 0\" active=\"false\"/>";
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
    if (!task.cloths.empty()) arm.cloth_grasp = id(mjOBJ_EQUALITY, task.arms[a].prefix + "grasp_cloth", "equality");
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
  build_cloths();  // the nodes' geoms are objects' (geom_object): left out of the ESDF below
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
  grasp_blocked.assign(num_ids(), false);
  scripted.assign(num_ids(), false);
  build_carried();
  build_targets();
  build_monitors();
}

void MujocoEnv::Impl::build_cloths() {
  const mjModel* mm = m();
  const std::string where = task.scene.string() + ": cloth ";
  for (std::size_t c = 0; c < task.cloths.size(); ++c) {
    const std::string& prefix = task.cloths[c].prefix;
    std::map<std::pair<int, int>, int> at;  // (row, col) -> node index
    for (int b = 1; b < mm->nbody; ++b) {
      const char* n = mj_id2name(mm, mjOBJ_BODY, b);
      if (!n || std::string(n).rfind(prefix, 0) != 0) continue;
      const std::string name = n;
      ClothNode node;
      node.body = b;
      node.cloth = int(c);
      char tail = 0;
      if (std::sscanf(name.c_str() + prefix.size(), "%d_%d%c", &node.row, &node.col, &tail) != 2 || node.row < 0 ||
          node.col < 0)
        throw TaskError(where + "'" + prefix + "': body '" + name + "' is not named <prefix><row>_<col>");
      const int j = mm->body_jntadr[b];
      bool slides = mm->body_parentid[b] == 0 && mm->body_jntnum[b] == 3;
      for (int k = 0; slides && k < 3; ++k) {
        const Eigen::Map<const Eigen::Vector3d> axis(mm->jnt_axis + 3 * (j + k));
        slides = mm->jnt_type[j + k] == mjJNT_SLIDE && (axis - Eigen::Vector3d::Unit(k)).norm() < 1e-9 &&
                 mm->jnt_qposadr[j + k] == mm->jnt_qposadr[j] + k;
      }
      if (!slides)
        throw TaskError(where + "node '" + name +
                        "' must be a body of the worldbody with three slide joints along x, y, z");
      node.qpos = mm->jnt_qposadr[j];
      node.dof = mm->jnt_dofadr[j];
      const int id = num_ids();
      for (int g = mm->body_geomadr[b]; g < mm->body_geomadr[b] + mm->body_geomnum[b]; ++g) {
        geom_object[g] = id;
        if (collides(mm, g) && mm->geom_type[g] == mjGEOM_SPHERE && node.geom < 0) node.geom = g;
      }
      if (node.geom < 0) throw TaskError(where + "node '" + name + "' has no collision sphere");
      at[{node.row, node.col}] = int(cloth_nodes.size());
      cloth_nodes.push_back(node);
    }
    if (at.empty())
      throw TaskError(where + "'" + prefix + "': no body of the scene is named '" + prefix + "<row>_<col>'");
    std::vector<std::array<int, 4>> cells;
    for (const auto& [rc, i] : at) {
      const auto n = [&](int dr, int dc) {
        const auto it = at.find({rc.first + dr, rc.second + dc});
        return it == at.end() ? -1 : it->second;
      };
      const std::array<int, 4> cell = {i, n(1, 0), n(1, 1), n(0, 1)};
      if (cell[1] >= 0 && cell[2] >= 0 && cell[3] >= 0) cells.push_back(cell);
    }
    if (cells.empty()) throw TaskError(where + "'" + prefix + "': no grid cell of four nodes");
    cloth_cells.push_back(std::move(cells));
  }
}

int MujocoEnv::Impl::node_id(const std::string& body, const std::string& where) const {
  const int b = mj_name2id(m(), mjOBJ_BODY, body.c_str());
  for (std::size_t n = 0; n < cloth_nodes.size(); ++n)
    if (cloth_nodes[n].body == b && b > 0) return int(objects.size() + n);
  throw TaskError((task.dir / "task.yaml").string() + ": " + where + ": the scene has no cloth node '" + body + "'");
}

void MujocoEnv::Impl::build_targets() {
  for (std::size_t i = 0; i < task.keypoints.size(); ++i) {
    const TaskKeypoint& k = task.keypoints[i];
    keypoint_target.push_back(k.body.empty() ? k.object : node_id(k.body, "keypoints[" + std::to_string(i) + "].body"));
  }
  for (std::size_t i = 0; i < task.disturbances.size(); ++i) {
    const Disturbance& dd = task.disturbances[i];
    disturbance_target.push_back(dd.body.empty() ? dd.object
                                                 : node_id(dd.body, "disturbances[" + std::to_string(i) + "].body"));
  }
  for (std::size_t i = 0; i < task.person.hands.size(); ++i) {
    Hand h;
    h.id = node_id(task.person.hands[i].body, "person.hands[" + std::to_string(i) + "].body");
    hands.push_back(h);
  }
}

math::Pose MujocoEnv::Impl::pose_of(int id) const {
  if (node_of(id) < 0) return free_pose(id);
  math::Pose p;
  p.position = body_pose(d, cloth_nodes[node_of(id)].body).position;
  return p;
}

void MujocoEnv::Impl::set_pose_of(int id, const math::Pose& p) {
  if (node_of(id) < 0) return set_free_pose(id, p);
  const ClothNode& n = cloth_nodes[node_of(id)];
  for (int k = 0; k < 3; ++k) {
    d->qpos[n.qpos + k] = p.position[k] - m()->body_pos[3 * n.body + k];
    d->qvel[n.dof + k] = 0;
  }
}

double MujocoEnv::Impl::cloth_area(int cloth) const {
  std::vector<Eigen::Vector2d> xy;
  for (const ClothNode& n : cloth_nodes) xy.push_back(Eigen::Vector2d(d->xpos[3 * n.body], d->xpos[3 * n.body + 1]));
  return covered_area(xy, cloth_cells[cloth]);
}

void MujocoEnv::Impl::deform_cloths(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::size_t c = 0; c < task.cloths.size(); ++c) {
    if (task.cloths[c].deformations.empty()) continue;
    // The grid's placement in the table plane, xy = [1, row, col] A (least squares over the nodes as they lie).
    std::vector<int> ids;
    for (std::size_t i = 0; i < cloth_nodes.size(); ++i)
      if (cloth_nodes[i].cloth == int(c)) ids.push_back(int(objects.size() + i));
    Eigen::MatrixXd G(ids.size(), 3), XY(ids.size(), 2);
    for (std::size_t k = 0; k < ids.size(); ++k) {
      const ClothNode& n = cloth_nodes[node_of(ids[k])];
      G.row(k) << 1.0, n.row, n.col;
      XY.row(k) = pose_of(ids[k]).position.head<2>().transpose();
    }
    const Eigen::MatrixXd A = G.colPivHouseholderQr().solve(XY);
    for (const ClothDeformation& def : task.cloths[c].deformations) {
      const Eigen::Rotation2Dd turn(def.yaw[0] + (def.yaw[1] - def.yaw[0]) * u(rng));
      const Eigen::Vector2d pivot = (Eigen::RowVector3d(1.0, def.pivot[0], def.pivot[1]) * A).transpose();
      for (int id : ids) {
        const ClothNode& n = cloth_nodes[node_of(id)];
        if (n.row < def.rows[0] || n.row > def.rows[1] || n.col < def.cols[0] || n.col > def.cols[1]) continue;
        math::Pose p = pose_of(id);
        p.position.head<2>() = pivot + turn * (Eigen::Vector2d(p.position.head<2>()) - pivot);
        set_pose_of(id, p);
      }
      mj_kinematics(m(), d);  // the next deformation reads the positions this one left
    }
  }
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
