// `rekep bench solve [--problems DIR] [--program ANSWER] [--config YAML] [--no-reachability] [--scalar-esdf]
// [--repeat N] [--multistart N] [--seeds N]`:
// the sub-goal and path solvers on frozen problems of the pen task (issues 5 and 9). Without --problems it runs
// the project's copy in tests/data/solve/pen-problems (three stages, from ../shared/bench/pen-problems).
#include <algorithm>
#include <chrono>
#include <memory>
#include <sstream>

#include "bench.hpp"
#include "config/config.hpp"
#include "commands.hpp"
#include "lang/program.hpp"
#include "robot/panda_ik.hpp"
#include "solve/problem_files.hpp"

namespace rekep::app {

namespace {

struct SolveBenchOptions {
  std::string problems = std::string(REKEP_SOURCE_DIR) + "/tests/data/solve/pen-problems";
  std::string program;      // default: DIR/program.md
  std::string config_file;  // sections subgoal_solver, path_solver, ik over the defaults
  bool no_reachability = false;
  bool scalar_esdf = false;  // the collision sums' scalar loop where the AVX2 kernel would run (same results)
  int repeat = 5;
  int multistart = 0;
  int seeds = 0;  // also the first solves at annealing seeds 0…N−1: their spread (the default seed is one draw)
};

template <class F>
double ns_per_call(int n, F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) f(i);
  return std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / n;
}

nlohmann::json pose7_json(const math::Pose& p) {
  const math::Pose7 v = p.pose7();
  return std::vector<double>(v.data(), v.data() + v.size());
}

nlohmann::json breakdown(const solve::SubgoalCost& c) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [name, value] : c.named()) j[name] = value;
  j["total"] = c.total;
  return j;
}

BenchReport run(const SolveBenchOptions& o) {
  solve::ProblemSet set = solve::load_problems(o.problems);
  if (o.scalar_esdf)
    for (solve::ProblemCase& c : set.cases) c.esdf.use_avx2(false);
  const int k = int(set.cases.front().keypoints.rows());
  const lang::Program program = lang::load_program(o.program.empty() ? o.problems + "/program.md" : o.program, k);
  robot::ArmPlacement placement;
  placement.base = set.robot_base;
  const Config cfg = config::load_file_if_given(o.config_file);
  const robot::PandaIk panda(std::make_shared<const robot::PandaModel>(placement), cfg.ik);
  const robot::InverseKinematics* ik = o.no_reachability ? nullptr : &panda;
  solve::SubgoalSolverConfig scfg = cfg.subgoal_solver;
  solve::PathSolverConfig pcfg = cfg.path_solver;
  if (o.no_reachability) scfg.reachability = pcfg.reachability = solve::Reachability::none;
  const int repeat = std::max(1, o.repeat);

  BenchReport rep;
  std::ostringstream t;
  t << "rekep bench solve: " << o.problems << (o.no_reachability ? " (no reachability)" : " (Panda IK)")
    << (set.cases.front().esdf.avx2() ? ", AVX2 collision sums" : ", scalar collision sums") << ", median of " << repeat
    << "\n";
  t << "case    first_ms evals  warm_ms path_first_ms path_warm_ms eval_ns grad_ns ik_frac objective  feasible\n";
  for (const solve::ProblemCase& c : set.cases) {
    const solve::SubgoalProblem sp = solve::subgoal_problem(set, c, program, ik);
    std::vector<double> first_ms, warm_ms, path_first_ms, path_warm_ms;
    solve::SubgoalResult first, warm;
    solve::PathResult pfirst, pwarm;
    for (int r = 0; r < repeat; ++r) {
      solve::SubgoalSolver s(scfg);
      first = s.solve(sp, true);
      warm = s.solve(sp, false);
      first_ms.push_back(first.wall_ms);
      warm_ms.push_back(warm.wall_ms);
      solve::PathSolver ps(pcfg);
      const solve::PathProblem pp = solve::path_problem(set, c, program, ik, first.pose);
      pfirst = ps.solve(pp, true);
      pwarm = ps.solve(pp, false);
      path_first_ms.push_back(pfirst.wall_ms);
      path_warm_ms.push_back(pwarm.wall_ms);
    }
    // Objective cost without IK (the hot loop the solvers spend their evaluations in), at the solution.
    solve::SubgoalProblem no_ik = sp;
    no_ik.ik = nullptr;
    solve::SubgoalObjective obj(no_ik, scfg);
    volatile double sink = 0;
    double g[6];
    const Eigen::Matrix<double, 6, 1> x = first.x;
    const double eval_ns = ns_per_call(100000, [&](int) { sink = sink + obj.evaluate(x.data(), nullptr); });
    const double grad_ns = ns_per_call(100000, [&](int) { sink = sink + obj.evaluate(x.data(), g); });
    const double ik_fraction = first.wall_ms > 0 ? first.ik_ms / first.wall_ms : 0.0;
    nlohmann::json j = {{"avx2_collision", c.esdf.avx2()},
                        {"first_ms", median(first_ms)},
                        {"first_evals", first.evaluations},
                        {"warm_ms", median(warm_ms)},
                        {"warm_evals", warm.evaluations},
                        {"path_first_ms", median(path_first_ms)},
                        {"path_first_evals", pfirst.evaluations},
                        {"path_warm_ms", median(path_warm_ms)},
                        {"path_warm_evals", pwarm.evaluations},
                        {"eval_ns", eval_ns},
                        {"eval_grad_ns", grad_ns},
                        {"ik_fraction", ik_fraction},
                        {"objective", first.cost.total},
                        {"warm_objective", warm.cost.total},
                        {"breakdown", breakdown(first.cost)},
                        {"subgoal_violations", first.subgoal_violations},
                        {"path_violations", first.path_violations},
                        {"max_penetration_m", first.max_penetration},
                        {"feasible", first.feasible},
                        {"reason", first.reason},
                        {"path_objective", pfirst.cost.total},
                        {"path_warm_objective", pwarm.cost.total},
                        {"path_feasible", pfirst.feasible && pwarm.feasible},
                        {"path_control_poses", pfirst.control.size()},
                        {"subgoal_pose7", pose7_json(first.pose)}};
    if (o.multistart > 0) {  // a long multi-start reference: seeds 1…N at 4× the budget
      double best = first.cost.total;
      for (int s = 1; s <= o.multistart; ++s) {
        solve::SubgoalSolverConfig m = scfg;
        m.annealing.seed = s;
        m.annealing.max_evaluations *= 4;
        best = std::min(best, solve::SubgoalSolver(m).solve(sp, true).cost.total);
      }
      j["multistart_objective"] = best;
    }
    if (o.seeds > 0) {  // a solve's time and minimum depend on its annealing path: the spread over seeds
      std::vector<double> ms, obj, pms;
      int infeasible = 0;
      for (int s = 0; s < o.seeds; ++s) {
        solve::SubgoalSolverConfig m = scfg;
        solve::PathSolverConfig pm = pcfg;
        m.annealing.seed = pm.annealing.seed = s;
        const solve::SubgoalResult r = solve::SubgoalSolver(m).solve(sp, true);
        const solve::PathProblem pp = solve::path_problem(set, c, program, ik, r.pose);
        const solve::PathResult pr = solve::PathSolver(pm).solve(pp, true);
        ms.push_back(r.wall_ms);
        obj.push_back(r.cost.total);
        pms.push_back(pr.wall_ms);
        infeasible += !r.feasible || !pr.feasible;
      }
      const auto [fast, slow] = std::minmax_element(ms.begin(), ms.end());
      const auto [lo, hi] = std::minmax_element(obj.begin(), obj.end());
      j["seeds"] = {{"count", o.seeds},
                    {"first_ms_median", median(ms)},
                    {"first_ms_min", *fast},
                    {"first_ms_max", *slow},
                    {"path_first_ms_median", median(pms)},
                    {"objective_min", *lo},
                    {"objective_median", median(obj)},
                    {"objective_max", *hi},
                    {"infeasible", infeasible}};
    }
    rep.figures[c.name] = j;
    char line[256];
    std::snprintf(line, sizeof line, "%-7s %8.2f %5d %8.3f %13.2f %12.3f %7.0f %7.0f %7.2f %9.4f  %s%s\n",
                  c.name.c_str(), median(first_ms), first.evaluations, median(warm_ms), median(path_first_ms),
                  median(path_warm_ms), eval_ns, grad_ns, ik_fraction, first.cost.total, first.feasible ? "yes" : "NO",
                  pfirst.feasible && pwarm.feasible ? "" : " (path NO)");
    t << line;
    if (!first.feasible) t << "        reason: " << first.reason << "\n";
    if (o.multistart > 0)
      t << "        multi-start best objective: " << j["multistart_objective"].get<double>() << "\n";
    if (o.seeds > 0) {
      const nlohmann::json& sj = j["seeds"];
      std::snprintf(line, sizeof line,
                    "        seeds 0-%d: first_ms median %.2f (%.2f-%.2f), path_first_ms median %.2f, objective "
                    "%.4f-%.4f (median %.4f)%s\n",
                    o.seeds - 1, sj["first_ms_median"].get<double>(), sj["first_ms_min"].get<double>(),
                    sj["first_ms_max"].get<double>(), sj["path_first_ms_median"].get<double>(),
                    sj["objective_min"].get<double>(), sj["objective_max"].get<double>(),
                    sj["objective_median"].get<double>(), sj["infeasible"].get<int>() ? ", some infeasible" : "");
      t << line;
    }
  }
  rep.table = t.str();
  return rep;
}

}  // namespace

void add_solve_bench(BenchRegistry& r) {
  auto o = std::make_shared<SolveBenchOptions>();
  CLI::App* sub = r.add("solve", "sub-goal and path solvers on the pen task's frozen problems (ms, evaluations)",
                        [o] { return run(*o); });
  sub->add_option("--problems", o->problems, "folder with problems.json and the SDF files")
      ->check(CLI::ExistingDirectory);
  sub->add_option("--program", o->program, "constraint program (answer file or cached folder); default DIR/program.md");
  sub->add_option("--config", o->config_file, "YAML over the defaults (sections subgoal_solver, path_solver, ik)")
      ->check(CLI::ExistingFile);
  sub->add_flag("--no-reachability", o->no_reachability, "drop the IK and reset-posture terms");
  sub->add_flag("--scalar-esdf", o->scalar_esdf,
                "the collision sums' scalar loop instead of the AVX2 kernel (same results)");
  sub->add_option("--repeat", o->repeat, "repetitions; times are medians")->check(CLI::PositiveNumber);
  sub->add_option("--multistart", o->multistart, "also run N extra seeds at 4x budget and report the best objective");
  sub->add_option("--seeds", o->seeds, "also solve at annealing seeds 0..N-1: spread of first-solve time and objective")
      ->check(CLI::NonNegativeNumber);
}

}  // namespace rekep::app
