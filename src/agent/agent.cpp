#include "agent/agent.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <sstream>
#include <stdexcept>

#include "math/statistics.hpp"
#include "solve/lang_constraint.hpp"
#include "solve/path.hpp"
#include "solve/subgoal.hpp"

namespace rekep::agent {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

nlohmann::json pose_json(const math::Pose& p) {
  const math::Pose7 v = p.pose7();
  return std::vector<double>(v.data(), v.data() + 7);
}

nlohmann::json points_json(const math::Points3& p) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < p.rows(); ++i) rows.push_back({p(i, 0), p(i, 1), p(i, 2)});
  return rows;
}

}  // namespace

double free_descent(const scene::Esdf& esdf, const math::Points3& points, double max_descent, double clearance,
                    double step) {
  if (!(step > 0)) throw std::invalid_argument("free_descent: step must be > 0");
  const scene::GridSpec& g = esdf.spec();
  const math::Vec3 lo = g.origin, hi = g.origin + (g.shape.cast<double>() - math::Vec3::Ones()).cwiseProduct(g.spacing);
  const auto clear_at = [&](double dz) {
    for (Eigen::Index i = 0; i < points.rows(); ++i) {
      const math::Vec3 q = points.row(i).transpose() - dz * math::Vec3::UnitZ();
      if (!(q.z() >= lo.z())) return false;  // below the grid's floor (the workspace's, above the table)
      if (q.x() < lo.x() || q.x() > hi.x() || q.y() < lo.y() || q.y() > hi.y() || q.z() > hi.z()) continue;
      if (!(esdf.value(q) <= -clearance)) return false;
    }
    return true;
  };
  double free = 0;
  for (double dz = step; dz <= max_descent + 1e-12; dz += step) {
    if (!clear_at(dz)) break;
    free = dz;
  }
  return free;
}

struct Agent::Impl {
  Environment& env;
  const lang::Program& program;
  std::vector<std::shared_ptr<const robot::InverseKinematics>> ik;
  Config cfg;
  const AgentConfig& main;

  std::vector<solve::SubgoalSolver> subgoal_solvers;  // one per arm (warm starts are per arm)
  solve::BimanualSubgoalSolver bimanual_solver;       // two arms: both sub-goals in one solve (A.8)
  std::vector<solve::PathSolver> path_solvers;
  std::vector<char> held;  // per keypoint: its object is grasped (what get_grasping_cost_by_keypoint_idx reads)
  struct Grasped {
    int object = -1;      // held object id, -1 = none
    math::Mat3 rotation;  // end-effector orientation (world) when the arm was first seen holding it
  };
  std::vector<Grasped> grasped;  // per arm (solve::SubgoalProblem::grasp_rotation)
  lang::Workspace ws;

  int stage = 1;  // 1-based
  bool first_iter = true;
  int rechecks = 0;  // re-plans this stage took from the sub-goal re-check
  std::deque<Action> queue;
  std::vector<math::Pose> last_subgoal;  // per arm, for stage_advance = near_subgoal
  Summary summary;
  std::vector<double> planning_ms;
  // world_fault's state: the ESDF last checked for non-finite cells, and the robot's motion over iterations.
  std::shared_ptr<const scene::Esdf> checked_esdf;
  std::string esdf_fault;
  std::vector<math::Vec3> last_ee;
  int stalled = 0;
  std::string last_miss;  // message of the last action that missed its target
  // The last (precise) action of the latest path re-configured the arm and missed its target: the branch change
  // ran out of time short of the sub-goal, and the stage re-checks before it ends (AgentConfig). Not any miss: a
  // grasp pose a few mm out of reach misses the same way after every re-plan (recycle_can seeds 24 and 30).
  bool final_missed = false;
  Agent* owner = nullptr;

  Impl(Environment& e, const lang::Program& p, std::vector<std::shared_ptr<const robot::InverseKinematics>> k,
       const Config& c)
      : env(e), program(p), ik(std::move(k)), cfg(c), main(cfg.main), bimanual_solver(cfg.subgoal_solver) {
    if (program.num_arms != env.num_arms())
      throw std::invalid_argument("program is for " + std::to_string(program.num_arms) +
                                  " arm(s), the environment has " + std::to_string(env.num_arms()));
    if (static_cast<int>(ik.size()) != env.num_arms())
      throw std::invalid_argument("one IK solver per arm expected: " + std::to_string(ik.size()) + " for " +
                                  std::to_string(env.num_arms()) + " arm(s)");
    for (int a = 0; a < env.num_arms(); ++a) {
      subgoal_solvers.emplace_back(cfg.subgoal_solver);
      path_solvers.emplace_back(cfg.path_solver);
    }
    if (!(main.release_descent >= 0) || !(main.release_clearance > 0))
      throw std::invalid_argument("main.release_descent must be >= 0 m and main.release_clearance > 0 m (got " +
                                  std::to_string(main.release_descent) + ", " + std::to_string(main.release_clearance) +
                                  ")");
    ws.reserve(program.workspace_size());
    held.assign(program.num_keypoints, 0);
    grasped.resize(env.num_arms());
    last_subgoal.resize(env.num_arms());
  }

  const lang::ArmStage& arm_stage(int arm) const { return program.at(stage - 1, arm); }
  bool grasp_stage(int arm) const { return arm_stage(arm).grasp_keypoint >= 0; }
  // A grasp stage this arm still has to grasp in: not when it entered the stage already holding the object of its
  // grasp keypoint (a backtrack because the other arm lost its object), which it keeps: no opening, no standoff,
  // no approach and closing at the stage's end.
  bool grasping(int arm) const { return grasp_stage(arm) && !keeps_grasp[arm]; }
  std::vector<char> keeps_grasp;  // per arm, set when a stage is entered
  bool release_stage(int arm) const { return arm_stage(arm).release_keypoint >= 0; }

  void progress(const std::string& s) const {
    if (owner->on_progress) owner->on_progress(s);
  }

  void enter_stage(int s) {
    stage = s;
    summary.stages_visited.push_back(s);
    const Observation obs = env.observe();
    keeps_grasp.assign(env.num_arms(), 0);
    for (int a = 0; a < env.num_arms(); ++a) {
      const int g = arm_stage(a).grasp_keypoint;
      const int target = g >= 0 && g < static_cast<int>(obs.keypoint_object.size()) ? obs.keypoint_object[g] : -1;
      keeps_grasp[a] = target >= 0 && obs.arms[a].held_object == target;
      if (grasping(a)) env.open_gripper(a);
      // The reference keeps its warm start across stages (its quirk 3); a stage change resets it here.
      subgoal_solvers[a].reset();
      path_solvers[a].reset();
      bimanual_solver.reset();
    }
    queue.clear();
    first_iter = true;
    rechecks = 0;
    if (owner->on_stage) owner->on_stage(s);
    progress("stage " + std::to_string(s) + "/" + std::to_string(program.num_stages));
  }

  void update_grasp_state(const Observation& obs) {
    for (int i = 0; i < program.num_keypoints; ++i) {
      const int obj = i < static_cast<int>(obs.keypoint_object.size()) ? obs.keypoint_object[i] : -1;
      held[i] = obj >= 0 && env.is_grasping(obj) ? 1 : 0;
    }
    for (int a = 0; a < env.num_arms(); ++a) {  // the hand's orientation when it took what it holds now
      const int h = obs.arms[a].held_object;
      if (h >= 0 && h != grasped[a].object) grasped[a].rotation = obs.arms[a].ee_pose.rotation();
      grasped[a].object = h;
    }
  }

  // A constraint's value on the observed keypoints with the end-effector at `ee` (NaN kept).
  double value_of(const lang::Constraint& c, const math::Vec3& ee, const Observation& obs) {
    return c.tape.value(ee.data(), obs.keypoints.data(), held, ws);
  }

  // Where arm a's end-effector stands for the stage's sub-goal constraints on `obs`: where its sub-goal puts it
  // (grasp stages: half the grasp depth ahead of the pre-grasp standoff the path ends at).
  math::Vec3 subgoal_ee(int a, const Observation& obs) const {
    math::Vec3 ee = obs.arms[a].ee_pose.position;
    if (grasping(a)) ee += 0.5 * main.grasp_depth * (obs.arms[a].ee_pose.orientation * math::Vec3::UnitX());
    return ee;
  }

  // Largest value of the stage's path constraints (all arms) on the observed keypoints; -inf if there are none.
  double worst_path_violation(int s, const Observation& obs) {
    double worst = -INFINITY;
    for (int a = 0; a < program.num_arms; ++a)
      for (const lang::Constraint& c : program.at(s - 1, a).path) {
        const double v = value_of(c, obs.arms[a].ee_pose.position, obs);
        worst = std::isnan(v) ? INFINITY : std::max(worst, v);
      }
    return worst;
  }

  // The current stage's constraints on `obs` by name, for the log (docs/run-log.md): {"subgoal": {name: value},
  // "path": {name: value}}, sub-goal ones at subgoal_ee, path ones at the observed end-effector. Reads only.
  nlohmann::json constraint_values(const Observation& obs) {
    nlohmann::json subgoal = nlohmann::json::object(), path = nlohmann::json::object();
    for (int a = 0; a < program.num_arms; ++a) {
      for (const lang::Constraint& c : arm_stage(a).subgoal) subgoal[c.name] = value_of(c, subgoal_ee(a, obs), obs);
      for (const lang::Constraint& c : arm_stage(a).path) path[c.name] = value_of(c, obs.arms[a].ee_pose.position, obs);
    }
    return {{"subgoal", std::move(subgoal)}, {"path", std::move(path)}};
  }

  // Backtracking (reference §1.3 step 2): to the latest earlier stage whose path constraints hold.
  bool maybe_backtrack(const Observation& obs, nlohmann::json& rec) {
    if (stage <= 1) return false;
    const double worst = worst_path_violation(stage, obs);
    if (!(worst > main.constraint_tolerance)) return false;
    int target = stage - 1;
    while (target > 1 && worst_path_violation(target, obs) > main.constraint_tolerance) --target;
    rec["event"] = "backtrack";
    rec["violation"] = worst;
    rec["to_stage"] = target;
    progress("backtrack: stage " + std::to_string(stage) + " path constraint at " + std::to_string(worst) +
             " -> stage " + std::to_string(target));
    ++summary.backtracks;
    enter_stage(target);
    return true;
  }

  std::vector<bool> movable_for(int arm, const Observation& obs) const {
    std::vector<bool> m(program.num_keypoints, false);
    const int holding = obs.arms[arm].held_object;
    for (int i = 0; i < program.num_keypoints; ++i)
      m[i] = holding >= 0 && i < static_cast<int>(obs.keypoint_object.size()) && obs.keypoint_object[i] == holding;
    return m;
  }

  // The principal axis of the object this arm is about to grasp, from the keypoints of its rigid group (PCA of
  // their positions; world, unit); zero when the group has one keypoint or they spread under 2 cm. It stands
  // in for a grasp detector's yaw (solve::SubgoalProblem::grasp_axis).
  math::Vec3 grasp_axis(int arm, const Observation& obs) const {
    const int g = arm_stage(arm).grasp_keypoint;
    if (g < 0 || g >= static_cast<int>(obs.keypoint_object.size()) || obs.keypoint_object[g] < 0)
      return math::Vec3::Zero();
    std::vector<math::Vec3> pts;
    for (int i = 0; i < program.num_keypoints; ++i)
      if (i < static_cast<int>(obs.keypoint_object.size()) && obs.keypoint_object[i] == obs.keypoint_object[g] &&
          (i >= static_cast<int>(obs.keypoint_valid.size()) || obs.keypoint_valid[i]))
        pts.push_back(obs.keypoints.row(i).transpose());
    if (pts.size() < 2) return math::Vec3::Zero();
    math::Vec3 mean = math::Vec3::Zero();
    for (const math::Vec3& p : pts) mean += p / double(pts.size());
    math::Mat3 cov = math::Mat3::Zero();
    for (const math::Vec3& p : pts) cov += (p - mean) * (p - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<math::Mat3> eig(cov / double(pts.size()));
    if (!(std::sqrt(std::max(0.0, eig.eigenvalues()[2])) >= 0.01)) return math::Vec3::Zero();  // σ ≥ 1 cm
    return eig.eigenvectors().col(2).normalized();
  }

  // The weighted terms of a sub-goal's cost, for the log (docs/run-log.md).
  static nlohmann::json subgoal_terms(const solve::SubgoalCost& c) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [name, value] : c.named()) j[name] = value;
    return j;
  }

  // Sub-goal and path for every arm; fills the action queue. Returns planning time (ms).
  double plan(const Observation& obs, nlohmann::json& rec) {
    const auto t0 = Clock::now();
    const int arms = env.num_arms();
    std::vector<std::vector<math::Pose>> paths(arms);
    std::vector<std::vector<std::vector<math::Pose>>> vias(arms);  // per arm, per sample of paths[a]
    nlohmann::json arm_recs = nlohmann::json::array();
    // Sub-goals (A.8): one pose per arm; two arms are solved together (self-collision couples them).
    std::vector<solve::SubgoalProblem> problems(arms);
    const Workspace w = env.workspace();
    for (int a = 0; a < arms; ++a) {
      const ArmState& st = obs.arms[a];
      solve::SubgoalProblem& sp = problems[a];
      sp.ee_pose = st.ee_pose;
      sp.joints = st.joints;
      sp.keypoints = obs.keypoints;
      sp.movable = movable_for(a, obs);
      sp.grasp_stage = grasping(a);
      if (sp.grasp_stage) sp.grasp_axis = grasp_axis(a, obs);
      if (grasped[a].object >= 0) sp.grasp_rotation = grasped[a].rotation;
      // Built anew each plan: the grasp state the tapes read is a snapshot of this observation.
      sp.subgoal_constraints = solve::stage_constraints(program, stage - 1, false, held, a);
      sp.path_constraints = solve::stage_constraints(program, stage - 1, true, held, a);
      sp.esdf = obs.esdf.get();
      sp.collision_points = obs.collision_points.at(a);
      sp.bounds_min = w.min;
      sp.bounds_max = w.max;
      sp.ik = ik[a].get();
    }
    std::vector<solve::SubgoalResult> subgoals(arms);
    std::vector<double> subgoal_ms(arms, 0.0);
    nlohmann::json bimanual;
    if (arms == 2) {
      const auto ts = Clock::now();
      const solve::BimanualSubgoalResult r = bimanual_solver.solve(problems[0], problems[1], first_iter);
      subgoal_ms.assign(2, ms_since(ts));
      subgoals = {r.arms[0], r.arms[1]};
      for (int a = 0; a < 2; ++a) {
        subgoals[a].feasible = r.feasible;
        subgoals[a].reason = r.reason;
        subgoals[a].global = r.global;
        subgoals[a].evaluations = r.evaluations;
      }
      bimanual = {{"self_collision", r.self_collision}, {"min_distance", r.min_distance}};
    } else {
      for (int a = 0; a < arms; ++a) {
        const auto ts = Clock::now();
        subgoals[a] = subgoal_solvers[a].solve(problems[a], first_iter);
        subgoal_ms[a] = ms_since(ts);
      }
    }
    // Paths (A.9): one arm alone; two arms together, coupled by the self-collision term (solve::solve_paths_together).
    std::vector<solve::PathProblem> path_problems(arms);
    for (int a = 0; a < arms; ++a) {
      const solve::SubgoalProblem& sp = problems[a];
      math::Pose goal = subgoals[a].pose;
      if (sp.grasp_stage)  // pre-grasp standoff: back off half the grasp depth along the approach axis (−x)
        goal.position -= 0.5 * main.grasp_depth * (goal.orientation * Eigen::Vector3d::UnitX());
      last_subgoal[a] = goal;
      path_problems[a] = solve::path_problem_to(sp, goal);
      path_problems[a].dense_pos_step = main.interpolate_pos_step_size;
      path_problems[a].dense_rot_step = main.interpolate_rot_step_size;
    }
    std::vector<solve::PathResult> path_results(arms);
    std::vector<double> path_ms(arms, 0.0);
    if (arms == 2) {
      const solve::BimanualPathResult br = solve::solve_paths_together(
          {&path_solvers[0], &path_solvers[1]}, {path_problems[0], path_problems[1]}, first_iter);
      path_results = {br.arms[0], br.arms[1]};
      path_ms.assign(2, br.wall_ms);
      bimanual["path_min_distance"] = br.min_distance;
      bimanual["path_solves"] = br.solves;
    } else {
      for (int a = 0; a < arms; ++a) {
        const auto tp = Clock::now();
        path_results[a] = path_solvers[a].solve(path_problems[a], first_iter);
        path_ms[a] = ms_since(tp);
      }
    }
    for (int a = 0; a < arms; ++a) {
      const solve::SubgoalResult& sg = subgoals[a];
      const solve::PathResult& pr = path_results[a];
      // The executed path starts at the current pose: its first sample is not an action.
      if (pr.path.size() > 1) paths[a].assign(pr.path.begin() + 1, pr.path.end());
      if (pr.via.size() == pr.path.size() && pr.path.size() > 1) vias[a].assign(pr.via.begin() + 1, pr.via.end());

      arm_recs.push_back({{"subgoal", pose_json(last_subgoal[a])},
                          {"subgoal_feasible", sg.feasible},
                          {"subgoal_reason", sg.reason},
                          {"subgoal_cost", sg.cost.total},
                          {"subgoal_terms", subgoal_terms(sg.cost)},
                          {"subgoal_global", sg.global},
                          {"subgoal_evals", sg.evaluations},
                          {"subgoal_ms", subgoal_ms[a]},
                          {"subgoal_ik_ms", sg.ik_ms},
                          {"path_feasible", pr.feasible},
                          {"path_reason", pr.reason},
                          {"path_cost", pr.cost.total},
                          {"path_self_collision", pr.cost.self_collision},
                          {"path_penetration", pr.cost.penetration},
                          {"path_evals", pr.evaluations},
                          {"path_ms", path_ms[a]},
                          {"path_ik_ms", pr.ik_ms},
                          {"path_actions", paths[a].size()}});
    }
    // One action per dense sample; arms with shorter paths hold their last pose.
    queue.clear();
    std::size_t n = 0;
    for (const auto& p : paths) n = std::max(n, p.size());
    for (std::size_t i = 0; i < n; ++i) {
      Action act;
      for (int a = 0; a < arms; ++a)
        act.targets.push_back(paths[a].empty() ? obs.arms[a].ee_pose : paths[a][std::min(i, paths[a].size() - 1)]);
      bool any_via = false;
      for (int a = 0; a < arms; ++a) any_via = any_via || (i < vias[a].size() && !vias[a][i].empty());
      if (any_via)  // the motion to each target along the planned curve (PathSolverConfig::executed_path)
        for (int a = 0; a < arms; ++a) act.via.push_back(i < vias[a].size() ? vias[a][i] : std::vector<math::Pose>{});
      queue.push_back(std::move(act));
    }
    first_iter = false;
    rec["event"] = "plan";
    rec["arms"] = std::move(arm_recs);
    if (!bimanual.is_null()) rec["bimanual"] = std::move(bimanual);
    return ms_since(t0);
  }

  // Largest sub-goal constraint of the stage on `obs`, each arm's end-effector at subgoal_ee.
  double worst_subgoal_violation(const Observation& obs) {
    double worst = -INFINITY;
    for (int a = 0; a < program.num_arms; ++a)
      for (const lang::Constraint& c : arm_stage(a).subgoal) {
        const double v = value_of(c, subgoal_ee(a, obs), obs);
        worst = std::isnan(v) ? INFINITY : std::max(worst, v);
      }
    return worst;
  }

  // Before arm `a` releases what it holds: straight down by the free descent of its collision points (hand and
  // held object) over the ESDF, so the object is let go just above what it lands on (main.release_descent).
  void lower_before_release(int a, const Observation& obs, RunLog& log) {
    if (!(main.release_descent > 0) || !obs.esdf || obs.arms[a].held_object < 0) return;
    const double floor_gap = obs.arms[a].ee_pose.position.z() - env.workspace().min.z();  // m, the box's floor
    const double limit = std::clamp(floor_gap, 0.0, main.release_descent);
    const double dz = free_descent(*obs.esdf, obs.collision_points.at(a), limit, main.release_clearance, 0.005);
    nlohmann::json rec = {
        {"event", "release_descent"}, {"stage", stage}, {"arm", a}, {"time", obs.time}, {"descent", dz}};
    if (dz <= 0) {
      log.append(rec);
      return;
    }
    Action down;
    for (int b = 0; b < env.num_arms(); ++b) down.targets.push_back(obs.arms[b].ee_pose);
    down.targets[a].position.z() -= dz;
    down.precise = true;
    down.reconfigure = false;  // at the arm's reach a branch change would swing the held object out
    const ActionReport r = env.execute(down);
    rec["reached"] = r.reached;
    rec["position_error"] = r.position_error;
    rec["orientation_error"] = r.orientation_error;
    rec["message"] = r.message;
    rec["keypoints"] = points_json(env.observe().keypoints);  // where the held object is let go
    log.append(rec);
  }

  // The end of a stage (reference §1.3 step 5): grasp motion, release, then the next stage or the end.
  // Returns false (and ends nothing) when the sub-goal re-check finds the world moved: the loop re-plans.
  bool finish_stage(bool& done, RunLog& log) {
    Observation obs = env.observe();
    update_grasp_state(obs);
    const double worst = worst_subgoal_violation(obs);  // the re-check's, and the summary's when the stage ends
    if (main.subgoal_recheck_tolerance > 0 && rechecks < main.subgoal_recheck_max) {
      if (worst > main.subgoal_recheck_tolerance || final_missed) {
        ++rechecks;
        log.append({{"event", "recheck"},
                    {"stage", stage},
                    {"time", obs.time},
                    {"violation", worst},
                    {"missed", final_missed}});
        progress("stage " + std::to_string(stage) + ": " +
                 (final_missed ? "the path's last pose not reached after a re-configuration"
                               : "sub-goal constraint at " + std::to_string(worst) + " after the path") +
                 "; re-planning");
        final_missed = false;
        return false;
      }
    }
    nlohmann::json ees = nlohmann::json::array();
    for (const ArmState& a : obs.arms) ees.push_back(pose_json(a.ee_pose));
    log.append({{"event", "stage_end"},
                {"stage", stage},
                {"time", obs.time},
                {"ee", ees},
                {"keypoints", points_json(obs.keypoints)},
                {"constraints", constraint_values(obs)}});
    summary.subgoal_at_end[std::size_t(stage - 1)] = std::max(0.0, worst);
    for (int a = 0; a < env.num_arms(); ++a) {
      if (grasping(a)) {
        // Move in by the grasp depth along the approach axis (+x), then close (the reference's grasp action).
        Action in;
        for (int b = 0; b < env.num_arms(); ++b) {
          math::Pose t = obs.arms[b].ee_pose;
          if (b == a) t.position += main.grasp_depth * (t.orientation * Eigen::Vector3d::UnitX());
          in.targets.push_back(t);
        }
        in.precise = true;
        env.execute(in);
        env.close_gripper(a);
      }
      if (release_stage(a)) {
        lower_before_release(a, obs, log);
        env.open_gripper(a);
      }
    }
    if (stage == program.num_stages) {
      env.sleep(main.final_sleep);
      done = true;
      return true;
    }
    enter_stage(stage + 1);
    return true;
  }

  static std::string where(const math::Vec3& p) {
    std::ostringstream s;
    s << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
    return s.str();
  }

  // A fault of the world that no re-plan can mend, found in an observation: the reason the run ends, or empty.
  // (A robot team's environment that reports NaN must not have the loop plan on it, nor retry until a budget.)
  std::string world_fault(const Observation& obs, bool actions_missed) {
    for (int i = 0; i < program.num_keypoints; ++i)
      if (!obs.keypoints.row(i).allFinite() &&
          (i >= static_cast<int>(obs.keypoint_valid.size()) || obs.keypoint_valid[i]))
        return "keypoint " + std::to_string(i) + " is not finite in the observation at " + std::to_string(obs.time) +
               " s (an environment reports a position, or marks it lost in Observation::keypoint_valid)";
    for (std::size_t a = 0; a < obs.arms.size(); ++a)
      if (!obs.arms[a].ee_pose.position.allFinite() || !obs.arms[a].ee_pose.orientation.coeffs().allFinite() ||
          !obs.arms[a].joints.allFinite())
        return "arm " + std::to_string(a) + "'s state is not finite in the observation at " + std::to_string(obs.time) +
               " s";
    if (obs.esdf && obs.esdf != checked_esdf) {  // once a grid: the environment hands the same one until it rebuilds
      checked_esdf = obs.esdf;
      esdf_fault.clear();
      const std::vector<double>& v = obs.esdf->values();
      const auto non_finite = [](double x) { return !std::isfinite(x); };
      const auto first_bad = std::find_if(v.begin(), v.end(), non_finite);
      if (first_bad != v.end()) {
        const long bad = std::count_if(first_bad, v.end(), non_finite);
        const long first = first_bad - v.begin();
        const Eigen::Vector3i n = obs.esdf->spec().shape;
        const int i = static_cast<int>(first / (long(n.y()) * n.z())), j = static_cast<int>(first / n.z() % n.y()),
                  k = static_cast<int>(first % n.z());
        esdf_fault = "the collision ESDF has " + std::to_string(bad) + " non-finite cells of " +
                     std::to_string(v.size()) + " (the first at " + where(obs.esdf->spec().point(i, j, k)) + ")";
      }
    }
    if (!esdf_fault.empty()) return esdf_fault;
    const Workspace w = env.workspace();
    for (int a = 0; a < program.num_arms; ++a) {
      const int g = arm_stage(a).grasp_keypoint;
      if (g < 0) continue;
      const math::Vec3 p = obs.keypoints.row(g).transpose();
      const double out = (w.min - p).cwiseMax(p - w.max).cwiseMax(0.0).norm();
      if (out > main.grasp_reach_margin)
        return "stage " + std::to_string(stage) + ": grasp keypoint " + std::to_string(g) + " at " + where(p) +
               " lies " + std::to_string(out) +
               " m outside the workspace (main.bounds_min/max; its object fell off the table?)";
    }
    // A frozen or blocked robot: every action of the last iteration missed its target and no arm moved a millimetre.
    double moved = last_ee.empty() ? INFINITY : 0.0;
    for (std::size_t a = 0; a < last_ee.size() && a < obs.arms.size(); ++a)
      moved = std::max(moved, (obs.arms[a].ee_pose.position - last_ee[a]).norm());
    last_ee.clear();
    for (const ArmState& a : obs.arms) last_ee.push_back(a.ee_pose.position);
    stalled = actions_missed && moved < 1e-3 ? stalled + 1 : 0;
    if (stalled >= main.max_stalled_iterations)
      return "the robot did not move in " + std::to_string(stalled) +
             " iterations while every action missed its target (main.max_stalled_iterations; last: " + last_miss + ")";
    return "";
  }

  Summary run(RunLog& log) {
    const auto t_start = Clock::now();
    const double env_t0 = env.observe().time;
    summary = {};
    summary.subgoal_at_end.assign(std::size_t(program.num_stages), NAN);
    planning_ms.clear();
    enter_stage(1);
    bool done = false;
    bool actions_missed = false;  // every action of the last iteration missed its target
    int iter = 0;
    while (!done) {
      if (iter >= main.max_iterations) {
        summary.failure = "gave up after " + std::to_string(iter) + " iterations (main.max_iterations)";
        break;
      }
      Observation obs = env.observe();
      if (obs.time - env_t0 > main.max_time) {
        summary.failure = "gave up after " + std::to_string(obs.time - env_t0) + " s (main.max_time)";
        break;
      }
      if (obs.keypoints.rows() != program.num_keypoints)
        throw std::runtime_error("the environment reports " + std::to_string(obs.keypoints.rows()) +
                                 " keypoints; the program was compiled for " + std::to_string(program.num_keypoints));
      if (std::string fault = world_fault(obs, actions_missed); !fault.empty()) {
        summary.failure = fault;
        progress(fault);
        log.append({{"event", "fault"}, {"iteration", iter}, {"stage", stage}, {"time", obs.time}, {"reason", fault}});
        break;
      }
      actions_missed = false;  // until this iteration's actions say otherwise
      update_grasp_state(obs);
      nlohmann::json rec = {
          {"iteration", iter}, {"stage", stage}, {"time", obs.time}, {"keypoints", points_json(obs.keypoints)}};
      nlohmann::json ees = nlohmann::json::array();
      for (const ArmState& a : obs.arms) ees.push_back(pose_json(a.ee_pose));
      rec["ee"] = ees;
      rec["constraints"] = constraint_values(obs);  // before a backtrack leaves the stage
      ++iter;
      if (maybe_backtrack(obs, rec)) {
        log.append(rec);
        continue;
      }
      if (main.stage_advance == StageAdvance::near_subgoal && !first_iter) {
        bool near = true;
        for (int a = 0; a < env.num_arms(); ++a)
          near = near && (obs.arms[a].ee_pose.position - last_subgoal[a].position).norm() < main.subgoal_epsilon;
        if (near) {
          rec["event"] = "advance";
          log.append(rec);
          finish_stage(done, log);
          continue;
        }
      }
      const double ms = plan(obs, rec);
      planning_ms.push_back(ms);
      rec["planning_ms"] = ms;
      // Execute the next m actions (Algorithm 1 line 13); the last of the queue is precise.
      nlohmann::json acts = nlohmann::json::array();
      actions_missed = !queue.empty();
      for (int k = 0; k < main.action_steps_per_iter && !queue.empty(); ++k) {
        Action act = std::move(queue.front());
        queue.pop_front();
        act.precise = queue.empty();
        const ActionReport r = env.execute(act);
        if (act.precise) final_missed = !r.reached && r.reconfigurations > 0;
        actions_missed = actions_missed && !r.reached;
        if (!r.reached) last_miss = r.message.empty() ? "not reached" : r.message;
        nlohmann::json targets = nlohmann::json::array();
        for (const auto& t : act.targets) targets.push_back(pose_json(t));
        acts.push_back({{"targets", targets},
                        {"precise", act.precise},
                        {"reached", r.reached},
                        {"position_error", r.position_error},
                        {"orientation_error", r.orientation_error},
                        {"reconfigurations", r.reconfigurations},
                        {"message", r.message}});
      }
      rec["actions"] = std::move(acts);
      std::ostringstream line;
      line << "stage " << stage << " iter " << iter << " plan " << ms << " ms, " << queue.size() << " actions left";
      progress(line.str());
      log.append(rec);
      if (queue.empty() && main.stage_advance == StageAdvance::path_exhausted) finish_stage(done, log);
    }
    {
      const Observation end = env.observe();
      log.append({{"event", "end"}, {"stage", stage}, {"time", end.time}, {"keypoints", points_json(end.keypoints)}});
    }
    summary.completed = done;
    summary.iterations = iter;
    summary.wall_s = std::chrono::duration<double>(Clock::now() - t_start).count();
    summary.sim_s = env.observe().time - env_t0;
    summary.planning_ms_p50 = math::percentile(planning_ms, 50);
    summary.planning_ms_p95 = math::percentile(planning_ms, 95);
    return summary;
  }
};

Agent::Agent(Environment& env, const lang::Program& program,
             std::vector<std::shared_ptr<const robot::InverseKinematics>> ik, const Config& config)
    : impl_(std::make_unique<Impl>(env, program, std::move(ik), config)) {
  impl_->owner = this;
}

Agent::~Agent() = default;

Summary Agent::run(RunLog& log) { return impl_->run(log); }

}  // namespace rekep::agent
