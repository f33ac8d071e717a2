// Two arms solved together (A.8, 12 variables): the objective is the two arms' objectives plus the pairwise
// self-collision term (checked against the formula and by central differences), and the joint solve keeps the
// arms apart where two independent solves would put them into each other.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "helpers.hpp"
#include "solve/subgoal.hpp"

using namespace rekep;
using namespace rekep::solve;

namespace {

// Eight points on a 2 cm cube around `centre` (the arm's current EE position): a small gripper.
math::Points3 cube(const Eigen::Vector3d& centre) {
  math::Points3 p(8, 3);
  for (int i = 0; i < 8; ++i)
    p.row(i) = (centre + 0.02 * Eigen::Vector3d(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1)).transpose();
  return p;
}

// Arm k starts at `start`; its sub-goal constraint: EE within 10 cm of `target` (≤ 0 when satisfied).
SubgoalProblem arm_problem(const Eigen::Vector3d& start, const Eigen::Vector3d& target) {
  SubgoalProblem p;
  p.ee_pose.position = start;
  p.ee_pose.orientation = math::euler_xyz_to_quat({M_PI, 0.1, 0.2});
  p.joints = Eigen::VectorXd::Zero(7);
  p.keypoints = math::Points3(1, 3);
  p.keypoints.row(0) = target.transpose();
  p.movable = {false};
  p.subgoal_constraints = {solve::testing::make(
      "near_target",
      [](const Eigen::Vector3d& ee, const Eigen::MatrixXd& kp) { return (ee - kp.row(0).transpose()).norm() - 0.10; })};
  p.collision_points = cube(start);
  p.bounds_min = {-0.5, -0.5, 0.7};
  p.bounds_max = {0.5, 0.5, 1.3};
  return p;
}

// Brute-force self-collision of the two point sets at poses pa, pb (points given at the start poses).
double brute_self_collision(const SubgoalProblem& a, const SubgoalProblem& b, const math::Pose& pa,
                            const math::Pose& pb, double margin, double* closest) {
  double cost = 0;
  *closest = INFINITY;
  for (Eigen::Index i = 0; i < a.collision_points.rows(); ++i)
    for (Eigen::Index j = 0; j < b.collision_points.rows(); ++j) {
      const Eigen::Vector3d wa = pa * (a.ee_pose.inverse() * Eigen::Vector3d(a.collision_points.row(i).transpose()));
      const Eigen::Vector3d wb = pb * (b.ee_pose.inverse() * Eigen::Vector3d(b.collision_points.row(j).transpose()));
      const double d = (wa - wb).norm();
      *closest = std::min(*closest, d);
      cost += std::max(0.0, margin - d);
    }
  return cost;
}

// A random point of the 12 variables near both arms' current poses.
Eigen::Matrix<double, 12, 1> near_start(BimanualSubgoalObjective& obj, const SubgoalProblem& a, const SubgoalProblem& b,
                                        std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, 0.05);
  Eigen::Matrix<double, 12, 1> x;
  x << obj.arm(0).normalise(a.ee_pose), obj.arm(1).normalise(b.ee_pose);
  for (int i = 0; i < 12; ++i) x[i] = std::clamp(x[i] + noise(rng), -0.95, 0.95);
  return x;
}

// Checks the objective's gradient g at x against central differences; returns the variables checked (those
// without a kink of a max(0, ·) nearby).
int expect_gradient(BimanualSubgoalObjective& obj, const Eigen::Matrix<double, 12, 1>& x,
                    const Eigen::Matrix<double, 12, 1>& g, int trial) {
  int checked = 0;
  for (int i = 0; i < 12; ++i) {
    auto at = [&](double h) {
      Eigen::Matrix<double, 12, 1> y = x;
      y[i] += h;
      return obj.evaluate(y.data(), nullptr);
    };
    const double f1 = (at(1e-6) - at(-1e-6)) / 2e-6, f2 = (at(2e-6) - at(-2e-6)) / 4e-6;
    if (std::fabs(f1 - f2) > 1e-5 * (1 + std::fabs(f1))) continue;
    EXPECT_NEAR(g[i], f1, 2e-4 * (1 + std::fabs(f1))) << "trial " << trial << " var " << i;
    ++checked;
  }
  return checked;
}

}  // namespace

TEST(BimanualObjective, IsBothArmsPlusThePairwiseTermAndItsGradientMatches) {
  const SubgoalProblem a = arm_problem({0.0, 0.0, 1.0}, {0.0, 0.0, 0.85});
  const SubgoalProblem b = arm_problem({0.03, 0.02, 1.01}, {0.0, 0.0, 0.85});
  SubgoalSolverConfig cfg;
  cfg.self_collision_margin = 0.12;  // most pairs active
  cfg.self_collision_weight = 2.0;
  BimanualSubgoalObjective obj(a, b, cfg);
  SubgoalObjective alone_a(a, cfg), alone_b(b, cfg);
  std::mt19937 rng(4);
  int checked = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix<double, 12, 1> x = near_start(obj, a, b, rng);
    BimanualCost c;
    Eigen::Matrix<double, 12, 1> g;
    const double f = obj.evaluate(x.data(), g.data(), &c);
    double closest = 0;
    const double expected =
        cfg.self_collision_weight * brute_self_collision(a, b, alone_a.pose(x.data()), alone_b.pose(x.data() + 6),
                                                         cfg.self_collision_margin, &closest);
    ASSERT_GT(expected, 0.0) << "trial " << trial;
    EXPECT_NEAR(c.self_collision, expected, 1e-12);
    EXPECT_NEAR(c.min_distance, closest, 1e-12);
    EXPECT_NEAR(f, alone_a.evaluate(x.data(), nullptr) + alone_b.evaluate(x.data() + 6, nullptr) + expected, 1e-9);
    checked += expect_gradient(obj, x, g, trial);
  }
  EXPECT_GT(checked, 150);
}

TEST(BimanualObjective, ThePolishsResetGradientIsEachArmsOwn) {
  // With the reset term's finite differences on (the polish), each arm's six entries gain what that arm's own
  // objective gains: its reset term reads its own pose only.
  SubgoalProblem a = arm_problem({0.0, 0.0, 1.0}, {0.0, 0.0, 0.85});
  SubgoalProblem b = arm_problem({0.2, 0.1, 1.0}, {0.2, 0.1, 0.85});
  const solve::testing::ToyArm arm_a({-0.6, 0.0, 0.7}, 1.2), arm_b({0.6, 0.0, 0.7}, 1.2);
  a.ik = &arm_a;
  b.ik = &arm_b;
  SubgoalSolverConfig cfg;
  BimanualSubgoalObjective obj(a, b, cfg);
  SubgoalObjective alone_a(a, cfg), alone_b(b, cfg);
  std::mt19937 rng(6);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Matrix<double, 12, 1> x = near_start(obj, a, b, rng);
    Eigen::Matrix<double, 12, 1> with, without;
    Eigen::Matrix<double, 6, 1> a_with, a_without, b_with, b_without;
    obj.evaluate(x.data(), without.data());
    alone_a.evaluate(x.data(), a_without.data());
    alone_b.evaluate(x.data() + 6, b_without.data());
    obj.set_reset_gradient_step(cfg.polish.step);
    alone_a.set_reset_gradient_step(cfg.polish.step);
    alone_b.set_reset_gradient_step(cfg.polish.step);
    obj.evaluate(x.data(), with.data());
    alone_a.evaluate(x.data(), a_with.data());
    alone_b.evaluate(x.data() + 6, b_with.data());
    obj.set_reset_gradient_step(0.0);
    alone_a.set_reset_gradient_step(0.0);
    alone_b.set_reset_gradient_step(0.0);
    const Eigen::Matrix<double, 12, 1> gained = with - without;
    EXPECT_GT((a_with - a_without).norm(), 1e-3) << "trial " << trial;
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(gained[i], a_with[i] - a_without[i], 1e-12) << "trial " << trial << " var " << i;
      EXPECT_NEAR(gained[6 + i], b_with[i] - b_without[i], 1e-12) << "trial " << trial << " var " << 6 + i;
    }
  }
}

TEST(BimanualObjective, SkippingFarPairsChangesNoBit) {
  // Without min_distance the term skips pairs the arms' bounding balls put beyond the margin; with it every pair
  // is visited. Both must agree to the bit (value and gradient) and with brute force, from overlapping grippers
  // to far apart ones (many candidates near the cut-off).
  const SubgoalProblem a = arm_problem({0.0, 0.0, 1.0}, {0.0, 0.0, 0.85});
  const SubgoalProblem b = arm_problem({0.03, 0.02, 1.01}, {0.0, 0.0, 0.85});
  SubgoalSolverConfig cfg;
  cfg.self_collision_margin = 0.05;
  BimanualSubgoalObjective obj(a, b, cfg);
  SubgoalObjective alone_a(a, cfg), alone_b(b, cfg);
  std::mt19937 rng(7);
  std::normal_distribution<double> spread(0.0, 0.12);
  int zero = 0, active = 0;
  for (int trial = 0; trial < 400; ++trial) {
    Eigen::Matrix<double, 12, 1> x;
    x << obj.arm(0).normalise(a.ee_pose), obj.arm(1).normalise(b.ee_pose);
    for (int i = 0; i < 12; ++i) x[i] = std::clamp(x[i] + spread(rng), -0.95, 0.95);
    Eigen::Matrix<double, 12, 1> g_skip = Eigen::Matrix<double, 12, 1>::Zero(), g_all = g_skip;
    double min_distance = 0, closest = 0;
    const double skip = obj.self_collision(x.data(), g_skip.data());
    const double all = obj.self_collision(x.data(), g_all.data(), &min_distance);
    const double brute = brute_self_collision(a, b, alone_a.pose(x.data()), alone_b.pose(x.data() + 6),
                                              cfg.self_collision_margin, &closest);
    EXPECT_EQ(skip, all) << "trial " << trial;
    EXPECT_TRUE(g_skip == g_all) << "trial " << trial;
    EXPECT_NEAR(skip, cfg.self_collision_weight * brute, 1e-12) << "trial " << trial;
    EXPECT_NEAR(min_distance, closest, 1e-12);
    (skip == 0.0 ? zero : active)++;
  }
  EXPECT_GT(zero, 50);
  EXPECT_GT(active, 50);
}

// A handover-like pair: arm a holds the object carrying keypoint 1 and must bring it onto keypoint 0; arm b must
// put its gripper 15 cm beside keypoint 1. In the joint solve keypoint 1 follows arm a's candidate, so arm b meets
// it where arm a takes it, and the gradient through that coupling matches central differences.
TEST(BimanualObjective, KeypointsOneArmHoldsFollowItForTheOther) {
  SubgoalProblem a = arm_problem({0.0, 0.0, 1.0}, {0.2, 0.0, 0.9});
  a.keypoints = math::Points3(2, 3);
  a.keypoints << 0.2, 0.0, 0.9, 0.0, 0.0, 0.95;  // 0: where the object goes; 1: on the object, 5 cm below the EE
  a.movable = {false, true};
  a.subgoal_constraints = {solve::testing::make(
      "object_on_target",
      [](const Eigen::Vector3d&, const Eigen::MatrixXd& kp) { return (kp.row(1) - kp.row(0)).norm() - 0.005; })};
  SubgoalProblem b = arm_problem({0.0, 0.3, 1.0}, {0.0, 0.0, 0.0});
  b.keypoints = a.keypoints;
  b.movable = {false, false};
  b.subgoal_constraints = {
      solve::testing::make("beside_object", [](const Eigen::Vector3d& ee, const Eigen::MatrixXd& kp) {
        return (ee - (kp.row(1).transpose() + Eigen::Vector3d(0.0, 0.15, 0.0))).norm() - 0.005;
      })};
  SubgoalSolverConfig cfg;
  BimanualSubgoalObjective obj(a, b, cfg);
  std::mt19937 rng(9);
  int checked = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix<double, 12, 1> x = near_start(obj, a, b, rng);
    Eigen::Matrix<double, 12, 1> g;
    BimanualCost c;
    obj.evaluate(x.data(), g.data(), &c);
    ASSERT_GT(c.arms[1].subgoal_constraints, 0.0) << "arm b's constraint (coupled to arm a) should be active";
    checked += expect_gradient(obj, x, g, trial);
  }
  EXPECT_GT(checked, 150);

  BimanualSubgoalSolver both(cfg);
  const BimanualSubgoalResult r = both.solve(a, b, true);
  ASSERT_TRUE(r.feasible) << r.reason;
  const Eigen::Vector3d object = r.arms[0].pose * (a.ee_pose.inverse() * Eigen::Vector3d(0.0, 0.0, 0.95));
  EXPECT_LT((object - Eigen::Vector3d(0.2, 0.0, 0.9)).norm(), 0.006);
  EXPECT_LT((r.arms[1].pose.position - (object + Eigen::Vector3d(0.0, 0.15, 0.0))).norm(), 0.006)
      << "arm b should meet the object where arm a takes it, not where it was observed";
  EXPECT_LE(r.arms[1].subgoal_violations.at(0), cfg.constraint_tolerance);  // reported with the carried keypoint
}

TEST(BimanualSolver, KeepsTheArmsApartWhereIndependentSolvesCollide) {
  // Both arms start next to each other and want to be within 10 cm of the same point below them: alone, each
  // moves straight down and the two grippers overlap; together, self-collision keeps them apart.
  const SubgoalProblem a = arm_problem({0.0, 0.0, 1.05}, {0.0, 0.0, 0.85});
  const SubgoalProblem b = arm_problem({0.003, 0.0, 1.053}, {0.0, 0.0, 0.85});
  SubgoalSolverConfig cfg;
  SubgoalSolver sa(cfg), sb(cfg);
  const SubgoalResult ra = sa.solve(a, true), rb = sb.solve(b, true);
  ASSERT_TRUE(ra.feasible && rb.feasible) << ra.reason << " / " << rb.reason;
  double apart = 0;
  brute_self_collision(a, b, ra.pose, rb.pose, cfg.self_collision_margin, &apart);
  EXPECT_LT(apart, cfg.self_collision_tolerance) << "the independent solutions should overlap";

  BimanualSubgoalSolver both(cfg);
  const BimanualSubgoalResult r = both.solve(a, b, true);
  EXPECT_TRUE(r.feasible) << r.reason;
  EXPECT_TRUE(r.global);
  EXPECT_GE(r.min_distance, cfg.self_collision_tolerance);
  double closest = 0;
  brute_self_collision(a, b, r.arms[0].pose, r.arms[1].pose, cfg.self_collision_margin, &closest);
  EXPECT_NEAR(r.min_distance, closest, 1e-9);
  for (const SubgoalResult& arm : r.arms) EXPECT_LE(arm.subgoal_violations.at(0), cfg.constraint_tolerance);
  // Lazy rejection (the default) searched exactly as the full evaluations do.
  SubgoalSolverConfig full = cfg;
  full.annealing.lazy_rejection = false;
  const BimanualSubgoalResult f = BimanualSubgoalSolver(full).solve(a, b, true);
  EXPECT_EQ(f.arms[0].x, r.arms[0].x);
  EXPECT_EQ(f.arms[1].x, r.arms[1].x);
  EXPECT_EQ(f.evaluations, r.evaluations);
  // Warm re-solve from it: local, stays feasible.
  const BimanualSubgoalResult w = both.solve(a, b, false);
  EXPECT_FALSE(w.global);
  EXPECT_TRUE(w.feasible) << w.reason;
  EXPECT_LT(w.evaluations, r.evaluations);
}

TEST(BimanualSolver, BadProblemNamesTheArm) {
  SubgoalProblem a = arm_problem({0.0, 0.0, 1.05}, {0.0, 0.0, 0.85});
  const SubgoalProblem b = arm_problem({0.2, 0.0, 1.05}, {0.2, 0.0, 0.85});
  a.ee_pose.position.x() = std::nan("");
  const BimanualSubgoalResult r = BimanualSubgoalSolver().solve(b, a, true);
  EXPECT_FALSE(r.feasible);
  EXPECT_NE(r.reason.find("arm 1: current end-effector pose is not finite"), std::string::npos) << r.reason;
}
