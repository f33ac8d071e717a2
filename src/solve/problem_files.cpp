#include "solve/problem_files.hpp"

#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "solve/lang_constraint.hpp"

namespace rekep::solve {

namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw std::runtime_error(where + ": " + what);
}

const json& field(const json& obj, const std::string& key, const std::string& where) {
  if (!obj.is_object() || !obj.contains(key)) fail(where, "missing key \"" + key + "\"");
  return obj.at(key);
}

std::vector<double> numbers(const json& v, std::size_t n, const std::string& where) {
  if (!v.is_array() || v.size() != n)
    fail(where, "expected an array of " + std::to_string(n) + " numbers, got " +
                    (v.is_array() ? std::to_string(v.size()) + " entries" : std::string(v.type_name())));
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!v[i].is_number()) fail(where + "[" + std::to_string(i) + "]", "expected a number");
    out[i] = v[i].get<double>();
  }
  return out;
}

math::Points3 rows3(const json& v, const std::string& where) {
  if (!v.is_array()) fail(where, "expected an array of [x, y, z] rows");
  math::Points3 out(Eigen::Index(v.size()), 3);
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::vector<double> r = numbers(v[i], 3, where + "[" + std::to_string(i) + "]");
    out.row(Eigen::Index(i)) << r[0], r[1], r[2];
  }
  return out;
}

// Raw little-endian float64, optionally gzip-compressed (zlib's gzread reads both).
std::vector<double> read_f64(const std::filesystem::path& dir, const std::string& name, long expected,
                             const std::string& where) {
  std::filesystem::path file = dir / name;
  if (!std::filesystem::exists(file)) file = dir / (name + ".gz");
  if (!std::filesystem::exists(file)) fail(where, "SDF file " + (dir / name).string() + " (or .gz) not found");
  gzFile gz = gzopen(file.string().c_str(), "rb");
  if (!gz) fail(file.string(), "cannot open");
  std::vector<double> out(std::size_t(expected) + 1);
  const std::size_t bytes = out.size() * sizeof(double);
  std::size_t got = 0;
  while (got < bytes) {
    const int n =
        gzread(gz, reinterpret_cast<char*>(out.data()) + got, unsigned(std::min<std::size_t>(bytes - got, 1 << 30)));
    if (n <= 0) break;
    got += std::size_t(n);
  }
  gzclose(gz);
  if (got != std::size_t(expected) * sizeof(double))
    fail(file.string(), "expected " + std::to_string(expected) + " float64 values (" + std::to_string(expected * 8) +
                            " bytes) for the case's sdf_shape, got " + std::to_string(got) + " bytes");
  out.resize(std::size_t(expected));
  return out;
}

}  // namespace

ProblemSet load_problems(const std::string& dir_name) {
  const std::filesystem::path dir(dir_name);
  const std::filesystem::path index = dir / "problems.json";
  std::ifstream in(index);
  if (!in) fail(index.string(), "cannot open (is --problems the folder holding problems.json?)");
  json root;
  try {
    root = json::parse(in);
  } catch (const json::exception& e) {
    fail(index.string(), std::string("not valid JSON: ") + e.what());
  }
  const std::string w = index.string();
  ProblemSet set;
  const std::vector<double> lo = numbers(field(root, "bounds_min", w), 3, w + ": bounds_min");
  const std::vector<double> hi = numbers(field(root, "bounds_max", w), 3, w + ": bounds_max");
  set.bounds_min = Eigen::Vector3d(lo[0], lo[1], lo[2]);
  set.bounds_max = Eigen::Vector3d(hi[0], hi[1], hi[2]);
  if (root.contains("robot") && root["robot"].contains("base_pose")) {
    const json& b = root["robot"]["base_pose"];
    math::Mat4 T;
    for (int r = 0; r < 4; ++r) {
      const std::vector<double> row = numbers(b.is_array() && b.size() == 4 ? b[std::size_t(r)] : json(), 4,
                                              w + ": robot.base_pose[" + std::to_string(r) + "]");
      for (int c = 0; c < 4; ++c) T(r, c) = row[std::size_t(c)];
    }
    set.robot_base = math::Pose::from_matrix(T);
  }
  const json& objects = root.contains("keypoint_objects") ? root["keypoint_objects"] : json::object();
  const double outside = root.contains("sdf_grid") && root["sdf_grid"].contains("outside_value")
                             ? root["sdf_grid"]["outside_value"].get<double>()
                             : 0.0;
  for (const auto& [name, c] : field(root, "cases", w).items()) {
    const std::string cw = w + ": cases." + name;
    ProblemCase pc;
    pc.name = name;
    pc.stage = field(c, "stage", cw).get<int>();
    pc.program_stage = c.contains("program_stage") ? c["program_stage"].get<int>() : pc.stage;
    const std::vector<double> ee = numbers(field(c, "ee_pose", cw), 7, cw + ".ee_pose");
    math::Pose7 p7;
    for (int i = 0; i < 7; ++i) p7[i] = ee[std::size_t(i)];
    pc.ee_pose = math::Pose::from_pose7(p7);
    const json& jq = field(c, "initial_joint_pos", cw);
    const std::vector<double> q = numbers(jq, jq.is_array() ? jq.size() : 0, cw + ".initial_joint_pos");
    pc.joints = Eigen::Map<const Eigen::VectorXd>(q.data(), Eigen::Index(q.size()));
    const math::Points3 kp = rows3(field(c, "keypoints_with_ee_row0", cw), cw + ".keypoints_with_ee_row0");
    if (kp.rows() < 2) fail(cw + ".keypoints_with_ee_row0", "expected the end-effector row and at least one keypoint");
    pc.keypoints = kp.bottomRows(kp.rows() - 1);
    const json& mask = field(c, "keypoint_movable_mask", cw);
    if (!mask.is_array() || Eigen::Index(mask.size()) != kp.rows())
      fail(cw + ".keypoint_movable_mask",
           "expected " + std::to_string(kp.rows()) + " booleans (one per row of keypoints_with_ee_row0)");
    for (std::size_t i = 1; i < mask.size(); ++i) pc.movable.push_back(mask[i].get<bool>());
    pc.grasp_stage = field(c, "is_grasp_stage", cw).get<bool>();
    pc.collision_points = c.contains("collision_points_fps60")
                              ? rows3(c["collision_points_fps60"], cw + ".collision_points_fps60")
                              : rows3(field(c, "collision_points", cw), cw + ".collision_points");
    if (c.contains("grasped_objects"))
      for (const auto& o : c["grasped_objects"]) pc.grasped_objects.push_back(o.get<std::string>());
    pc.held.assign(std::size_t(pc.keypoints.rows()), 0);
    for (Eigen::Index i = 0; i < pc.keypoints.rows(); ++i) {
      const std::string key = std::to_string(i);
      if (!objects.contains(key)) continue;
      for (const std::string& o : pc.grasped_objects)
        if (objects[key].get<std::string>() == o) pc.held[std::size_t(i)] = 1;
    }
    const std::vector<double> shape_d = numbers(field(c, "sdf_shape", cw), 3, cw + ".sdf_shape");
    scene::GridSpec spec;
    for (int a = 0; a < 3; ++a) {
      spec.shape[a] = int(shape_d[std::size_t(a)]);
      if (spec.shape[a] < 2) fail(cw + ".sdf_shape", "every axis needs at least 2 samples");
      // The reference's interpolator axes: linspace(bounds_min, bounds_max, n).
      spec.spacing[a] = (set.bounds_max[a] - set.bounds_min[a]) / (spec.shape[a] - 1);
    }
    spec.origin = set.bounds_min;
    spec.voxel_size = spec.spacing.x();
    const std::string sdf_file = field(c, "sdf_file", cw).get<std::string>();
    pc.esdf = scene::Esdf(spec, read_f64(dir, sdf_file, spec.size(), cw + ".sdf_file"), outside);
    set.cases.push_back(std::move(pc));
  }
  if (set.cases.empty()) fail(w, "no cases");
  return set;
}

namespace {
int program_stage_index(const ProblemCase& c, const lang::Program& program) {
  const int s = c.program_stage - 1;
  if (s < 0 || s >= program.num_stages)
    throw std::runtime_error("case " + c.name + ": program_stage " + std::to_string(c.program_stage) +
                             " is not a stage of the program (it has " + std::to_string(program.num_stages) + ")");
  return s;
}
}  // namespace

SubgoalProblem subgoal_problem(const ProblemSet& set, const ProblemCase& c, const lang::Program& program,
                               const robot::InverseKinematics* ik) {
  const int s = program_stage_index(c, program);
  SubgoalProblem p;
  p.ee_pose = c.ee_pose;
  p.joints = c.joints;
  p.keypoints = c.keypoints;
  p.movable = c.movable;
  p.grasp_stage = c.grasp_stage;
  p.subgoal_constraints = stage_constraints(program, s, false, c.held);
  p.path_constraints = stage_constraints(program, s, true, c.held);
  p.esdf = &c.esdf;
  p.collision_points = c.collision_points;
  p.bounds_min = set.bounds_min;
  p.bounds_max = set.bounds_max;
  p.ik = ik;
  return p;
}

PathProblem path_problem(const ProblemSet& set, const ProblemCase& c, const lang::Program& program,
                         const robot::InverseKinematics* ik, const math::Pose& goal) {
  return path_problem_to(subgoal_problem(set, c, program, ik), goal);
}

}  // namespace rekep::solve
