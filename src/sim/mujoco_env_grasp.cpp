// MujocoEnv, assisted grasping: a closing gripper welds the object between its fingers; opening releases it (the
// parts: mujoco_env_impl.hpp).
#include "sim/mujoco_env_impl.hpp"

#include <algorithm>

namespace rekep::sim {

using namespace internal;

// Releasing an object: the weld goes off, and for gripper_time the object does not collide with the arm
// (contype 0 keeps its contacts with the table and other objects, whose contype it still meets through its
// conaffinity). A welded object sits pressed into the finger pads; without this window the stored
// penetration kicks it out of the hand when the weld lets go.
void MujocoEnv::Impl::release(int a) {
  Arm& arm = arms[a];
  if (arm.held >= 0 && node_of(arm.held) >= 0) {
    m()->eq_active[arm.cloth_grasp] = 0;
  } else if (arm.held >= 0) {
    m()->eq_active[arm.weld[arm.held]] = 0;
    Object& o = objects[arm.held];
    for (int g : o.geoms) m()->geom_contype[g] = 0;
    o.released_at = d->time;
  }
  arm.held = -1;
}

void MujocoEnv::Impl::restore_released_contacts(bool now) {
  for (Object& o : objects) {
    if (o.released_at < 0 || (!now && d->time - o.released_at < cfg.gripper_time)) continue;
    for (std::size_t i = 0; i < o.geoms.size(); ++i) m()->geom_contype[o.geoms[i]] = o.contype[i];
    o.released_at = -1;
  }
}

void MujocoEnv::Impl::weld(int a, int object) {
  Arm& arm = arms[a];
  for (std::size_t b = 0; b < arms.size(); ++b)
    if (arms[b].held == object) release(int(b));
  if (node_of(object) >= 0) {
    // A cloth node: the connect's second body is the node, its anchor the node's centre, the first anchor where
    // the node lies in the hand frame now (2.2.2 connect layout: anchor in body1 (3), anchor in body2 (3)).
    const int e = arm.cloth_grasp, body = cloth_nodes[node_of(object)].body;
    const Eigen::Vector3d at = body_pose(d, arm.hand_body).inverse() * body_pose(d, body).position;
    m()->eq_obj2id[e] = body;
    mjtNum* data = m()->eq_data + mjNEQDATA * e;
    for (int i = 0; i < 3; ++i) data[i] = at[i], data[3 + i] = 0;
    m()->eq_active[e] = 1;
  } else {
    weld_object(a, object);
  }
  arm.held = object;
  // Hold the fingers where they touch (a light squeeze): a servo driving them into the welded object would
  // store contact energy that flings it away on release.
  arm.grip_cmd = std::max(0.0, opening(a) - 0.002);
}

void MujocoEnv::Impl::weld_object(int a, int object) {
  Arm& arm = arms[a];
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
}

double MujocoEnv::Impl::object_sdf(int object, const Eigen::Vector3d& p) const {
  double best = -1e9;
  for (int g : objects[object].geoms) best = std::max(best, scene::signed_distance(primitive(m(), d, g), p));
  return best;
}

// Any point of the closing region (finger pads' span × the current opening) within grasp_margin of the object.
bool MujocoEnv::Impl::between_fingers(int a, int object) const {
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

bool MujocoEnv::Impl::finger_touches(int a, int object) const {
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
void MujocoEnv::Impl::update_grasps() {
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
    // A cloth node only while the fingers close: a closed gripper whose node was taken from it (a disturbance)
    // takes no other node of the cloth hanging by it (seen: fold_garment seed 8, a sleeve node instead of the cuff).
    if (arm.held < 0 && !closed_long) grasp_cloth(int(a));
  }
}

// Of the cloth nodes between the fingers (a node's collision sphere within the finger pads' span along the
// approach and across it, and inside the opening), the one nearest the fingertips' centre, attached once a
// closing finger reaches its surface (within grasp_margin). The cloth does not collide with the hand
// (tasks/fold_garment/gen_scene.py), so this stands in for the finger's contact; checked every command period
// while the fingers close.
void MujocoEnv::Impl::grasp_cloth(int a) {
  const Arm& arm = arms[a];
  const math::Pose e = ee(a);
  const double half_open = opening(a) / 2;
  int best = -1;
  double best_distance = INFINITY, best_across = 0, best_r = 0;
  for (std::size_t n = 0; n < cloth_nodes.size(); ++n) {
    const int id = int(objects.size() + n);
    const double r = m()->geom_size[3 * cloth_nodes[n].geom];
    const Eigen::Vector3d local = e.inverse() * body_pose(d, cloth_nodes[n].body).position;  // EE frame
    const double across = std::abs(local.y()), distance = local.norm();
    const bool between = local.x() <= r && local.x() >= -2 * arm.pad_half.x() - r &&
                         std::abs(local.z()) <= arm.pad_half.z() + r && across - r <= half_open;
    if (!between || grasp_blocked[id] || distance >= best_distance) continue;
    if (std::any_of(arms.begin(), arms.end(), [&](const Arm& o) { return o.held == id; })) continue;
    best = id, best_distance = distance, best_across = across, best_r = r;
  }
  if (best >= 0 && best_across + best_r >= half_open - cfg.grasp_margin) weld(a, best);
}

bool MujocoEnv::is_grasping(int object) const {
  return std::any_of(impl_->arms.begin(), impl_->arms.end(),
                     [&](const Impl::Arm& a) { return a.held == object && object >= 0; });
}

}  // namespace rekep::sim
