#include "solve/lang_constraint.hpp"

#include <limits>

namespace rekep::solve {

LangConstraint::LangConstraint(const lang::Constraint& c, std::vector<char> held)
    : name_(c.name), tape_(c.tape), held_(std::move(held)), ws_(c.tape.workspace_size()) {}

double LangConstraint::evaluate(const double* ee, const double* keypoints, int num_keypoints, double* d_ee,
                                double* d_kp) noexcept {
  if (num_keypoints != tape_.num_keypoints()) return std::numeric_limits<double>::quiet_NaN();
  const lang::GraspState held(held_.data(), held_.size());
  if (d_ee && d_kp) return tape_.gradient(ee, keypoints, held, ws_, d_ee, d_kp);
  return tape_.value(ee, keypoints, held, ws_);
}

ConstraintList stage_constraints(const lang::Program& program, int stage, bool path, const std::vector<char>& held,
                                 int arm) {
  ConstraintList out;
  const lang::ArmStage& s = program.at(stage, arm);
  for (const lang::Constraint& c : path ? s.path : s.subgoal) out.push_back(std::make_shared<LangConstraint>(c, held));
  return out;
}

}  // namespace rekep::solve
