// rekep.Env and rekep.run_trial: a task's MuJoCo world (the runner's make_world) and one closed-loop run.
#include <cmath>
#include <opencv2/core.hpp>

#include "common.hpp"
#include "config/yaml_io.hpp"
#include "robot/mjcf.hpp"
#include "runner/data_path.hpp"
#include "runner/trial.hpp"
#include "sim/task.hpp"

namespace rekep::py {

namespace {

template <class T>
py::array_t<T> mat_array(const cv::Mat& m, int channels) {
  if (m.empty()) return py::array_t<T>();
  std::vector<py::ssize_t> shape{m.rows, m.cols};
  if (channels > 1) shape.push_back(channels);
  py::array_t<T> out(shape);
  const cv::Mat c = m.isContinuous() ? m : m.clone();
  std::memcpy(out.mutable_data(), c.data, c.total() * c.elemSize());
  return out;
}

py::object json_object(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

agent::Gripper gripper_arg(const std::string& g) {
  if (g == "keep") return agent::Gripper::keep;
  if (g == "open") return agent::Gripper::open;
  if (g == "close") return agent::Gripper::close;
  throw py::value_error("gripper: expected \"keep\", \"open\" or \"close\", got \"" + g + "\"");
}

class PyEnv {
 public:
  PyEnv(const std::string& task, const std::string& config_file)
      : task_(sim::load_task(runner::resolve_task_dir(task))), cfg_(runner::task_config(task_, config_file)),
        world_(runner::make_world(task_, cfg_)) {}

  sim::MujocoEnv& env() { return *world_.env; }

  void reset(const py::object& seed) {
    env().reset(seed.is_none() ? std::nullopt : std::optional<std::uint64_t>(seed.cast<std::uint64_t>()));
  }

  py::dict observe() {
    const agent::Observation o = env().observe();
    py::dict d;
    d["time"] = o.time;
    py::list arms;
    for (const agent::ArmState& a : o.arms) {
      py::dict ad;
      ad["ee_pose"] = pose7_array(a.ee_pose);
      ad["joints"] = vector_array(a.joints);
      ad["gripper_opening"] = a.gripper_opening;
      ad["held_object"] = a.held_object;
      arms.append(ad);
    }
    d["arms"] = arms;
    d["keypoints"] = points_array(o.keypoints);
    d["keypoint_valid"] = o.keypoint_valid;
    d["keypoint_object"] = o.keypoint_object;
    py::list cps;
    for (const math::Points3& c : o.collision_points) cps.append(points_array(c));
    d["collision_points"] = cps;
    return d;
  }

  // One action: a pose7 target per arm (a single pose7 for one arm), the gripper command for all arms.
  py::dict step(const py::handle& targets, const std::string& gripper, bool precise) {
    agent::Action a;
    const Array t = Array::ensure(targets);
    if (t && t.ndim() == 1) {
      a.targets.push_back(as_pose7(targets, "targets"));
    } else {
      const Array rows = as_array(targets, "targets (one pose7 row per arm)", {env().num_arms(), 7});
      for (py::ssize_t i = 0; i < rows.shape(0); ++i)
        a.targets.push_back(math::Pose::from_pose7(Eigen::Map<const math::Pose7>(rows.data() + 7 * i)));
    }
    if (int(a.targets.size()) != env().num_arms())
      throw py::value_error("targets: expected " + std::to_string(env().num_arms()) + " pose7 rows (one per arm)");
    a.gripper = gripper_arg(gripper);
    a.precise = precise;
    const agent::ActionReport r = env().execute(a);
    py::dict d;
    d["reached"] = r.reached;
    d["position_error"] = r.position_error;
    d["orientation_error"] = r.orientation_error;
    d["clipped"] = r.clipped;
    d["reconfigurations"] = r.reconfigurations;
    d["message"] = r.message;
    return d;
  }

  py::list capture(const std::vector<std::string>& cameras) {
    py::list out;
    for (const perception::CameraFrame& f : env().capture(cameras)) {
      py::dict d;
      d["camera"] = f.camera;
      d["time"] = f.time;
      d["rgb"] = mat_array<std::uint8_t>(f.rgb, 3);
      d["depth"] = mat_array<float>(f.depth, 1);
      d["segmentation"] = mat_array<std::int32_t>(f.segmentation, 1);
      d["fx"] = f.intrinsics.fx;
      d["fy"] = f.intrinsics.fy;
      d["cx"] = f.intrinsics.cx;
      d["cy"] = f.intrinsics.cy;
      const Eigen::Matrix4d T = f.world_from_camera.matrix();
      py::array_t<double> wc({4, 4});
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) wc.mutable_at(r, c) = T(r, c);
      d["world_from_camera"] = wc;
      out.append(d);
    }
    return out;
  }

  py::dict check_success() {
    const sim::SuccessReport s = env().check_success();
    py::dict d;
    d["success"] = s.success;
    d["message"] = s.message;
    py::list conditions;  // each condition of the task's criterion with its measured values (m, deg, N, fractions)
    for (const sim::ConditionReport& c : s.conditions) {
      py::dict cd, measured;
      cd["name"] = c.name;
      cd["kind"] = c.kind;
      cd["passed"] = c.passed;
      for (const auto& [key, value] : c.measured) measured[py::str(key)] = value;
      cd["measured"] = measured;
      py::dict limits;  // {key: {"min": .., "max": ..}}, an unbounded side left out (as summary.json)
      for (const sim::Limit& l : c.limits) {
        py::dict bound;
        if (std::isfinite(l.min)) bound["min"] = l.min;
        if (std::isfinite(l.max)) bound["max"] = l.max;
        if (!bound.empty()) limits[py::str(l.key)] = bound;
      }
      cd["limits"] = limits;
      cd["message"] = c.message;
      conditions.append(cd);
    }
    d["conditions"] = conditions;
    return d;
  }

  const sim::Task& task() const { return task_; }

 private:
  sim::Task task_;
  Config cfg_;
  runner::World world_;
};

}  // namespace

void bind_sim(py::module_& m) {
  py::register_exception<config::ConfigError>(m, "ConfigError", PyExc_ValueError);
  py::register_exception<sim::TaskError>(m, "TaskError", PyExc_ValueError);
  py::register_exception<robot::ModelError>(m, "ModelError", PyExc_RuntimeError);

  py::class_<PyEnv>(m, "Env", "A task's MuJoCo world with its Panda arm(s) (what `rekep run` simulates)")
      .def(py::init<const std::string&, const std::string&>(), py::arg("task") = "pen", py::arg("config_file") = "",
           "task: a name under tasks/ of a data root, or a folder holding task.yaml; config_file: YAML over the "
           "defaults and the task's config section")
      .def("reset", &PyEnv::reset, py::arg("seed") = py::none(),
           "Back to the scene's poses (no seed) or poses drawn from the task's ranges (seeded, reproducible)")
      .def("observe", &PyEnv::observe, "time, arms (ee_pose pose7, joints, gripper_opening, held_object), keypoints, …")
      .def("step", &PyEnv::step, py::arg("targets"), py::arg("gripper") = "keep", py::arg("precise") = false,
           "Move to end-effector target(s) (pose7, world; one row per arm); gripper: keep/open/close")
      .def(
          "open_gripper", [](PyEnv& e, int arm) { e.env().open_gripper(arm); }, py::arg("arm") = 0)
      .def(
          "close_gripper", [](PyEnv& e, int arm) { e.env().close_gripper(arm); }, py::arg("arm") = 0)
      .def(
          "sleep", [](PyEnv& e, double s) { e.env().sleep(s); }, py::arg("seconds"))
      .def("capture", &PyEnv::capture, py::arg("cameras") = std::vector<std::string>{},
           "Frames (rgb (H, W, 3) uint8, depth (H, W) float32 m, segmentation (H, W) int32, intrinsics, "
           "world_from_camera) of the named cameras, all if empty")
      .def(
          "register_keypoints",
          [](PyEnv& e, const py::handle& kp) {
            return points_array(e.env().register_keypoints(as_points(kp, "keypoints")));
          },
          py::arg("keypoints"), "Attach keypoints (K, 3, world) to the objects they lie on; returns them snapped")
      .def(
          "annotated_keypoints", [](PyEnv& e) { return points_array(e.env().annotated_keypoints()); },
          "The task's annotated keypoints in world now (K, 3)")
      .def("check_success", &PyEnv::check_success, "The task's success criterion now")
      .def(
          "set_stage", [](PyEnv& e, int s) { e.env().set_stage(s); }, py::arg("stage"),
          "The 1-based stage the caller is in (arms the task's disturbances)")
      .def(
          "object_pose",
          [](PyEnv& e, const std::string& name) { return pose7_array(e.env().object_pose(e.env().object_id(name))); },
          py::arg("name"))
      .def(
          "set_object_pose",
          [](PyEnv& e, const std::string& name, const py::handle& p) {
            e.env().set_object_pose(e.env().object_id(name), as_pose7(p, "pose"));
          },
          py::arg("name"), py::arg("pose"))
      .def_property_readonly("num_arms", [](PyEnv& e) { return e.env().num_arms(); })
      .def_property_readonly(
          "time", [](PyEnv& e) { return e.env().time(); }, "s, simulated since reset")
      .def_property_readonly("physics_steps", [](PyEnv& e) { return e.env().physics_steps(); })
      .def_property_readonly(
          "workspace",
          [](PyEnv& e) {
            const agent::Workspace w = e.env().workspace();
            return py::make_tuple(vector_array(w.min), vector_array(w.max));
          },
          "(bounds_min, bounds_max), m")
      .def_property_readonly("task_dir", [](const PyEnv& e) { return e.task().dir.string(); });

  m.def(
      "_run_trial",
      [](const std::string& task, const std::string& program, const std::string& config_file, const py::object& seed,
         const std::string& out, bool video, bool disturb, int disturb_stage, bool quiet) {
        runner::TrialRequest r;
        r.task = task;
        r.program = program;
        r.config_file = config_file;
        if (!seed.is_none()) r.seed = seed.cast<std::uint64_t>();
        r.out = out;
        r.video = video;
        r.disturb = disturb;
        r.disturb_stage = disturb_stage;
        r.quiet = quiet;
        return json_object(runner::run_trial(r).to_json());
      },
      py::arg("task"), py::arg("program"), py::arg("config_file"), py::arg("seed"), py::arg("out"), py::arg("video"),
      py::arg("disturb"), py::arg("disturb_stage"), py::arg("quiet"));
}

}  // namespace rekep::py
