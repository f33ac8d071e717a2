// rekep.Program / Stage / Constraint / LangError: the constraint language from Python.
#include <cmath>
#include <memory>

#include "common.hpp"
#include "solve/lang_constraint.hpp"

namespace rekep::py {

namespace {

std::vector<char> held_flags(const py::object& held, int k) {
  std::vector<char> out(std::size_t(k), 0);
  if (held.is_none()) return out;
  const auto v = held.cast<std::vector<bool>>();
  if (int(v.size()) != k)
    throw py::value_error("held: expected " + std::to_string(k) + " flags (one per keypoint), got " +
                          std::to_string(v.size()));
  for (int i = 0; i < k; ++i) out[std::size_t(i)] = v[std::size_t(i)];
  return out;
}

// Value and gradient of a compiled constraint at (ee, keypoints), checking the shapes against its K.
py::tuple value_and_grad(const ProgramConstraint& pc, const py::handle& ee, const py::handle& kp,
                         const py::object& held) {
  const Eigen::VectorXd e = as_vector(ee, pc.c.name + ": end_effector", 3);
  const math::Points3 k = as_points(kp, pc.c.name + ": keypoints");
  if (k.rows() != pc.num_keypoints)
    throw py::value_error(pc.c.name + ": keypoints: expected " + std::to_string(pc.num_keypoints) +
                          " rows (the program was compiled for K = " + std::to_string(pc.num_keypoints) + "), got " +
                          std::to_string(k.rows()));
  solve::LangConstraint c(pc.c, held_flags(held, pc.num_keypoints));
  py::array_t<double> d_ee(3);
  py::array_t<double> d_kp({py::ssize_t(k.rows()), py::ssize_t(3)});
  const double v = c.evaluate(e.data(), k.data(), int(k.rows()), d_ee.mutable_data(), d_kp.mutable_data());
  return py::make_tuple(v, d_ee, d_kp);
}

py::list wrap(const std::vector<lang::Constraint>& cs, int k) {
  py::list out;
  for (const lang::Constraint& c : cs) out.append(ProgramConstraint{c, k});
  return out;
}

py::dict diagnostic_dict(const lang::Diagnostic& d) {
  py::dict o;
  o["file"] = d.file;
  o["function"] = d.function;
  o["line"] = d.line;
  o["column"] = d.column;
  o["message"] = d.message;
  o["source_line"] = d.source_line;
  o["warning"] = d.warning;
  o["text"] = d.format();
  return o;
}

std::optional<int> keypoints_arg(const py::object& k) {
  if (k.is_none()) return std::nullopt;
  return k.cast<int>();
}

}  // namespace

void bind_lang(py::module_& m) {
  // LangError(ValueError): str() lists every diagnostic "file:line:col: error: …"; .diagnostics holds them as
  // dicts; .file/.line/.column are the first one's.
  static py::exception<lang::LangError> lang_error(m, "LangError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const lang::LangError& e) {
      py::object err = py::handle(lang_error.ptr())(e.what());
      py::list ds;
      for (const lang::Diagnostic& d : e.diagnostics()) ds.append(diagnostic_dict(d));
      err.attr("diagnostics") = ds;
      const lang::Diagnostic first = e.diagnostics().empty() ? lang::Diagnostic{} : e.diagnostics().front();
      err.attr("file") = first.file;
      err.attr("line") = first.line;
      err.attr("column") = first.column;
      PyErr_SetObject(lang_error.ptr(), err.ptr());
    }
  });

  py::class_<ProgramConstraint>(m, "Constraint",
                                "One compiled constraint function: cost c(end_effector, keypoints), satisfied iff <= 0")
      .def_property_readonly("name", [](const ProgramConstraint& c) { return c.c.name; })
      .def_property_readonly("docstring", [](const ProgramConstraint& c) { return c.c.docstring; })
      .def_property_readonly("source", [](const ProgramConstraint& c) { return c.c.source; })
      .def_property_readonly("file", [](const ProgramConstraint& c) { return c.c.file; })
      .def_property_readonly("line", [](const ProgramConstraint& c) { return c.c.line; })
      .def_property_readonly("num_keypoints", [](const ProgramConstraint& c) { return c.num_keypoints; })
      .def(
          "__call__",
          [](const ProgramConstraint& c, const py::handle& ee, const py::handle& kp, const py::object& held) {
            return value_and_grad(c, ee, kp, held)[0].cast<double>();
          },
          py::arg("end_effector"), py::arg("keypoints"), py::arg("held") = py::none(),
          "The cost at end_effector (3,) and keypoints (K, 3), world metres; held: K flags (grasped objects)")
      .def("value_and_grad", &value_and_grad, py::arg("end_effector"), py::arg("keypoints"),
           py::arg("held") = py::none(), "(cost, d cost/d end_effector (3,), d cost/d keypoints (K, 3))")
      .def("__repr__", [](const ProgramConstraint& c) {
        return "<rekep.Constraint " + c.c.name + " (" + c.c.file + ":" + std::to_string(c.c.line) + ")>";
      });

  py::class_<lang::ArmStage>(m, "Stage", "The constraints of one arm in one stage")
      .def_readonly("grasp_keypoint", &lang::ArmStage::grasp_keypoint)
      .def_readonly("release_keypoint", &lang::ArmStage::release_keypoint);

  using ProgramPtr = std::shared_ptr<lang::Program>;
  py::class_<lang::Program, ProgramPtr>(m, "Program", "A compiled constraint program (stages x arms)")
      .def_readonly("num_stages", &lang::Program::num_stages)
      .def_readonly("num_arms", &lang::Program::num_arms)
      .def_readonly("num_keypoints", &lang::Program::num_keypoints)
      .def_readonly("num_keypoints_used", &lang::Program::num_keypoints_used)
      .def_readonly("comments", &lang::Program::comments)
      .def_property_readonly("warnings",
                             [](const lang::Program& p) {
                               py::list ws;
                               for (const lang::Diagnostic& d : p.warnings) ws.append(diagnostic_dict(d));
                               return ws;
                             })
      .def(
          "subgoal_constraints",
          [](const lang::Program& p, int stage, int arm) {
            return wrap(p.at(stage - 1, arm).subgoal, p.num_keypoints);
          },
          py::arg("stage"), py::arg("arm") = 0, "The sub-goal constraints of a stage (1-based, as in the answer)")
      .def(
          "path_constraints",
          [](const lang::Program& p, int stage, int arm) { return wrap(p.at(stage - 1, arm).path, p.num_keypoints); },
          py::arg("stage"), py::arg("arm") = 0, "The path constraints of a stage (1-based)")
      .def(
          "stage", [](const lang::Program& p, int stage, int arm) { return p.at(stage - 1, arm); }, py::arg("stage"),
          py::arg("arm") = 0, "grasp/release keypoints of a stage (1-based)")
      .def(
          "constraints",
          [](const lang::Program& p) {
            py::list out;
            for (const lang::Constraint* c : p.all()) out.append(ProgramConstraint{*c, p.num_keypoints});
            return out;
          },
          "Every constraint, stage by stage, arm by arm, sub-goal first");

  m.def(
      "load_program",
      [](const std::string& path, const py::object& k) {
        return std::make_shared<lang::Program>(lang::load_program(path, keypoints_arg(k)));
      },
      py::arg("path"), py::arg("keypoints") = py::none(),
      "Compile an answer file (.md/.txt) or a reference-layout folder (metadata.json + stage*_constraints.txt)."
      " keypoints: K the tapes take (default: inferred, or metadata's). Raises LangError with file:line:col");
  m.def(
      "parse_answer",
      [](const std::string& text, const py::object& k, const std::string& file) {
        return std::make_shared<lang::Program>(lang::parse_answer(text, keypoints_arg(k), file));
      },
      py::arg("text"), py::arg("keypoints") = py::none(), py::arg("file") = "answer",
      "Compile an answer text; `file` names it in diagnostics");
}

namespace {

// A Python callable f(end_effector, keypoints) -> float as a solver constraint, forward differences.
class CallableConstraint final : public solve::Constraint {
 public:
  CallableConstraint(py::object f, std::string name) : f_(std::move(f)), name_(std::move(name)) {}
  double evaluate(const double* ee, const double* kp, int k, double* d_ee, double* d_kp) noexcept override {
    try {
      std::vector<double> e(ee, ee + 3), p(kp, kp + 3 * k);
      const double v = call(e, p, k);
      if (d_ee || d_kp) {
        constexpr double h = 1.4901161193847656e-08;  // scipy's default step (reference-behaviour.md §2.3)
        for (int i = 0; i < 3 && d_ee; ++i) {
          const double s = e[std::size_t(i)];
          e[std::size_t(i)] = s + h;
          d_ee[i] = (call(e, p, k) - v) / h;
          e[std::size_t(i)] = s;
        }
        for (int i = 0; i < 3 * k && d_kp; ++i) {
          const double s = p[std::size_t(i)];
          p[std::size_t(i)] = s + h;
          d_kp[i] = (call(e, p, k) - v) / h;
          p[std::size_t(i)] = s;
        }
      }
      return v;
    } catch (py::error_already_set& err) {
      // The solvers charge NaN as a violation; the error is reported once, not silently dropped.
      if (!warned_) PyErr_WarnEx(PyExc_RuntimeWarning, (name_ + " raised: " + err.what()).c_str(), 1);
      warned_ = true;
      return NAN;
    }
  }
  std::string name() const override { return name_; }

 private:
  double call(const std::vector<double>& e, const std::vector<double>& p, int k) {
    py::array_t<double> ea(3, e.data());
    py::array_t<double> pa({py::ssize_t(k), py::ssize_t(3)}, p.data());
    return f_(ea, pa).cast<double>();
  }
  py::object f_;
  std::string name_;
  bool warned_ = false;
};

}  // namespace

solve::ConstraintList to_constraints(const py::handle& list, const std::vector<char>& held, int k,
                                     const std::string& what) {
  solve::ConstraintList out;
  if (list.is_none()) return out;
  int i = 0;
  for (const py::handle item : list) {
    const std::string where = what + "[" + std::to_string(i++) + "]";
    if (py::isinstance<ProgramConstraint>(item)) {
      const auto& pc = item.cast<const ProgramConstraint&>();
      if (pc.num_keypoints != k)
        throw py::value_error(where + " (" + pc.c.name + "): compiled for K = " + std::to_string(pc.num_keypoints) +
                              " keypoints, the problem has " + std::to_string(k) +
                              " (load the program with keypoints=" + std::to_string(k) + ")");
      out.push_back(std::make_shared<solve::LangConstraint>(pc.c, held));
    } else if (PyCallable_Check(item.ptr())) {
      const std::string name = py::hasattr(item, "__name__") ? item.attr("__name__").cast<std::string>() : where;
      out.push_back(std::make_shared<CallableConstraint>(py::reinterpret_borrow<py::object>(item), name));
    } else {
      throw py::type_error(where + ": expected a rekep.Constraint or a callable f(end_effector, keypoints)");
    }
  }
  return out;
}

}  // namespace rekep::py
