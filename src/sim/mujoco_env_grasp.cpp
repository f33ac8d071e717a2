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
  if (arm.held >= 0) {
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
  }
}

bool MujocoEnv::is_grasping(int object) const {
  return std::any_of(impl_->arms.begin(), impl_->arms.end(),
                     [&](const Impl::Arm& a) { return a.held == object && object >= 0; });
}

}  // namespace rekep::sim
