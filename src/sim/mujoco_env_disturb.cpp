// MujocoEnv, scripted motion: disturbances (an object moved along waypoints during a stage, and released from the
// hand) and the person's hands holding cloth nodes (the parts: mujoco_env_impl.hpp).
#include "sim/mujoco_env_impl.hpp"

#include <algorithm>

namespace rekep::sim {

using namespace internal;

// Per axis, +1 or -1: -1 in x or y where one of the disturbance's offsets from `start` would take the object
// outside its pose_range (and the mirrored ones would not), so it is moved the same distance the other way.
Eigen::Vector3d MujocoEnv::Impl::offset_signs(const Disturbance& dd, const Eigen::Vector3d& start) const {
  Eigen::Vector3d sign = Eigen::Vector3d::Ones();
  if (dd.object < 0) return sign;  // a cloth node: no pose range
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

void MujocoEnv::Impl::apply_disturbances() {
  for (std::size_t i = 0; i < disturbances.size(); ++i) {
    DisturbanceState& s = disturbances[i];
    const Disturbance& dd = task.disturbances[i];
    const int target = disturbance_target[i];  // object id (a cloth node's included)
    if (s.done) continue;
    if (!s.active) {
      if (stage != dd.stage || d->time - stage_start < dd.start - 1e-12) continue;
      const bool held = std::any_of(arms.begin(), arms.end(), [&](const Arm& a) { return a.held == target; });
      if (dd.require_grasped && !held) {
        s.done = true;
        continue;
      }
      s.active = true;
      s.t0 = d->time;
      const math::Pose start = pose_of(target);
      const Eigen::Vector3d sign = offset_signs(dd, start.position);
      s.poses = {start};
      for (const Waypoint& w : dd.waypoints) {
        math::Pose p = w.initial ? initial_poses[target] : math::Pose{};
        if (!w.initial) {
          p.position =
              w.position ? *w.position : start.position + sign.cwiseProduct(w.offset.value_or(Eigen::Vector3d::Zero()));
          p.orientation = w.euler ? math::euler_xyz_to_quat(*w.euler)
                                  : math::Quat(Eigen::AngleAxisd(w.yaw, Eigen::Vector3d::UnitZ())) * start.orientation;
        }
        s.poses.push_back(p);
      }
      if (dd.release) grasp_blocked[target] = true;
      scripted[target] = true;
    }
    if (dd.release)
      for (std::size_t a = 0; a < arms.size(); ++a)
        if (arms[a].held == target) release(int(a));
    const int n = int(s.poses.size()) - 1;
    const double u = std::clamp((d->time - s.t0) / dd.duration, 0.0, 1.0) * n;
    const int seg = std::min(int(u), n - 1);
    set_pose_of(target, math::interpolate(s.poses[seg], s.poses[seg + 1], u - seg));
    if (u >= n) {
      s.active = false;
      s.done = true;
      grasp_blocked[target] = false;
      scripted[target] = false;
      rebase_monitors(target);
      for (Hand& h : hands)
        if (h.id == target) h.left_at = s.poses.back().position;
    }
  }
}

void MujocoEnv::Impl::start_person(std::mt19937_64* rng) {
  person_shift.setZero();
  if (rng) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const Person& p = task.person;
    for (int axis = 0; axis < 3; ++axis) {
      const Eigen::Vector2d& r = axis == 0 ? p.shift_x : axis == 1 ? p.shift_y : p.shift_z;
      person_shift[axis] = r[0] + (r[1] - r[0]) * u(*rng);
    }
  }
  for (Hand& h : hands) {
    h.start = pose_of(h.id).position;
    h.left_at.reset();
  }
}

void MujocoEnv::Impl::apply_person() {
  for (std::size_t i = 0; i < hands.size(); ++i) {
    const Hand& h = hands[i];
    if (scripted[h.id]) continue;  // a disturbance moves it now
    math::Pose p;
    p.position = h.left_at ? *h.left_at : hand_position(task.person.hands[i], h.start, person_shift, d->time);
    set_pose_of(h.id, p);
  }
}

}  // namespace rekep::sim
