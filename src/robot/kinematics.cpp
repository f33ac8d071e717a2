#include "robot/kinematics.hpp"

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace rekep::robot {

namespace {

int require_id(const mjModel* m, int type, const std::string& name, const std::string& file) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw ModelError(file + ": the arm has no element named \"" + name + "\"");
  return id;
}

// e_k · sign when v is that (to 1e-12), else k = −1.
int coordinate_axis(const math::Vec3& v, double& sign) {
  for (int k = 0; k < 3; ++k)
    if (std::fabs(std::fabs(v[k]) - 1.0) < 1e-12 && std::fabs(v[(k + 1) % 3]) < 1e-12 &&
        std::fabs(v[(k + 2) % 3]) < 1e-12) {
      sign = v[k] > 0 ? 1.0 : -1.0;
      return k;
    }
  return -1;
}

math::Pose pose_of(const mjtNum* xpos, const mjtNum* xmat) {
  math::Pose p;
  p.position = Eigen::Map<const math::Vec3>(xpos);
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(xmat);
  p.orientation = math::Quat(math::Mat3(R));
  return p;
}

}  // namespace

Joints panda_reset_posture() {
  Joints q;
  q << 0.0, -M_PI / 4, 0.0, -3 * M_PI / 4, 0.0, M_PI / 2, M_PI / 4;
  return q;
}

PandaModel::PandaModel(const ArmPlacement& placement, const std::string& arm_file, ArmDetail detail)
    : placement_(placement), model_(load_mjcf(arms_mjcf({placement}, arm_file, detail), arm_file)),
      reset_(panda_reset_posture()) {
  const mjModel* m = model_.get();
  const ArmNames names(placement.prefix);
  for (int j = 0; j < kArmDof; ++j) {
    const int id = require_id(m, mjOBJ_JOINT, names.joint(j + 1), arm_file);
    if (m->jnt_type[id] != mjJNT_HINGE || !m->jnt_limited[id])
      throw ModelError(arm_file + ": joint \"" + names.joint(j + 1) + "\" must be a limited hinge");
    joint_id_[j] = id;
    qpos_adr_[j] = m->jnt_qposadr[id];
    lower_[j] = m->jnt_range[2 * id];
    upper_[j] = m->jnt_range[2 * id + 1];
  }
  ee_site_ = require_id(m, mjOBJ_SITE, names.ee, arm_file);
  const int vel = require_id(m, mjOBJ_NUMERIC, names.velocity_limit, arm_file);
  if (m->numeric_size[vel] != kArmDof)
    throw ModelError(arm_file + ": custom numeric \"" + names.velocity_limit + "\" must have 7 values");
  velocity_limit_ = Eigen::Map<const Joints>(m->numeric_data + m->numeric_adr[vel]);
  for (int j = 0; j < kArmDof; ++j)
    if (!(reset_[j] >= lower_[j] && reset_[j] <= upper_[j]))
      throw ModelError(arm_file + ": the reset posture lies outside the range of joint " + std::to_string(j + 1));

  // The chain from the EE site's body up to the world, stored root first.
  for (int b = m->site_bodyid[ee_site_]; b > 0; b = m->body_parentid[b]) {
    Link link;
    link.offset = Eigen::Map<const math::Vec3>(m->body_pos + 3 * b);
    link.rotation =
        math::Quat(m->body_quat[4 * b], m->body_quat[4 * b + 1], m->body_quat[4 * b + 2], m->body_quat[4 * b + 3])
            .normalized()
            .toRotationMatrix();
    if (m->body_jntnum[b] > 1)
      throw ModelError(arm_file + ": body \"" + std::string(mj_id2name(m, mjOBJ_BODY, b)) + "\" has several joints");
    if (m->body_jntnum[b] == 1) {
      const int id = m->body_jntadr[b];
      const int* j = std::find(joint_id_, joint_id_ + kArmDof, id);
      if (j == joint_id_ + kArmDof)
        throw ModelError(arm_file + ": the end-effector moves with joint \"" +
                         std::string(mj_id2name(m, mjOBJ_JOINT, id)) + "\", not an arm joint");
      link.joint = int(j - joint_id_);
      link.axis = Eigen::Map<const math::Vec3>(m->jnt_axis + 3 * id).normalized();
      link.anchor = Eigen::Map<const math::Vec3>(m->jnt_pos + 3 * id);
      link.q0 = m->qpos0[m->jnt_qposadr[id]];
      link.anchored = !link.anchor.isZero(0.0);
    }
    link.permutation = true;
    for (int j = 0; j < 3; ++j) {
      link.column[j] = coordinate_axis(link.rotation.col(j), link.sign[j]);
      link.permutation = link.permutation && link.column[j] >= 0;
    }
    link.axis_index = coordinate_axis(link.axis, link.axis_sign);
    chain_.insert(chain_.begin(), link);
  }
  site_offset_ = Eigen::Map<const math::Vec3>(m->site_pos + 3 * ee_site_);
  site_rotation_ = math::Quat(m->site_quat[4 * ee_site_], m->site_quat[4 * ee_site_ + 1],
                              m->site_quat[4 * ee_site_ + 2], m->site_quat[4 * ee_site_ + 3])
                       .normalized()
                       .toRotationMatrix();

  // The reach bound from the joint anchors at the reset posture (the lengths do not depend on the joints).
  mjData* d = mj_makeData(m);
  for (int j = 0; j < kArmDof; ++j) d->qpos[qpos_adr_[j]] = reset_[j];
  mj_kinematics(m, d);
  auto anchor = [&](int j) { return math::Vec3(Eigen::Map<const math::Vec3>(d->xanchor + 3 * joint_id_[j])); };
  const math::Vec3 axis1 = Eigen::Map<const math::Vec3>(d->xaxis + 3 * joint_id_[0]);
  shoulder_ = anchor(1);
  has_reach_bound_ = (shoulder_ - anchor(0)).cross(axis1).norm() < 1e-9;
  for (int j = 1; j + 1 < kArmDof; ++j) reach_ += (anchor(j + 1) - anchor(j)).norm();
  const math::Pose ee = pose_of(d->site_xpos + 3 * ee_site_, d->site_xmat + 9 * ee_site_);
  wrist_in_ee_ = ee.inverse() * anchor(kArmDof - 1);
  mj_deleteData(d);
}

math::Pose PandaModel::ee_pose(const Joints& q, Jacobian* J) const {
  math::Mat3 R = math::Mat3::Identity();
  math::Vec3 p = math::Vec3::Zero();
  math::Vec3 axes[kArmDof], anchors[kArmDof];
  for (const Link& link : chain_) {
    p += R * link.offset;
    if (link.permutation) {
      const math::Mat3 before = R;
      for (int j = 0; j < 3; ++j) R.col(j) = link.sign[j] * before.col(link.column[j]);
    } else {
      R = R * link.rotation;
    }
    if (link.joint < 0) continue;
    const math::Vec3 anchor = link.anchored ? math::Vec3(p + R * link.anchor) : p;  // the same bits for a zero anchor
    anchors[link.joint] = anchor;
    const double angle = q[link.joint] - link.q0;
    if (link.axis_index >= 0) {  // R · Rot(e_k, ±angle): columns i, j = k + 1, k + 2 turn, column k stays
      const int k = link.axis_index, i = (k + 1) % 3, j = (k + 2) % 3;
      axes[link.joint] = link.axis_sign * R.col(k);
      const double c = std::cos(angle), s = link.axis_sign * std::sin(angle);
      const math::Vec3 ci = R.col(i), cj = R.col(j);
      R.col(i) = c * ci + s * cj;
      R.col(j) = c * cj - s * ci;
    } else {
      axes[link.joint] = R * link.axis;
      R = R * Eigen::AngleAxisd(angle, link.axis).toRotationMatrix();
    }
    if (link.anchored) p = anchor - R * link.anchor;
  }
  math::Pose ee;
  ee.position = p + R * site_offset_;
  ee.orientation = math::Quat(R * site_rotation_);
  if (J)
    for (int j = 0; j < kArmDof; ++j) {
      J->block<3, 1>(0, j) = axes[j].cross(ee.position - anchors[j]);
      J->block<3, 1>(3, j) = axes[j];
    }
  return ee;
}

PandaKinematics::PandaKinematics(std::shared_ptr<const PandaModel> arm) : arm_(std::move(arm)) {
  const mjModel* m = arm_->model();
  data_ = mj_makeData(m);
  const ArmNames names(arm_->placement().prefix);
  for (int f = 0; f < 2; ++f) {
    const int id = mj_name2id(m, mjOBJ_JOINT, names.finger_joint[f].c_str());
    if (id >= 0) finger_qpos_[f] = m->jnt_qposadr[id];
  }
}

PandaKinematics::~PandaKinematics() { mj_deleteData(data_); }

void PandaKinematics::forward(const Joints& q, double opening) {
  const mjModel* m = arm_->model();
  for (int j = 0; j < kArmDof; ++j) data_->qpos[arm_->qpos_address(j)] = q[j];
  for (int f = 0; f < 2; ++f)
    if (finger_qpos_[f] >= 0) data_->qpos[finger_qpos_[f]] = opening / 2;
  mj_kinematics(m, data_);
}

math::Pose PandaKinematics::site_pose_now(int site) const {
  return pose_of(data_->site_xpos + 3 * site, data_->site_xmat + 9 * site);
}

math::Pose PandaKinematics::site_pose(int site, const Joints& q, double opening) {
  forward(q, opening);
  return site_pose_now(site);
}

math::Pose PandaKinematics::body_pose(int body, const Joints& q, double opening) {
  forward(q, opening);
  return pose_of(data_->xpos + 3 * body, data_->xmat + 9 * body);
}

}  // namespace rekep::robot
