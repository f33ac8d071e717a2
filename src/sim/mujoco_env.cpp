// MujocoEnv, the Environment interface: construction, reset (the objects' pose draws), keypoints, observations and
// accessors (the other parts: mujoco_env_impl.hpp).
#include "sim/mujoco_env_impl.hpp"

#include <limits>
#include <random>
#include <stdexcept>

#include "robot/panda_ik.hpp"

namespace rekep::sim {

using namespace internal;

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
    if (arm.cloth_grasp >= 0) m->eq_active[arm.cloth_grasp] = 0;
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
        poses[o].orientation =
            math::Quat(Eigen::AngleAxisd(draw(r->yaw), Eigen::Vector3d::UnitZ())) * defaults[o].orientation;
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
    mj_kinematics(m, s.d);
    s.deform_cloths(rng);
    s.start_person(&rng);
  } else {
    mj_kinematics(m, s.d);
    s.start_person(nullptr);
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
  s.grasp_blocked.assign(s.num_ids(), false);
  s.scripted.assign(s.num_ids(), false);
  s.keypoints.clear();
  s.esdf.reset();
  s.run_for(0.2);  // let the objects settle on the table
  s.reset_monitors();
  s.initial_poses.clear();
  for (int id = 0; id < s.num_ids(); ++id) s.initial_poses.push_back(s.pose_of(id));
  s.cloth_area0.clear();
  for (std::size_t c = 0; c < s.task.cloths.size(); ++c) s.cloth_area0.push_back(s.cloth_area(int(c)));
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
    if (!p.allFinite())
      throw std::invalid_argument("register_keypoints: keypoint " + std::to_string(i) + " is not finite");
    double best = std::numeric_limits<double>::infinity();
    Eigen::Vector3d best_point = p;
    int best_object = -1;
    const auto consider = [&](int id, int g) {
      Eigen::Vector3d c = scene::closest_surface_point(primitive(s.m(), s.d, g), p);
      // On a cloth node a point inside its sphere stays where it is (the centre has no nearest surface point).
      if (s.node_of(id) >= 0 && scene::signed_distance(primitive(s.m(), s.d, g), p) >= 0) c = p;
      if ((c - p).norm() < best) {
        best = (c - p).norm();
        best_point = c;
        best_object = id;
      }
    };
    for (std::size_t o = 0; o < s.objects.size(); ++o)
      for (int g : s.objects[o].geoms) consider(int(o), g);
    for (std::size_t n = 0; n < s.cloth_nodes.size(); ++n) consider(int(s.objects.size() + n), s.cloth_nodes[n].geom);
    const math::Pose body = body_pose(s.d, s.body_of(best_object));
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
    k.row(i) = (s.pose_of(s.keypoint_target[i]) * s.task.keypoints[i].local).transpose();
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
    obs.keypoints.row(i) = (body_pose(s.d, s.body_of(k.object)) * k.local).transpose();
    obs.keypoint_object.push_back(k.object);
  }
  obs.keypoint_valid.assign(s.keypoints.size(), true);
  obs.esdf = s.scene_esdf();
  for (std::size_t a = 0; a < s.arms.size(); ++a) {
    const Impl::Arm& arm = s.arms[a];
    std::vector<Eigen::Vector3d> pts;
    const math::Pose e = obs.arms[a].ee_pose;  // the hand's points (fingers open: the conservative set)
    for (Eigen::Index i = 0; i < arm.gripper_points.cols(); ++i)
      pts.push_back(e * Eigen::Vector3d(arm.gripper_points.col(i)));
    if (arm.held >= 0 && s.node_of(arm.held) < 0) {  // a held cloth node: no collision cost (deformable)
      const Impl::Object& o = s.objects[arm.held];
      const int per = std::max(4, s.cfg.held_object_points / int(o.geoms.size()));
      for (int g : o.geoms) {
        const auto p = scene::surface_samples(primitive(s.m(), s.d, g), per);
        pts.insert(pts.end(), p.begin(), p.end());
      }
    }
    math::Points3 P(pts.size(), 3);
    for (std::size_t i = 0; i < pts.size(); ++i) P.row(i) = pts[i].transpose();
    obs.collision_points.push_back(std::move(P));
  }
  return obs;
}

math::Pose MujocoEnv::object_pose(int object) const {
  if (object < 0 || object >= int(impl_->objects.size()))
    throw std::out_of_range("object_pose: no object " + std::to_string(object));
  return impl_->free_pose(object);
}

void MujocoEnv::set_object_pose(int object, const math::Pose& pose) {
  if (object < 0 || object >= int(impl_->objects.size()))
    throw std::out_of_range("set_object_pose: no object " + std::to_string(object));
  impl_->set_free_pose(object, pose);
  mj_forward(impl_->m(), impl_->d);
}

int MujocoEnv::object_id(const std::string& name) const {
  const int i = impl_->task.object_index(name);
  if (i < 0) throw std::invalid_argument("unknown object '" + name + "' in task '" + impl_->task.name + "'");
  return i;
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
