// What the solvers need of a ReKep constraint (A.3): a cost c(end_effector, keypoints), satisfied iff ≤ 0,
// with its exact gradient. `lang` compiles the VLM's functions into these (solve/lang_constraint.hpp);
// tests write them by hand.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace rekep::solve {

class Constraint {
 public:
  virtual ~Constraint() = default;
  // ee: 3 doubles (m, world); keypoints: num_keypoints × 3, row-major (m, world; the scene keypoints, without
  // the end-effector row). When d_ee / d_kp are non-null they are overwritten with ∂c/∂ee (3) and ∂c/∂kp
  // (3 · num_keypoints). Never throws, never allocates; may return NaN or ±inf (the solvers charge those as a
  // violation). Not thread-safe: each instance owns its workspace.
  virtual double evaluate(const double* ee, const double* keypoints, int num_keypoints, double* d_ee,
                          double* d_kp) noexcept = 0;
  virtual std::string name() const = 0;  // for reports, e.g. "stage2_subgoal_constraint1"
};

using ConstraintList = std::vector<std::shared_ptr<Constraint>>;

}  // namespace rekep::solve
