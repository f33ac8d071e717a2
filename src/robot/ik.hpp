// Inverse kinematics as the solvers see it: the engine of the reachability cost (reference §4, paper A.8).
// Implementations: robot::PandaIk (MuJoCo model, damped least squares). Solver tests may use any other arm.
#pragma once

#include <Eigen/Core>

#include "math/pose.hpp"

namespace rekep::robot {

struct IkResult {
  bool success = false;            // both errors under the tolerances
  int iterations = 0;              // total iterations over all restarts
  int restarts = 0;                // restarts used (0 = solved from the seed)
  double position_error = 0.0;     // m, |p_target − p(q)|
  double orientation_error = 0.0;  // rad, rotation distance of target and R(q)
  Eigen::VectorXd q;               // joint positions (rad), best found; size dof()
};

class InverseKinematics {
 public:
  virtual ~InverseKinematics() = default;
  virtual int dof() const = 0;
  // Joint positions that put the end-effector frame at `target` (world frame), starting from `seed` (rad,
  // size dof()). Deterministic for the same inputs. Never throws; a non-finite target returns success = false.
  virtual IkResult solve(const math::Pose& target, const Eigen::VectorXd& seed) const = 0;
  // True only when solve() cannot succeed for this target whatever the seed (a cheap necessary test, e.g.
  // beyond the arm's reach): callers that need only success skip the solve. false = may be reachable.
  virtual bool out_of_reach(const math::Pose& target) const { return !target.position.allFinite(); }
  // The reachability test of the solvers' costs: for callers that read only success, restarts and a success's
  // q, not a failed solve's best-effort joints (q empty on failure). Here solve(), or a failure without solving
  // when out_of_reach(target); an arm with a faster exact test may answer with it (PandaIk: closed form).
  virtual IkResult solve_if_reachable(const math::Pose& target, const Eigen::VectorXd& seed) const {
    return out_of_reach(target) ? IkResult{} : solve(target, seed);
  }
  // The reset posture (rad) the null space pulls toward and the reset regulariser measures against.
  virtual const Eigen::VectorXd& reset_posture() const = 0;
};

}  // namespace rekep::robot
