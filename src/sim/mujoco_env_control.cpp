// MujocoEnv, the A.2 controller: an action's poses interpolated, solved by IK into joint commands, and the physics
// stepped at the command rate (the parts: mujoco_env_impl.hpp).
#include "sim/mujoco_env_impl.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace rekep::sim {

using namespace internal;

Eigen::VectorXd MujocoEnv::Impl::joints(int a) const {
  Eigen::VectorXd q(kArmDof);
  for (int j = 0; j < kArmDof; ++j) q[j] = d->qpos[arms[a].qpos[j]];
  return q;
}

void MujocoEnv::Impl::apply_ctrl() {
  for (Arm& arm : arms) {
    for (int j = 0; j < kArmDof; ++j) d->ctrl[arm.act[j]] = arm.q_cmd[j];
    d->ctrl[arm.gripper_act] = arm.grip_cmd;
  }
}

void MujocoEnv::Impl::step_once() {
  apply_person();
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

void MujocoEnv::Impl::command_period() {
  apply_ctrl();
  for (int k = 0; k < substeps; ++k) step_once();
  restore_released_contacts();
  update_grasps();
}

// Joint-space motion of one arm's command to q, no joint faster than cfg.reconfigure_speed, the others
// proportionally (a straight line in joint space); the other arms hold their commands.
void MujocoEnv::Impl::reconfigure(int a, const Eigen::VectorXd& q) {
  const Eigen::VectorXd from = arms[a].q_cmd;
  const double per_period = cfg.reconfigure_speed / cfg.command_rate;
  const int n = std::max(1, int(std::ceil((q - from).cwiseAbs().maxCoeff() / per_period)));
  for (int k = 1; k <= n; ++k) {
    arms[a].q_cmd = from + (q - from) * (double(k) / n);
    command_period();
  }
}

bool MujocoEnv::Impl::straight_reconfiguration_is_short(int a, const Eigen::VectorXd& q) {
  const Arm& arm = arms[a];
  if (!video_data) video_data = mj_makeData(m());
  mj_copyData(video_data, m(), d);
  std::vector<int> links;
  for (int b = 0; b < m()->nbody; ++b)
    if (in_subtree(m(), b, arm.base_body)) links.push_back(b);
  const Eigen::VectorXd from = arm.q_cmd;
  const auto place = [&](const Eigen::VectorXd& joints) {
    for (int j = 0; j < kArmDof; ++j) video_data->qpos[arm.qpos[j]] = joints[j];
    mj_kinematics(m(), video_data);
  };
  place(from);
  const math::Pose hand = site_pose(video_data, arm.ee_site);
  std::vector<Eigen::Vector3d> start;
  for (int b : links) start.emplace_back(Eigen::Map<const Eigen::Vector3d>(video_data->xpos + 3 * b));
  constexpr int kSamples = 16;
  for (int i = 1; i <= kSamples; ++i) {
    place(from + (q - from) * (double(i) / kSamples));
    const math::Pose h = site_pose(video_data, arm.ee_site);
    if ((h.position - hand.position).norm() > cfg.straight_hand_position ||
        math::rotation_distance(h.orientation, hand.orientation) > cfg.straight_hand_rotation)
      return false;
    for (std::size_t l = 0; l < links.size(); ++l)
      if ((Eigen::Map<const Eigen::Vector3d>(video_data->xpos + 3 * links[l]) - start[l]).norm() > cfg.straight_sweep)
        return false;
  }
  return true;
}

void MujocoEnv::Impl::run_for(double seconds) {
  const double t_end = d->time + seconds;
  while (d->time < t_end - 1e-9) command_period();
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
        if (s.cfg.reconfigure_via_reset && !s.straight_reconfiguration_is_short(int(a), r.q))
          s.reconfigure(int(a), arm.ik->reset_posture());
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

}  // namespace rekep::sim
