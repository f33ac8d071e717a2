// Hand-written constraints and a toy arm for the solver tests (the pen program's functions, in C++).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <memory>
#include <string>

#include "robot/ik.hpp"
#include "solve/constraint.hpp"

namespace rekep::solve::testing {

// A constraint from a value function; the gradient by central differences of that function (test-only: the
// product's constraints come from lang with exact gradients).
class LambdaConstraint final : public Constraint {
 public:
  using Fn = std::function<double(const Eigen::Vector3d& ee, const Eigen::MatrixXd& kp)>;  // kp: K × 3
  LambdaConstraint(std::string name, Fn f) : name_(std::move(name)), f_(std::move(f)) {}
  double evaluate(const double* ee, const double* keypoints, int k, double* d_ee, double* d_kp) noexcept override {
    Eigen::Vector3d e(ee[0], ee[1], ee[2]);
    Eigen::MatrixXd kp(k, 3);
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < 3; ++j) kp(i, j) = keypoints[3 * i + j];
    const double v = f_(e, kp);
    const double h = 1e-7;
    if (d_ee)
      for (int j = 0; j < 3; ++j) {
        Eigen::Vector3d a = e, b = e;
        a[j] += h;
        b[j] -= h;
        d_ee[j] = (f_(a, kp) - f_(b, kp)) / (2 * h);
      }
    if (d_kp)
      for (int i = 0; i < k; ++i)
        for (int j = 0; j < 3; ++j) {
          Eigen::MatrixXd a = kp, b = kp;
          a(i, j) += h;
          b(i, j) -= h;
          d_kp[3 * i + j] = (f_(e, a) - f_(e, b)) / (2 * h);
        }
    return v;
  }
  std::string name() const override { return name_; }

 private:
  std::string name_;
  Fn f_;
};

inline std::shared_ptr<Constraint> make(std::string name, LambdaConstraint::Fn f) {
  return std::make_shared<LambdaConstraint>(std::move(name), std::move(f));
}

// The pen program's constraints (program.md), keypoints indexed as there.
inline std::shared_ptr<Constraint> ee_at_keypoint(int i) {
  return make("ee_at_kp" + std::to_string(i), [i](const Eigen::Vector3d& ee, const Eigen::MatrixXd& kp) {
    return (ee - kp.row(i).transpose()).norm();
  });
}
inline std::shared_ptr<Constraint> pen_upright() {
  return make("pen_upright", [](const Eigen::Vector3d&, const Eigen::MatrixXd& kp) {
    const Eigen::Vector3d axis = (kp.row(1) - kp.row(0)).transpose();
    return axis.cross(Eigen::Vector3d::UnitZ()).norm();
  });
}
inline std::shared_ptr<Constraint> pen_above_holder() {
  return make("pen_above_holder", [](const Eigen::Vector3d&, const Eigen::MatrixXd& kp) {
    const Eigen::Vector3d rim = kp.middleRows(3, 4).colwise().mean().transpose();
    return (kp.row(1).transpose() - (rim + Eigen::Vector3d(0, 0, 0.2))).norm();
  });
}

// A toy arm: reaches every pose within `reach` of its base, from the seed if within reach/2, else after one
// restart. q = [target x, y, z, 0] (4 "joints"). Deterministic, piecewise constant descent count.
class ToyArm final : public robot::InverseKinematics {
 public:
  ToyArm(Eigen::Vector3d base, double reach)
      : base_(std::move(base)), reach_(reach), reset_(Eigen::VectorXd::Zero(4)) {}
  int dof() const override { return 4; }
  robot::IkResult solve(const math::Pose& target, const Eigen::VectorXd&) const override {
    robot::IkResult r;
    const double d = (target.position - base_).norm();
    r.success = std::isfinite(d) && d <= reach_;
    r.restarts = d <= reach_ / 2 ? 0 : 1;
    r.q = Eigen::VectorXd::Zero(4);
    r.q.head<3>() = target.position - base_;
    return r;
  }
  const Eigen::VectorXd& reset_posture() const override { return reset_; }

 private:
  Eigen::Vector3d base_;
  double reach_;
  Eigen::VectorXd reset_;
};

}  // namespace rekep::solve::testing
