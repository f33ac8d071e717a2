// Issue 9 on the project's copy of the pen problems (tests/data/solve/pen-problems, from
// ../shared/bench/pen-problems): the reference's inputs solve to feasible sub-goals and paths.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>

#include "lang/program.hpp"
#include "robot/panda_ik.hpp"
#include "solve/problem_files.hpp"

using namespace rekep;
using namespace rekep::solve;

namespace {
const std::string kDir = std::string(REKEP_TEST_DATA) + "/solve/pen-problems";

// The project's pen problems with their program and the Panda's IK at the problems' base.
struct PenProblems {
  ProblemSet set = load_problems(kDir);
  lang::Program program = lang::load_program(kDir + "/program.md", 7);
  robot::PandaIk ik{std::make_shared<const robot::PandaModel>(placement(set))};
  static robot::ArmPlacement placement(const ProblemSet& s) {
    robot::ArmPlacement p;
    p.base = s.robot_base;
    return p;
  }
};

void expect_solves(const ProblemSet& set, const ProblemCase& c, const lang::Program& program,
                   const robot::InverseKinematics* ik) {
  SubgoalSolver subgoal;
  const SubgoalProblem sp = subgoal_problem(set, c, program, ik);
  const SubgoalResult r = subgoal.solve(sp, true);
  EXPECT_TRUE(r.feasible) << c.name << (ik ? " with" : " without") << " reachability: " << r.reason;
  for (double v : r.subgoal_violations) EXPECT_LE(v, 1e-4) << c.name;
  for (double v : r.path_violations) EXPECT_LE(v, 1e-4) << c.name;
  // Collision is a soft term in the reference's objective (0.8 × Σ max(0, sdf + 0.10) against 200 × violation):
  // at its optimum of stage 3 the held pen's lower tip (extended 1 cm) sits 1.4 cm into the holder's top, which
  // the SDF models as solid. Bound the depth at two voxels rather than claim "no contact".
  EXPECT_LE(r.max_penetration, 0.02) << c.name << ": a collision point is deep inside the scene";
  EXPECT_GE(r.evaluations, 5000);
  const SubgoalResult warm = subgoal.solve(sp, false);
  EXPECT_TRUE(warm.feasible) << warm.reason;
  EXPECT_LE(warm.cost.total, r.cost.total + 1e-6);
  PathSolver path;
  const PathProblem pp = path_problem(set, c, program, ik, r.pose);
  const PathResult pr = path.solve(pp, true);
  EXPECT_TRUE(pr.feasible) << c.name << " path: " << pr.reason;
  EXPECT_LT((pr.path.back().position - r.pose.position).norm(), 1e-9);
  const PathResult pw = path.solve(pp, false);
  EXPECT_TRUE(pw.feasible) << pw.reason;
  EXPECT_LE(pw.cost.total, pr.cost.total + 1e-6);
}
}  // namespace

TEST(ProblemFiles, LoadsThePenProblemsWithTheReferenceGrid) {
  const ProblemSet set = load_problems(kDir);
  ASSERT_EQ(set.cases.size(), 3u);
  const ProblemCase& c = set.cases[2];
  EXPECT_EQ(c.name, "stage3");
  EXPECT_EQ(c.keypoints.rows(), 7);
  EXPECT_EQ(c.collision_points.rows(), 60);
  EXPECT_TRUE(c.movable[0] && c.movable[1] && !c.movable[2]);
  EXPECT_TRUE(c.held[0] && c.held[1] && !c.held[2]);
  EXPECT_EQ(c.esdf.spec().shape, Eigen::Vector3i(55, 135, 51));
  // linspace(min, max, n): the last sample sits on bounds_max.
  EXPECT_NEAR(c.esdf.spec().point(54, 134, 50).x(), 0.10, 1e-12);
  EXPECT_NEAR(c.esdf.spec().point(54, 134, 50).z(), 1.2, 1e-12);
  EXPECT_EQ(c.esdf.value(Eigen::Vector3d(0.2, 0, 1)), 0.0);  // outside: the reference's fill value
  EXPECT_NEAR(set.robot_base.position.x(), -0.7, 1e-12);
}

TEST(ProblemFiles, BadFilesGiveClearErrors) {
  EXPECT_THROW(
      {
        try {
          load_problems("/nonexistent");
        } catch (const std::runtime_error& e) {
          EXPECT_NE(std::string(e.what()).find("problems.json"), std::string::npos);
          throw;
        }
      },
      std::runtime_error);
}

TEST(ProblemFiles, Stage3SolvesFeasiblyWithAndWithoutReachability) {
  const PenProblems pen;
  expect_solves(pen.set, pen.set.cases[2], pen.program, nullptr);
  expect_solves(pen.set, pen.set.cases[2], pen.program, &pen.ik);
}

TEST(ProblemFiles, LazyRejectionLeavesTheSolutionsUnchanged) {
  // The annealer's lazy rejection skips IK solves and ESDF lookups of candidates it must reject: the same
  // search, so the same sub-goal and path, evaluation for evaluation (stage 1, Panda IK).
  const PenProblems pen;
  const ProblemSet& set = pen.set;
  const lang::Program& program = pen.program;
  struct CountingIk : robot::InverseKinematics {  // the Panda's IK, counting its solves
    const robot::PandaIk& ik;
    mutable int solves = 0;
    explicit CountingIk(const robot::PandaIk& i) : ik(i) {}
    int dof() const override { return ik.dof(); }
    robot::IkResult solve(const math::Pose& t, const Eigen::VectorXd& s) const override {
      return ++solves, ik.solve(t, s);
    }
    bool out_of_reach(const math::Pose& t) const override { return ik.out_of_reach(t); }
    const Eigen::VectorXd& reset_posture() const override { return ik.reset_posture(); }
  } ik(pen.ik);
  const ProblemCase& c = set.cases[0];
  const SubgoalProblem sp = subgoal_problem(set, c, program, &ik);
  SubgoalSolverConfig on, off;
  on.annealing.max_evaluations = off.annealing.max_evaluations = 1500;  // keeps the sanitizer run short
  off.annealing.lazy_rejection = false;
  const SubgoalResult a = SubgoalSolver(on).solve(sp, true);
  const int lazy_solves = std::exchange(ik.solves, 0);
  const SubgoalResult b = SubgoalSolver(off).solve(sp, true);
  EXPECT_LT(lazy_solves, ik.solves);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(a.cost.total, b.cost.total);
  PathSolverConfig pon, poff;
  pon.annealing.max_evaluations = poff.annealing.max_evaluations = 1500;
  poff.annealing.lazy_rejection = false;
  const PathProblem pp = path_problem(set, c, program, &ik, a.pose);
  ik.solves = 0;
  const PathResult pa = PathSolver(pon).solve(pp, true);
  const int lazy_path_solves = std::exchange(ik.solves, 0);
  const PathResult pb = PathSolver(poff).solve(pp, true);
  EXPECT_LT(lazy_path_solves, ik.solves / 10);
  EXPECT_EQ(pa.x, pb.x);
  EXPECT_EQ(pa.evaluations, pb.evaluations);
  EXPECT_EQ(pa.cost.total, pb.cost.total);
}

TEST(ProblemFiles, ResetGradientOfThePolishMatchesCentralDifferences) {
  // The polish's reset-posture gradient (forward differences of the Panda IK's answers, step 1e-3) against
  // central differences of the same term at a step a hundred times smaller, around stage 2's sub-goal, where the
  // IK succeeds from the seed; points whose neighbours need other descent counts are skipped.
  const PenProblems pen;
  const SubgoalProblem sp = subgoal_problem(pen.set, pen.set.cases[1], pen.program, &pen.ik);
  SubgoalSolverConfig cfg;
  SubgoalObjective obj(sp, cfg);
  const Eigen::Matrix<double, 6, 1> centre = obj.normalise(pen.set.cases[1].ee_pose);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.15, 0.15);
  int checked = 0, moving = 0;
  for (int trial = 0; trial < 30; ++trial) {
    Eigen::Matrix<double, 6, 1> x = centre;
    for (int i = 0; i < 6; ++i) x[i] = std::clamp(x[i] + u(rng), -0.95, 0.95);
    Eigen::Matrix<double, 6, 1> with, without;
    SubgoalCost c;
    obj.evaluate(x.data(), without.data(), &c);
    if (!c.ik_success) continue;
    obj.set_reset_gradient_step(cfg.polish.step);
    obj.evaluate(x.data(), with.data());
    obj.set_reset_gradient_step(0.0);
    for (int i = 0; i < 6; ++i) {
      constexpr double h = 1e-5;
      Eigen::Matrix<double, 6, 1> a = x, b = x;
      a[i] += h;
      b[i] -= h;
      SubgoalCost ca, cb;
      obj.evaluate(a.data(), nullptr, &ca);
      obj.evaluate(b.data(), nullptr, &cb);
      if (ca.reachability != c.reachability || cb.reachability != c.reachability) continue;  // across a jump
      const double reference = (ca.reset - cb.reset) / (2 * h);
      EXPECT_NEAR(with[i] - without[i], reference, 2e-3 + 2e-2 * std::fabs(reference))
          << "trial " << trial << " var " << i;
      moving += std::fabs(reference) > 1e-2;
      ++checked;
    }
  }
  EXPECT_GT(checked, 60);
  EXPECT_GT(moving, 30);  // the term does move with the pose
}

TEST(ProblemFiles, PolishedFirstSolveIsAsGoodAsALongMultiStart) {
  // Issue 5: the default first solve's objective as good as a long multi-start (seeds 1–4 at four
  // times the budget) finds — with or without the polish in the multi-start. Stage 2 is the one where the
  // unpolished default stops 0.04 % above the multi-start's best. And the polish never makes a solve worse.
  const PenProblems pen;
  for (int stage : {0, 1, 2}) {
    const SubgoalProblem sp = subgoal_problem(pen.set, pen.set.cases[std::size_t(stage)], pen.program, &pen.ik);
    SubgoalSolverConfig defaults;
    defaults.ik_restart_cost = 0;  // the reference's objective: what issue 5 measured the polish on
    SubgoalSolverConfig unpolished = defaults;
    unpolished.polish.max_evaluations = 0;
    const SubgoalResult polished = SubgoalSolver(defaults).solve(sp, true),
                        plain = SubgoalSolver(unpolished).solve(sp, true);
    EXPECT_TRUE(polished.feasible) << polished.reason;
    EXPECT_LE(polished.cost.total, plain.cost.total) << "stage " << stage + 1;
    EXPECT_LE(polished.evaluations, plain.evaluations + SubgoalSolverConfig().polish.max_evaluations);
    if (stage != 1) continue;
    double best = INFINITY, best_plain = INFINITY;
    for (int seed = 1; seed <= 4; ++seed) {
      SubgoalSolverConfig longer = defaults, longer_plain = unpolished;
      longer.annealing.seed = longer_plain.annealing.seed = seed;
      longer.annealing.max_evaluations = longer_plain.annealing.max_evaluations = 20000;
      best = std::min(best, SubgoalSolver(longer).solve(sp, true).cost.total);
      best_plain = std::min(best_plain, SubgoalSolver(longer_plain).solve(sp, true).cost.total);
    }
    // The gap the polish closes (3.6779 against 3.6765), to within 1e-4 of the multi-starts' best.
    EXPECT_GT(plain.cost.total, best_plain + 1e-3);
    EXPECT_LE(polished.cost.total, best_plain + 1e-4);
    EXPECT_LE(polished.cost.total, best + 1e-4);
  }
}
