// Inverse kinematics of the Panda (robot/ik.hpp): damped least squares (Levenberg–Marquardt with error-based
// damping, Sugihara 2011) on the EE Jacobian, joint limits by clamping, a null-space pull toward the reset
// posture, and deterministic restarts. A descent ends when it meets both tolerances, after max_iterations, or when
// 6 iterations cut the error by less than 10 %. Thread-safe (the kinematics is PandaModel's const chain; the one
// thing remembered between solves, the last seed's kinematics, is per thread); a solve allocates only IkResult::q.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "robot/config.hpp"
#include "robot/ik.hpp"
#include "robot/kinematics.hpp"
#include "robot/panda_closed_form.hpp"

namespace rekep::robot {

class PandaIk final : public InverseKinematics {
 public:
  explicit PandaIk(std::shared_ptr<const PandaModel> arm = std::make_shared<const PandaModel>(),
                   const IkConfig& config = {});
  ~PandaIk() override;

  int dof() const override { return kArmDof; }
  // Target: world pose of the EE site (fingertip centre, +x approach). Seed: size 7, rad, clamped to the limits; a
  // seed of another size or with non-finite values starts from the reset posture. Descents: the seed's, then up to
  // num_restarts from fixed pseudo-random joints, each first turned toward the target (joint 1 to its azimuth,
  // joint 7 to its closing axis). restarts = descents after the seed's; on failure q is the best joints met.
  IkResult solve(const math::Pose& target, const Eigen::VectorXd& seed) const override;
  const Eigen::VectorXd& reset_posture() const override { return reset_; }
  // The wrist point the target implies is farther from the shoulder than the arm's reach plus what the
  // tolerances allow (PandaModel::reach), or, for Franka's chain, than joint 4's elbow can span from any wrist
  // position joint 7 allows (PandaClosedForm::elbow_can_reach): no joints meet both tolerances.
  bool out_of_reach(const math::Pose& target) const override;
  // With config().closed_form_reachability (and the arm's chain Franka's): the seed's descent as solve(), then
  // restarts in closed form: joint 7's range cut into num_restarts bands (at most 64), nearest the seed's joint 7
  // first, restart d = the solution nearest the seed at three angles across band d (exact, no tolerance).
  // ~20× cheaper than numeric restarts on a failure. Otherwise solve(), except with
  // config().closed_form_failure_test: when the seed's descent fails and the closed form solves the target at none
  // of those angles, a failure without the numeric restarts.
  IkResult solve_if_reachable(const math::Pose& target, const Eigen::VectorXd& seed) const override;

  // World pose of the EE at joints q (size 7, rad).
  math::Pose forward(const Eigen::VectorXd& q) const;
  const PandaModel& arm() const { return *arm_; }
  const IkConfig& config() const { return config_; }

 private:
  struct Best {  // lowest error met so far; cost = position / tolerance + rotation / tolerance
    double cost = std::numeric_limits<double>::infinity();
    Joints q = Joints::Zero();
    double position_error = 0.0, orientation_error = 0.0;
  };
  static constexpr int kStallWindow = 6;
  static constexpr double kStallRatio = 0.9;
  // Joint 7's range cut into min(num_restarts, 64) bands, nearest the seed's joint 7 first; the closed form's
  // angles are kAt across each band.
  struct Bands {
    static constexpr int kMax = 64;
    static constexpr double kAt[3] = {1.0 / 6, 0.5, 5.0 / 6};
    int count = 0;
    int order[kMax] = {};
    double lo = 0.0, width = 0.0;                                                  // rad
    double angle(int d, double at) const { return lo + (order[d] + at) * width; }  // in the d-th nearest band
  };
  Bands bands(const Joints& q_seed) const;
  // Whether the closed form solves goal at any of the bands' angles.
  bool closed_form_solves(const math::Pose& goal, const Joints& q_seed) const;
  // solve(); with screen_restarts, no restarts after a failed seed descent unless closed_form_solves.
  IkResult run_descents(const math::Pose& target, const Eigen::VectorXd& seed, bool screen_restarts) const;
  // One damped least-squares descent from q; true when it meets the tolerances (best then holds its solution).
  bool descend(const math::Pose& goal, Joints q, int& iterations, Best& best, bool from_seed) const;
  // ee_pose(q, &J) at a seed: remembered per thread for the last seed met (the solvers call the IK thousands of
  // times a solve from one seed, the current joints), keyed by this IK's id_ and q's bits.
  math::Pose seed_pose(const Joints& q, Jacobian& J) const;
  // One damped least-squares step (rad) for the weighted error e and Jacobian J, plus the joint motion `pull`
  // (rad) projected on J's damped null space (J's null space as the error vanishes); scaled down to max_step.
  Joints step(const Jacobian& J, const Eigen::Matrix<double, 6, 1>& e, const Joints& pull) const;
  // The seed clamped to the limits; the reset posture for one of the wrong size or with non-finite values.
  Joints seed_joints(const Eigen::VectorXd& seed) const;
  // A restart's start turned toward the goal (joint 1 to its azimuth, joint 7 to its closing axis).
  Joints aim(Joints q, const math::Pose& goal) const;

  std::shared_ptr<const PandaModel> arm_;
  PandaClosedForm closed_form_;
  IkConfig config_;
  Eigen::VectorXd reset_;
  std::vector<Joints> restart_seeds_;
  std::uint64_t id_ = 0;  // unique per instance (seed_pose's key)
};

}  // namespace rekep::robot
