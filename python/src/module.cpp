// rekep._core: the extension behind the Python package rekep (python/rekep/__init__.py re-exports it).
#include <algorithm>

#include "common.hpp"
#include "robot/data_path.hpp"

namespace rekep::py {

Array as_array(const py::handle& a, const std::string& name, const std::vector<py::ssize_t>& shape) {
  Array arr;
  try {
    arr = Array::ensure(a);
  } catch (const py::error_already_set&) {
  }
  if (!arr) throw py::type_error(name + ": expected an array of numbers");
  auto dims = [](const std::vector<py::ssize_t>& s) {
    std::string t = "(";
    for (std::size_t i = 0; i < s.size(); ++i)
      t += (i ? ", " : "") + (s[i] < 0 ? std::string("n") : std::to_string(s[i]));
    return t + (s.size() == 1 ? ",)" : ")");
  };
  std::vector<py::ssize_t> got(arr.shape(), arr.shape() + arr.ndim());
  bool ok = got.size() == shape.size();
  for (std::size_t i = 0; ok && i < shape.size(); ++i) ok = shape[i] < 0 || shape[i] == got[i];
  if (!ok) throw py::value_error(name + ": expected shape " + dims(shape) + ", got " + dims(got));
  return arr;
}

math::Points3 as_points(const py::handle& a, const std::string& name) {
  const Array arr = as_array(a, name, {-1, 3});
  return Eigen::Map<const math::Points3>(arr.data(), arr.shape(0), 3);
}

Eigen::VectorXd as_vector(const py::handle& a, const std::string& name, py::ssize_t n) {
  const Array arr = as_array(a, name, {n});
  return Eigen::Map<const Eigen::VectorXd>(arr.data(), arr.shape(0));
}

math::Pose as_pose7(const py::handle& a, const std::string& name) {
  const Eigen::VectorXd v = as_vector(a, name + " (pose7 [x y z qx qy qz qw])", 7);
  try {
    return math::Pose::from_pose7(v);
  } catch (const std::invalid_argument& e) {
    throw py::value_error(name + ": " + e.what());
  }
}

math::Pose as_pose_any(const py::handle& a, const std::string& name) {
  const Array arr = Array::ensure(a);
  if (arr && arr.ndim() == 2) {
    const Array m = as_array(a, name + " (4 x 4 homogeneous matrix)", {4, 4});
    return math::Pose::from_matrix(Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(m.data()));
  }
  return as_pose7(a, name);
}

py::array_t<double> pose7_array(const math::Pose& p) { return vector_array(p.pose7()); }

py::array_t<double> points_array(const math::Points3& p) {
  py::array_t<double> out({p.rows(), Eigen::Index(3)});
  std::copy(p.data(), p.data() + p.size(), out.mutable_data());
  return out;
}

py::array_t<double> vector_array(const Eigen::VectorXd& v) {
  py::array_t<double> out(v.size());
  std::copy(v.data(), v.data() + v.size(), out.mutable_data());
  return out;
}

}  // namespace rekep::py

PYBIND11_MODULE(_core, m) {
  namespace py = pybind11;
  m.doc() = "ReKep in C++: the constraint language, the sub-goal and path solvers, the MuJoCo simulator and the loop";
  m.attr("__version__") = REKEP_VERSION;
  // Where the installed package's data lies relative to the package folder (<prefix>/share/rekep).
  m.attr("_data_relative") = REKEP_PY_DATA_RELATIVE;
  m.def(
      "add_data_root", [](const std::string& root) { rekep::robot::add_data_root(root); }, py::arg("root"),
      "Search this folder (laid out as share/rekep: models/, tasks/, configs/) for data, after $REKEP_DATA_DIR");
  m.def(
      "data_roots",
      [] {
        std::vector<std::string> out;
        for (const auto& r : rekep::robot::data_roots()) out.push_back(r.string());
        return out;
      },
      "The data folders searched, in order");
  rekep::py::bind_lang(m);
  rekep::py::bind_solve(m);
  rekep::py::bind_sim(m);
}
