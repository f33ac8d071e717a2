// The Panda's kinematics through MuJoCo: a const arm model (joint limits, reset posture, EE site) and a
// per-thread workspace that computes end-effector poses and site Jacobians without allocating.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "math/pose.hpp"
#include "robot/mjcf.hpp"

struct mjData_;

namespace rekep::robot {

constexpr int kArmDof = 7;
using Joints = Eigen::Matrix<double, kArmDof, 1>;    // arm joint positions, rad
using Jacobian = Eigen::Matrix<double, 6, kArmDof>;  // rows 0-2: linear (m/rad), 3-5: angular (rad/rad), world

// The reset posture of Franka (and of the reference's tests): [0, −π/4, 0, −3π/4, 0, π/2, π/4] rad.
Joints panda_reset_posture();

// One Panda arm compiled alone (arms_mjcf) at a base placement: immutable, shared by any number of workspaces.
// The kinematic detail (links only) is the fast one for FK and IK; the full one also has the hand and fingers.
class PandaModel {
 public:
  // Throws ModelError (naming the file) if the arm file is missing or malformed.
  explicit PandaModel(const ArmPlacement& placement = {}, const std::string& arm_file = panda_arm_file(),
                      ArmDetail detail = ArmDetail::kinematic);

  const mjModel_* model() const { return model_.get(); }
  const ArmPlacement& placement() const { return placement_; }
  const Joints& lower() const { return lower_; }                    // rad
  const Joints& upper() const { return upper_; }                    // rad
  const Joints& velocity_limit() const { return velocity_limit_; }  // rad/s
  const Joints& reset_posture() const { return reset_; }            // rad
  int ee_site() const { return ee_site_; }
  // World pose of the EE site at joints q and, when J is non-null, its Jacobian (column j = [a_j × (p − o_j); a_j]
  // from the world hinge axes a_j and anchors o_j). Thread-safe and allocation-free: the hot path of IK.
  math::Pose ee_pose(const Joints& q, Jacobian* J = nullptr) const;
  int joint_id(int j) const { return joint_id_[j]; }  // j = 0..6
  int qpos_address(int j) const { return qpos_adr_[j]; }
  // A bound on reach, for rejecting targets cheaply. The wrist point (joint 7's anchor) is fixed in the EE frame
  // (wrist_in_ee, m) and the shoulder point (joint 2's anchor, on joint 1's axis) is fixed in the world; at any
  // joints, |wrist − shoulder| ≤ reach (m), the sum of the anchor-to-anchor lengths of joints 2…7 (the
  // triangle inequality; joint limits only shorten it). has_reach_bound() is false for an arm whose joint 2
  // anchor is off joint 1's axis.
  bool has_reach_bound() const { return has_reach_bound_; }
  const math::Vec3& shoulder() const { return shoulder_; }
  const math::Vec3& wrist_in_ee() const { return wrist_in_ee_; }
  double reach() const { return reach_; }

 private:
  ArmPlacement placement_;
  ModelPtr model_;
  Joints lower_, upper_, velocity_limit_, reset_;
  int ee_site_ = -1;
  int joint_id_[kArmDof] = {};
  int qpos_adr_[kArmDof] = {};
  // The kinematic chain world → EE site's body, root first, read from the compiled model: each body's fixed
  // offset in its parent and its hinge (MuJoCo's convention: rotation by q − qpos0 about `axis` through
  // `anchor`, both in the body frame). mj_kinematics walks every body, geom and site with quaternion algebra
  // (≈ 750 ns with the Jacobian); this chain is the seven rotations (tests hold the two to 1e-12). A fixed
  // rotation that is a signed permutation (to 1e-12: Franka's quarter turns) is applied as one, exactly, and a
  // hinge about a coordinate axis as a turn of two columns: ≈ 285 ns with the Jacobian instead of ≈ 430.
  struct Link {
    math::Mat3 rotation = math::Mat3::Identity();
    math::Vec3 offset = math::Vec3::Zero();
    int joint = -1;  // 0..6, or −1 for a fixed body
    math::Vec3 axis = math::Vec3::UnitZ(), anchor = math::Vec3::Zero();
    bool anchored = false;  // anchor ≠ 0 (Franka's joints sit at their bodies' origins: the FK skips them)
    double q0 = 0.0;
    bool permutation = false;  // rotation.col(j) = sign[j] · e_{column[j]}
    int column[3] = {0, 1, 2};
    double sign[3] = {1, 1, 1};
    int axis_index = -1;  // axis = axis_sign · e_{axis_index}, or −1 for another axis
    double axis_sign = 1.0;
  };
  std::vector<Link> chain_;
  math::Mat3 site_rotation_ = math::Mat3::Identity();
  math::Vec3 site_offset_ = math::Vec3::Zero();
  bool has_reach_bound_ = false;
  math::Vec3 shoulder_ = math::Vec3::Zero(), wrist_in_ee_ = math::Vec3::Zero();
  double reach_ = 0.0;
};

// A workspace (private mjData) on a PandaModel: not thread-safe, make one a thread. No allocation per call.
class PandaKinematics {
 public:
  explicit PandaKinematics(std::shared_ptr<const PandaModel> arm);
  ~PandaKinematics();
  PandaKinematics(const PandaKinematics&) = delete;
  PandaKinematics& operator=(const PandaKinematics&) = delete;

  const PandaModel& arm() const { return *arm_; }
  // World pose of any site of the model at q (e.g. "flange"); site = mj_name2id index. The fingers stay at
  // `opening` (m, 0..0.08) for sites on them.
  math::Pose site_pose(int site, const Joints& q, double opening = 0.0);
  // World pose of any body at q and gripper opening (m).
  math::Pose body_pose(int body, const Joints& q, double opening = 0.0);

 private:
  void forward(const Joints& q, double opening);
  math::Pose site_pose_now(int site) const;

  std::shared_ptr<const PandaModel> arm_;
  mjData_* data_ = nullptr;
  int finger_qpos_[2] = {-1, -1};
};

}  // namespace rekep::robot
