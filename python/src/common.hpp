// Shared by the binding files: NumPy ↔ Eigen conversions with errors naming the argument and the shape
// expected, and the binders each file defines (module.cpp calls them).
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "lang/program.hpp"
#include "math/pose.hpp"
#include "math/sampling.hpp"
#include "solve/constraint.hpp"

namespace rekep::py {

namespace py = pybind11;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// A float64 C-ordered copy of `a`; throws ValueError "name: expected shape …, got …" when its shape differs
// (-1 = any length on that axis).
Array as_array(const py::handle& a, const std::string& name, const std::vector<py::ssize_t>& shape);
math::Points3 as_points(const py::handle& a, const std::string& name);  // N × 3
Eigen::VectorXd as_vector(const py::handle& a, const std::string& name, py::ssize_t n = -1);
math::Pose as_pose7(const py::handle& a, const std::string& name);     // [x y z qx qy qz qw]
math::Pose as_pose_any(const py::handle& a, const std::string& name);  // pose7 or a 4 × 4 matrix
py::array_t<double> pose7_array(const math::Pose& p);
py::array_t<double> points_array(const math::Points3& p);
py::array_t<double> vector_array(const Eigen::VectorXd& v);

// rekep.Constraint: one compiled function of a program, with the reference's call f(end_effector, keypoints).
// `held` (K flags, the keypoint's object is grasped) is what get_grasping_cost_by_keypoint_idx reads.
struct ProgramConstraint {
  lang::Constraint c;
  int num_keypoints = 0;
};

// The solvers' constraints from a Python list: rekep.Constraint entries run as compiled (exact gradients),
// any other callable f(end_effector (3,), keypoints (K, 3)) -> float through Python with forward-difference
// gradients (1 + 3 + 3K calls an evaluation with gradient). `what` names the argument in errors.
solve::ConstraintList to_constraints(const py::handle& list, const std::vector<char>& held, int num_keypoints,
                                     const std::string& what);

void bind_lang(py::module_& m);
void bind_solve(py::module_& m);
void bind_sim(py::module_& m);

}  // namespace rekep::py
