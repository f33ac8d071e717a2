// rekep.SubgoalSolver / rekep.PathSolver: the reference's solver classes (subgoal_solver.py, path_solver.py)
// with its call signatures, argument shapes and units (reference-behaviour.md §2–§3), on our solvers.
#include <chrono>
#include <memory>
#include <optional>

#include "common.hpp"
#include "config/config.hpp"
#include "robot/panda_ik.hpp"
#include "solve/path.hpp"
#include "solve/subgoal.hpp"

namespace rekep::py {

namespace {

// A Python callable as the reachability term's IK: ik(target_pose7 (7,), seed (dof,)) -> (success,
// num_descents, joint_positions) as the reference's Lula result (num_descents 1 = solved from the seed).
class CallableIk final : public robot::InverseKinematics {
 public:
  CallableIk(py::object f, Eigen::VectorXd reset) : f_(std::move(f)), reset_(std::move(reset)) {}
  int dof() const override { return int(reset_.size()); }
  robot::IkResult solve(const math::Pose& target, const Eigen::VectorXd& seed) const override {
    robot::IkResult r;
    try {
      const py::tuple t = f_(pose7_array(target), vector_array(seed)).cast<py::tuple>();
      if (t.size() != 3) throw py::value_error("expected (success, num_descents, joint_positions)");
      r.success = t[0].cast<bool>();
      r.restarts = std::max(0, t[1].cast<int>() - 1);
      r.iterations = r.restarts + 1;
      if (!t[2].is_none()) r.q = as_vector(t[2], "ik result joint_positions", dof());
    } catch (py::error_already_set& e) {
      if (!warned_) PyErr_WarnEx(PyExc_RuntimeWarning, (std::string("ik callable raised: ") + e.what()).c_str(), 1);
      warned_ = true;
      r = {};
    } catch (const py::cast_error& e) {
      if (!warned_)
        PyErr_WarnEx(
            PyExc_RuntimeWarning,
            (std::string("ik callable: expected (success, num_descents, joint_positions): ") + e.what()).c_str(), 1);
      warned_ = true;
      r = {};
    }
    if (!r.success) r.q.resize(0);
    return r;
  }
  const Eigen::VectorXd& reset_posture() const override { return reset_; }

 private:
  py::object f_;
  Eigen::VectorXd reset_;
  mutable bool warned_ = false;
};

// What both solver classes are built from: the configuration (defaults, then a YAML file), the workspace and
// the reachability term's IK (our Panda at robot_base, a Python callable, or none).
struct Setup {
  Config cfg;
  Eigen::Vector3d bounds_min, bounds_max;
  std::shared_ptr<const robot::InverseKinematics> ik;

  Setup(const py::handle& lo, const py::handle& hi, const std::string& config_file, const py::object& ik_arg,
        const py::object& robot_base, const py::object& reset_joint_pos, const py::object& seed)
      : cfg(config::load_file_if_given(config_file)), bounds_min(as_vector(lo, "bounds_min", 3)),
        bounds_max(as_vector(hi, "bounds_max", 3)) {
    if (!(bounds_min.array() < bounds_max.array()).all())
      throw py::value_error("bounds_min must be below bounds_max on every axis");
    if (!seed.is_none()) cfg.subgoal_solver.annealing.seed = cfg.path_solver.annealing.seed = seed.cast<int>();
    if (ik_arg.is_none()) {
      cfg.subgoal_solver.reachability = cfg.path_solver.reachability = solve::Reachability::none;
    } else if (py::isinstance<py::str>(ik_arg)) {
      if (ik_arg.cast<std::string>() != "panda")
        throw py::value_error("ik: expected \"panda\", None or a callable ik(target_pose7, seed), got \"" +
                              ik_arg.cast<std::string>() + "\"");
      robot::ArmPlacement placement;
      if (!robot_base.is_none()) placement.base = as_pose_any(robot_base, "robot_base");
      ik = std::make_shared<robot::PandaIk>(std::make_shared<const robot::PandaModel>(placement), cfg.ik);
    } else if (PyCallable_Check(ik_arg.ptr())) {
      if (reset_joint_pos.is_none())
        throw py::value_error("ik: a callable IK needs reset_joint_pos (its arm's reset posture, rad)");
      ik = std::make_shared<CallableIk>(ik_arg, as_vector(reset_joint_pos, "reset_joint_pos"));
    } else {
      throw py::type_error("ik: expected \"panda\", None or a callable ik(target_pose7, seed)");
    }
  }

  // The ESDF of the reference's sdf_voxels: values on linspace(bounds_min, bounds_max, n) per axis, inside
  // positive, 0 outside the grid (RegularGridInterpolator(fill_value=0), reference-behaviour.md §2.1).
  std::optional<scene::Esdf> esdf(const py::handle& sdf) const {
    if (sdf.is_none()) return std::nullopt;
    const Array a = as_array(sdf, "sdf_voxels", {-1, -1, -1});
    scene::GridSpec spec;
    for (int d = 0; d < 3; ++d) {
      spec.shape[d] = int(a.shape(d));
      if (spec.shape[d] < 2) throw py::value_error("sdf_voxels: every axis needs at least 2 samples");
      spec.spacing[d] = (bounds_max[d] - bounds_min[d]) / (spec.shape[d] - 1);
    }
    spec.origin = bounds_min;
    spec.voxel_size = spec.spacing.x();
    return scene::Esdf(spec, std::vector<double>(a.data(), a.data() + a.size()), 0.0);
  }
};

// The reference's keypoints (K+1, 3) with the end-effector as row 0 and its mask (K+1 flags) → ours (K rows,
// K flags); held (K flags, default the mask's: a movable keypoint's object is grasped).
struct Keypoints {
  math::Points3 points;
  std::vector<bool> movable;
  std::vector<char> held;
  Keypoints(const py::handle& kp, const py::handle& mask, const py::object& held_arg) {
    const math::Points3 all = as_points(kp, "keypoints (K+1, 3), the end-effector as row 0");
    if (all.rows() < 2) throw py::value_error("keypoints: expected the end-effector row and at least one keypoint");
    points = all.bottomRows(all.rows() - 1);
    const auto m = mask.cast<std::vector<bool>>();
    if (m.size() != std::size_t(all.rows()))
      throw py::value_error("keypoint_movable_mask: expected " + std::to_string(all.rows()) +
                            " flags (one per row of keypoints), got " + std::to_string(m.size()));
    movable.assign(m.begin() + 1, m.end());
    if (held_arg.is_none()) {
      held.assign(movable.begin(), movable.end());
    } else {
      const auto h = held_arg.cast<std::vector<bool>>();
      if (h.size() != movable.size())
        throw py::value_error("held: expected " + std::to_string(movable.size()) + " flags, got " +
                              std::to_string(h.size()));
      held.assign(h.begin(), h.end());
    }
  }
  int k() const { return int(points.rows()); }
};

py::dict subgoal_cost(const solve::SubgoalCost& c) {
  py::dict d;
  for (const auto& [name, value] : c.named()) d[name] = value;
  d["total"] = c.total;
  d["ik_success"] = c.ik_success;
  return d;
}

py::dict path_cost(const solve::PathCost& c) {
  py::dict d;
  d["collision"] = c.collision;
  d["length"] = c.length;
  d["reachability"] = c.reachability;
  d["path_constraints"] = c.path_constraints;
  d["consistency"] = c.consistency;
  d["table_clearance"] = c.table_clearance;
  d["self_collision"] = c.self_collision;
  d["total"] = c.total;
  d["samples"] = c.samples;
  return d;
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

py::array_t<double> poses_array(const std::vector<math::Pose>& poses, std::size_t from) {
  py::array_t<double> out({py::ssize_t(poses.size() - from), py::ssize_t(7)});
  double* o = out.mutable_data();
  for (std::size_t i = from; i < poses.size(); ++i, o += 7) {
    const math::Pose7 v = poses[i].pose7();
    std::copy(v.data(), v.data() + 7, o);
  }
  return out;
}

// The fields a sub-goal and a path problem share, from the reference's arguments.
template <class Problem>
void fill_problem(Problem& p, const Setup& s, const Keypoints& kp, const std::optional<scene::Esdf>& esdf,
                  const py::handle& path_constraints, const py::handle& collision_points,
                  const py::handle& initial_joint_pos) {
  p.joints = as_vector(initial_joint_pos, "initial_joint_pos");
  p.keypoints = kp.points;
  p.movable = kp.movable;
  p.path_constraints = to_constraints(path_constraints, kp.held, kp.k(), "path_constraints");
  p.esdf = esdf ? &*esdf : nullptr;
  p.collision_points = as_points(collision_points, "collision_points");
  p.bounds_min = s.bounds_min;
  p.bounds_max = s.bounds_max;
  p.ik = s.ik.get();
}

// The diagnostics a sub-goal and a path result share; `success` is the reference's debug_dict name.
template <class Result>
py::dict result_dict(const Result& r, py::dict cost) {
  py::dict d;
  d["objective"] = r.cost.total;
  d["cost"] = std::move(cost);
  d["feasible"] = r.feasible;
  d["success"] = r.feasible;
  d["reason"] = r.reason;
  d["global"] = r.global;
  d["evaluations"] = r.evaluations;
  d["solve_ms"] = r.wall_ms;  // inside the C++ solver
  d["ik_ms"] = r.ik_ms;
  d["optimizer_message"] = r.optimizer_message;
  d["x"] = vector_array(r.x);
  return d;
}

class PySubgoalSolver {
 public:
  explicit PySubgoalSolver(Setup s) : s_(std::move(s)), solver_(s_.cfg.subgoal_solver) {}

  py::tuple solve(const py::handle& ee_pose, const py::handle& keypoints, const py::handle& mask,
                  const py::handle& goal_constraints, const py::handle& path_constraints, const py::handle& sdf,
                  const py::handle& collision_points, bool is_grasp_stage, const py::handle& initial_joint_pos,
                  bool from_scratch, const py::object& held) {
    const auto t0 = std::chrono::steady_clock::now();
    const Keypoints kp(keypoints, mask, held);
    const std::optional<scene::Esdf> esdf = s_.esdf(sdf);
    solve::SubgoalProblem p;
    p.ee_pose = as_pose_any(ee_pose, "ee_pose");
    p.grasp_stage = is_grasp_stage;
    p.subgoal_constraints = to_constraints(goal_constraints, kp.held, kp.k(), "goal_constraints");
    fill_problem(p, s_, kp, esdf, path_constraints, collision_points, initial_joint_pos);
    const solve::SubgoalResult r = solver_.solve(p, from_scratch);
    py::dict d = result_dict(r, subgoal_cost(r.cost));
    d["subgoal_violations"] = r.subgoal_violations;
    d["path_violations"] = r.path_violations;
    d["max_penetration"] = r.max_penetration;
    d["call_ms"] = ms_since(t0);  // the whole Python call: conversions + solve
    return py::make_tuple(pose7_array(r.pose), d);
  }
  void reset() { solver_.reset(); }

 private:
  Setup s_;
  solve::SubgoalSolver solver_;
};

class PyPathSolver {
 public:
  explicit PyPathSolver(Setup s) : s_(std::move(s)), solver_(s_.cfg.path_solver) {}

  py::tuple solve(const py::handle& start_pose, const py::handle& end_pose, const py::handle& keypoints,
                  const py::handle& mask, const py::handle& path_constraints, const py::handle& sdf,
                  const py::handle& collision_points, const py::handle& initial_joint_pos, bool from_scratch,
                  const py::object& held) {
    const auto t0 = std::chrono::steady_clock::now();
    const Keypoints kp(keypoints, mask, held);
    const std::optional<scene::Esdf> esdf = s_.esdf(sdf);
    solve::PathProblem p;
    p.start = as_pose_any(start_pose, "start_pose");
    p.goal = as_pose_any(end_pose, "end_pose");
    fill_problem(p, s_, kp, esdf, path_constraints, collision_points, initial_joint_pos);
    p.dense_pos_step = s_.cfg.main.interpolate_pos_step_size;
    p.dense_rot_step = s_.cfg.main.interpolate_rot_step_size;
    const solve::PathResult r = solver_.solve(p, from_scratch);
    py::dict d = result_dict(r, path_cost(r.cost));
    d["max_violations"] = r.max_violations;
    d["ik_success"] = r.ik_success;
    d["path"] = poses_array(r.path, 0);  // the executed path (splines through the control poses), start to goal
    d["call_ms"] = ms_since(t0);
    // The reference returns the intermediate control poses followed by the goal (N − 1 rows).
    return py::make_tuple(poses_array(r.control, 1), d);
  }
  void reset() { solver_.reset(); }

 private:
  Setup s_;
  solve::PathSolver solver_;
};

const char* const setup_doc =
    "bounds_min, bounds_max: the workspace (m, world; the reference's config bounds). config_file: YAML over the "
    "defaults (sections subgoal_solver, path_solver, ik). ik: \"panda\" (our Panda IK, base at robot_base: 4x4 "
    "or pose7, default identity), None (no reachability/reset terms), or a callable ik(target_pose7, seed) -> "
    "(success, num_descents, joint_positions) for another robot (needs reset_joint_pos; one Python call per "
    "reachability query). seed: the annealer's (default the config's, 0).";

}  // namespace

void bind_solve(py::module_& m) {
  auto setup_args = [](auto& cls) {
    using T = typename std::remove_reference_t<decltype(cls)>::type;
    cls.def(py::init([](const py::handle& lo, const py::handle& hi, const std::string& cfg, const py::object& ik,
                        const py::object& base, const py::object& reset,
                        const py::object& seed) { return T(Setup(lo, hi, cfg, ik, base, reset, seed)); }),
            py::arg("bounds_min"), py::arg("bounds_max"), py::kw_only(), py::arg("config_file") = "",
            py::arg("ik") = "panda", py::arg("robot_base") = py::none(), py::arg("reset_joint_pos") = py::none(),
            py::arg("seed") = py::none(), setup_doc)
        .def("reset", &T::reset, "Forget the warm start (the reference keeps it across stages; this is ours)");
  };
  py::class_<PySubgoalSolver> sub(m, "SubgoalSolver", "The sub-goal solver (reference subgoal_solver.py)");
  setup_args(sub);
  sub.def("solve", &PySubgoalSolver::solve, py::arg("ee_pose"), py::arg("keypoints"), py::arg("keypoint_movable_mask"),
          py::arg("goal_constraints"), py::arg("path_constraints"), py::arg("sdf_voxels"), py::arg("collision_points"),
          py::arg("is_grasp_stage"), py::arg("initial_joint_pos"), py::arg("from_scratch") = false, py::kw_only(),
          py::arg("held") = py::none(),
          "The reference's SubgoalSolver.solve: ee_pose pose7 (x y z qx qy qz qw), keypoints (K+1, 3) with the "
          "end-effector as row 0, keypoint_movable_mask (K+1,), constraints as lists of rekep.Constraint (or "
          "callables f(end_effector, keypoints)), sdf_voxels (nx, ny, nz) on linspace(bounds_min, bounds_max, n) "
          "(inside positive) or None, collision_points (N, 3), initial_joint_pos (rad). held: K flags read by "
          "get_grasping_cost_by_keypoint_idx (default: the movable mask's). Returns (pose7, debug dict)");
  py::class_<PyPathSolver> path(m, "PathSolver", "The path solver (reference path_solver.py)");
  setup_args(path);
  path.def("solve", &PyPathSolver::solve, py::arg("start_pose"), py::arg("end_pose"), py::arg("keypoints"),
           py::arg("keypoint_movable_mask"), py::arg("path_constraints"), py::arg("sdf_voxels"),
           py::arg("collision_points"), py::arg("initial_joint_pos"), py::arg("from_scratch") = false, py::kw_only(),
           py::arg("held") = py::none(),
           "The reference's PathSolver.solve (arguments as SubgoalSolver.solve). Returns ((N-1, 7) pose7 rows: "
           "the intermediate control poses then the goal, debug dict with 'path': the dense executed path)");
}

}  // namespace rekep::py
