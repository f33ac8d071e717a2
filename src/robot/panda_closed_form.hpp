// Closed-form inverse kinematics of the Panda for a chosen joint 7 angle (the arm's redundancy parameter): the
// geometric solution of He & Liu (2021, "Analytical inverse kinematics for Franka Emika Panda — a geometrical
// solver for 7-DOF manipulators with unconventional design"), derived here from Franka's modified-DH chain:
//   q7 fixes the wrist frame 6; |shoulder − wrist| fixes q4 (elbow triangle); the shoulder seen from frame 6
//   fixes q5 and q6; the rest of the rotation is Z(q1) Y(q2) Z(q3).
// Up to 8 solutions (two elbows × two wrists × two shoulders), those inside the joint limits returned. Written
// by hand: no Debian library solves the Panda in closed form (KDL and TRAC-IK are numeric and not packaged).
// About a microsecond a call, against tens for a damped least-squares descent: what makes the reachability cost
// of the solvers cheap (PandaIk::solve_if_reachable).
#pragma once

#include "robot/kinematics.hpp"

namespace rekep::robot {

class PandaClosedForm {
 public:
  static constexpr int kMaxSolutions = 8;
  // The solver for `arm` (its base placement, limits and EE site). applicable() is false when the arm's compiled
  // chain is not Franka's DH chain (checked against arm.ee_pose at construction, to 1e-9 m / rad).
  explicit PandaClosedForm(const PandaModel& arm);
  bool applicable() const { return applicable_; }

  // Joints within the limits that put the EE site at `target` (world pose) with joint 7 at q7 (rad): written to
  // out (room for kMaxSolutions), count returned; 0 when unreachable at this q7 or not applicable(). Exact up to
  // rounding (the tests hold every answer to the arm's own forward kinematics). Thread-safe, allocation-free.
  int solve(const math::Pose& target, double q7, Joints* out) const;

  // False only when no joints within the limits of joints 4 and 7 put the EE site within position_slack (m) and
  // rotation_slack (rad) of `target`: the shoulder–wrist distance the elbow (joint 4's range) can span misses
  // every distance from the shoulder to the wrist positions joint 7's range allows, by more than the slack can
  // move the wrist. A necessary condition of reachability, exact (not sampled): what it rejects, no IK solves
  // to those tolerances. True when not applicable() (nothing is known). ~50 ns.
  bool elbow_can_reach(const math::Pose& target, double position_slack, double rotation_slack) const;

 private:
  const PandaModel& arm_;
  math::Mat3 ee_in_7_R_ = math::Mat3::Identity();  // the EE site in link 7's DH frame (after joint 7)
  math::Vec3 ee_in_7_p_ = math::Vec3::Zero();
  double wrist_lever_ = 0.0;  // m, the largest |wrist O6 − EE site| over joint 7
  bool applicable_ = false;
};

}  // namespace rekep::robot
