// Cost terms shared by the sub-goal and path solvers (internal to solve): scene collision of points carried
// rigidly by the end-effector, and constraint violation with the grasped object's keypoints carried along.
// Gradients are returned w.r.t. the pose's position (g_t) and a body-frame rotation perturbation (g_body,
// R ← R Exp(δ)); solve/so3.hpp maps them to Euler angles.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "math/pose.hpp"
#include "math/sampling.hpp"
#include "robot/ik.hpp"
#include "scene/esdf.hpp"
#include "solve/config.hpp"
#include "solve/constraint.hpp"

namespace rekep::solve {

class PoseTerms {
 public:
  // ee: the current end-effector pose (world); points are given in the world and re-expressed in its frame
  // (the reference's centering by inv(T_ee)). keypoints: K × 3; movable: K flags; collision: N × 3.
  // other_ee / other_movable (two arms): the keypoints the other arm holds (and this one does not), carried by
  // that arm's pose instead (see Carrier).
  PoseTerms(const math::Pose& ee, const math::Points3& keypoints, const std::vector<bool>& movable,
            const math::Points3& collision, const scene::Esdf* esdf, const math::Pose* other_ee = nullptr,
            const std::vector<bool>* other_movable = nullptr);

  // The other arm's candidate pose for its held keypoints, and where the gradient w.r.t. that pose goes
  // (position, body rotation; accumulated).
  struct Carrier {
    math::Mat3 R = math::Mat3::Identity();
    math::Vec3 t = math::Vec3::Zero();
    math::Vec3 g_t = math::Vec3::Zero(), g_body = math::Vec3::Zero();
  };

  // Σ_points max(0, sdf(R q + t) + margin) (sdf positive inside obstacles, m); g_t and g_body both or neither.
  double collision(const math::Mat3& R, const math::Vec3& t, double margin, math::Vec3* g_t, math::Vec3* g_body) const;

  // Σ_i max(0, c_i(ee', kp')) with ee' = t and movable keypoints moved rigidly; a non-finite c_i costs
  // `penalty` and counts in *nonfinite. values (size cs.size(), may be null) receives every raw c_i. With
  // `other`, the other arm's held keypoints move with other->R, other->t (else they stay where observed), and
  // with g_t the gradient w.r.t. that pose is added to other->g_t, other->g_body.
  double constraints(const ConstraintList& cs, const math::Mat3& R, const math::Vec3& t, double penalty, double* values,
                     int* nonfinite, math::Vec3* g_t, math::Vec3* g_body, Carrier* other = nullptr);

  int num_keypoints() const { return int(kp_.rows()); }
  const math::Points3& collision_local() const { return collision_local_; }
  const scene::Esdf* esdf() const { return esdf_; }

 private:
  const scene::Esdf* esdf_;
  math::Points3 collision_local_;   // N × 3, in the current EE frame
  math::Points3 kp_;                // K × 3 world keypoints, movable rows rewritten per evaluation
  std::vector<int> movable_;        // rows of kp_ that follow the pose
  math::Points3 movable_local_;     // those rows in the current EE frame
  std::vector<int> carried_;        // rows the other arm holds
  math::Points3 carried_local_;     // those rows in the other arm's current EE frame
  math::Points3 carried_observed_;  // and where they were observed (world)
  std::vector<double> d_kp_;        // 3K gradient buffer
};

// The reachability answers of one solve by a pose's exact normalised variables (6 doubles, bit for bit). Within a
// solve the IK's seed is fixed and the IK deterministic, so a repeated pose gets the same answer without solving:
// SLSQP evaluates the same points again and again (40–70 % of the sub-goal's IK calls on the pen problems).
// A fixed-size open-addressing table, owned by a solver and reused across its solves: nothing is allocated
// after construction; once full it remembers no more poses (answers stay right, they are solved again).
class IkMemo {
 public:
  struct Answer {
    bool success = false;
    int restarts = 0;
    double reset_distance = 0.0;  // rad, ‖q − q_reset‖ without the last joint; ∞ on failure (unclipped)
  };
  explicit IkMemo(int capacity = 0);  // room for `capacity` poses
  // Room for a global solve's answers: the annealing budget plus a local search's overshoot.
  IkMemo(const AnnealingConfig& annealing, const LocalSearchConfig& local)
      : IkMemo(std::max(0, annealing.max_evaluations) + 2 * std::max(0, local.max_evaluations)) {}
  void clear();  // forget every pose (a new solve: another seed), O(1)
  const Answer* find(const double* x) const;
  void insert(const double* x, const Answer& a);

 private:
  using Key = std::array<std::uint64_t, 6>;
  struct Slot {
    Key key{};
    Answer answer;
    std::uint32_t generation = 0;  // in use when equal to the memo's
  };
  static Key key_of(const double* x);
  std::size_t slot_of(const Key& k) const;  // k's slot, or the empty one where it would go
  std::vector<Slot> slots_;
  std::size_t mask_ = 0, size_ = 0, limit_ = 0;
  std::uint32_t generation_ = 1;
};

// The reachability answer at the pose (R, t) whose normalised variables are x (6): from `memo` (may be null) if
// this solve met x before, else solved by ik.solve_if_reachable from `seed` and remembered; *solved tells which.
IkMemo::Answer reachability(const robot::InverseKinematics& ik, const math::Vec3& t, const math::Mat3& R,
                            const Eigen::VectorXd& seed, const double* x, IkMemo* memo, bool* solved);

// The reference's descent count: restarts + 1 on success, max_descents on failure; plus restart_cost when only a
// restart solved it (the seed's descent, from the current joints, did not: the pose lies on another IK branch).
inline double descents(bool success, int restarts, int max_descents, double restart_cost = 0.0) {
  return success ? double(restarts + 1) + (restarts > 0 ? restart_cost : 0.0) : double(max_descents);
}

}  // namespace rekep::solve
