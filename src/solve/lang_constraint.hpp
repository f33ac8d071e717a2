// The solvers' view of the constraint language: lang's compiled tapes as solve::Constraint.
#pragma once

#include <vector>

#include "lang/program.hpp"
#include "solve/constraint.hpp"

namespace rekep::solve {

// One compiled function with the grasp state it reads (get_grasping_cost_by_keypoint_idx) and its own workspace.
class LangConstraint final : public Constraint {
 public:
  // held[i] != 0: the object owning keypoint i is grasped. The tape is copied (the Program may go away).
  LangConstraint(const lang::Constraint& c, std::vector<char> held);
  // NaN when num_keypoints differs from the K the tape was compiled for.
  double evaluate(const double* ee, const double* keypoints, int num_keypoints, double* d_ee,
                  double* d_kp) noexcept override;
  std::string name() const override { return name_; }

 private:
  std::string name_;
  lang::Tape tape_;
  std::vector<char> held_;
  lang::Workspace ws_;
};

// The sub-goal (path = false) or path (path = true) constraints of a stage (0-based) and arm of a program.
ConstraintList stage_constraints(const lang::Program& program, int stage, bool path, const std::vector<char>& held,
                                 int arm = 0);

}  // namespace rekep::solve
