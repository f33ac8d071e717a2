// Cost terms shared by the sub-goal and path solvers (internal to solve): scene collision of points carried
// rigidly by the end-effector, and constraint violation with the grasped object's keypoints carried along.
// Gradients are returned w.r.t. the pose's position (g_t) and a body-frame rotation perturbation (g_body,
// R ← R Exp(δ)); solve/so3.hpp maps them to Euler angles.
#pragma once

#include <array>
#include <cstring>
#include <unordered_map>
#include <vector>

#include "math/pose.hpp"
#include "math/sampling.hpp"
#include "scene/esdf.hpp"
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

  // Σ_points max(0, sdf(R q + t) + margin) (sdf positive inside obstacles, m).
  double collision(const math::Mat3& R, const math::Vec3& t, double margin, math::Vec3* g_t,
                   math::Vec3* g_body) const;

  // Σ_i max(0, c_i(ee', kp')) with ee' = t and movable keypoints moved rigidly; a non-finite c_i costs
  // `penalty` and counts in *nonfinite. values (size cs.size(), may be null) receives every raw c_i. With
  // `other`, the other arm's held keypoints move with other->R, other->t (else they stay where observed), and
  // with g_t the gradient w.r.t. that pose is added to other->g_t, other->g_body.
  double constraints(const ConstraintList& cs, const math::Mat3& R, const math::Vec3& t, double penalty,
                     double* values, int* nonfinite, math::Vec3* g_t, math::Vec3* g_body, Carrier* other = nullptr);

  int num_keypoints() const { return int(kp_.rows()); }
  const math::Points3& collision_local() const { return collision_local_; }
  const scene::Esdf* esdf() const { return esdf_; }

 private:
  const scene::Esdf* esdf_;
  math::Points3 collision_local_;     // N × 3, in the current EE frame
  math::Points3 kp_;                  // K × 3 world keypoints, movable rows rewritten per evaluation
  std::vector<int> movable_;          // rows of kp_ that follow the pose
  math::Points3 movable_local_;       // those rows in the current EE frame
  std::vector<int> carried_;          // rows the other arm holds
  math::Points3 carried_local_;       // those rows in the other arm's current EE frame
  math::Points3 carried_observed_;    // and where they were observed (world)
  std::vector<double> d_kp_;          // 3K gradient buffer
};

// The reachability answers of one solve by a pose's exact normalised variables (6 doubles, bit for bit). Within a
// solve the IK's seed is fixed and the IK deterministic, so a repeated pose gets the same answer without solving:
// SLSQP evaluates the same points again and again (40–70 % of the sub-goal's IK calls on the pen problems).
class IkMemo {
 public:
  struct Answer {
    bool success = false;
    int restarts = 0;
    double reset_distance = 0.0;  // rad, ‖q − q_reset‖ without the last joint; ∞ on failure (unclipped)
  };
  const Answer* find(const double* x) const {
    const auto it = map_.find(key(x));
    return it == map_.end() ? nullptr : &it->second;
  }
  void insert(const double* x, const Answer& a) { map_.emplace(key(x), a); }

 private:
  using Key = std::array<std::uint64_t, 6>;
  static Key key(const double* x) {
    Key k;
    std::memcpy(k.data(), x, sizeof k);
    return k;
  }
  struct Hash {
    std::size_t operator()(const Key& k) const {
      std::uint64_t h = 0x9e3779b97f4a7c15ull;
      for (std::uint64_t v : k) h = (h ^ v) * 0x100000001b3ull + (h >> 29);
      return std::size_t(h);
    }
  };
  std::unordered_map<Key, Answer, Hash> map_;
};

}  // namespace rekep::solve
