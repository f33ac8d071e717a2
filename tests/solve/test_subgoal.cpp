#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "helpers.hpp"
#include "solve/subgoal.hpp"

using namespace rekep;
using namespace rekep::solve;
using solve::testing::ToyArm;

namespace {

// A table top at z = 0.685 and a sphere obstacle, exact signed distance (inside positive), on a 1 cm grid.
scene::Esdf table_scene() {
  const auto spec = scene::GridSpec::covering({-0.45, -0.75, 0.6}, {0.10, 0.60, 1.2}, 0.01);
  return scene::Esdf::from_function(spec, [](const Eigen::Vector3d& p) {
    const double table = 0.685 - p.z();
    const double ball = 0.06 - (p - Eigen::Vector3d(-0.1, 0.3, 0.8)).norm();
    return std::max(table, ball);
  });
}

math::Points3 gripper_points() {  // a small cloud around the EE origin, in world at the start pose
  math::Points3 pts(24, 3);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.04, 0.04);
  for (int i = 0; i < 24; ++i) pts.row(i) = Eigen::RowVector3d(-0.35 + u(rng), -0.2 + u(rng), 1.0 + u(rng));
  return pts;
}

SubgoalProblem pen_grasp_problem(const scene::Esdf& esdf) {
  SubgoalProblem p;
  p.ee_pose.position = {-0.35, -0.2, 1.0};
  p.ee_pose.orientation = math::euler_xyz_to_quat({0.3, 0.2, -0.4});
  p.joints = Eigen::VectorXd::Zero(4);
  p.keypoints.resize(7, 3);
  // The pen task's stage-1 keypoints (pen 0–1 lying on the table, holder rim 2–6).
  p.keypoints << -0.258, -0.236, 0.691, -0.267, -0.094, 0.712, -0.272, 0.084, 0.715, -0.266, 0.082, 0.810, -0.361,
      0.186, 0.718, -0.262, 0.196, 0.687, -0.318, 0.218, 0.791;
  p.movable.assign(7, false);
  p.grasp_stage = true;
  p.subgoal_constraints = {solve::testing::ee_at_keypoint(1)};
  p.esdf = &esdf;
  p.collision_points = gripper_points();
  return p;
}

double fd(SubgoalObjective& obj, Eigen::Matrix<double, 6, 1> x, int i, double h) {
  Eigen::Matrix<double, 6, 1> a = x, b = x;
  a[i] += h;
  b[i] -= h;
  return (obj.evaluate(a.data(), nullptr) - obj.evaluate(b.data(), nullptr)) / (2 * h);
}

}  // namespace

TEST(SubgoalObjective, GradientMatchesCentralDifferencesForEveryTerm) {
  const scene::Esdf esdf = table_scene();
  SubgoalProblem p = pen_grasp_problem(esdf);
  // Stage-3-like: the pen (keypoints 0, 1) is held, so it moves with the gripper; sub-goal + path constraints.
  p.movable[0] = p.movable[1] = true;
  p.subgoal_constraints = {solve::testing::pen_above_holder(), solve::testing::pen_upright(),
                           solve::testing::ee_at_keypoint(4)};
  p.path_constraints = {
      solve::testing::make("low", [](const Eigen::Vector3d& ee, const Eigen::MatrixXd&) { return 0.8 - ee.z(); })};
  p.grasp_axis = Eigen::Vector3d(0.3, 0.9, 0.1).normalized();
  p.grasp_rotation = math::euler_xyz_to_quat({0.4, -0.3, 0.2}).toRotationMatrix();  // held-tilt term on
  SubgoalSolverConfig cfg;
  cfg.consistency_weight = 0.7;
  cfg.collision_margin = 0.3;  // many points active
  math::Pose previous;
  previous.position = {-0.2, 0.1, 0.9};
  previous.orientation = math::euler_xyz_to_quat({-0.5, 0.1, 1.0});
  SubgoalObjective obj(p, cfg, &previous);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-0.9, 0.9);
  int checked = 0, with_collision = 0;
  for (int trial = 0; trial < 40; ++trial) {
    Eigen::Matrix<double, 6, 1> x;
    for (int i = 0; i < 6; ++i) x[i] = u(rng);
    x[4] *= 0.8;  // keep away from the Euler gimbal lock, where the body Jacobian is singular
    Eigen::Matrix<double, 6, 1> g;
    SubgoalCost c;
    obj.evaluate(x.data(), g.data(), &c);
    with_collision += c.collision > 0.0;
    ASSERT_GT(c.consistency, 0.0);
    ASSERT_GT(c.held_tilt, 0.0);
    for (int i = 0; i < 6; ++i) {
      const double f1 = fd(obj, x, i, 1e-6), f2 = fd(obj, x, i, 2e-6);
      if (std::fabs(f1 - f2) > 1e-5 * (1 + std::fabs(f1))) continue;  // a kink (max(0, ·), voxel face) nearby
      EXPECT_NEAR(g[i], f1, 2e-4 * (1 + std::fabs(f1))) << "trial " << trial << " var " << i;
      ++checked;
    }
  }
  EXPECT_GT(checked, 200);
  EXPECT_GT(with_collision, 10);
}

TEST(SubgoalObjective, TermsMatchTheReferenceFormulas) {
  const scene::Esdf esdf = table_scene();
  SubgoalProblem p = pen_grasp_problem(esdf);
  ToyArm arm({-0.7, 0.0, 0.685}, 0.85);
  p.ik = &arm;
  SubgoalSolverConfig cfg;
  cfg.ik_restart_cost = 0;  // the reference's (the project's default is below)
  SubgoalObjective obj(p, cfg);
  // At the current pose: init-pose term 0, collision = Σ max(0, sdf + 0.10) over the (unmoved) points.
  const Eigen::Matrix<double, 6, 1> x = obj.normalise(p.ee_pose);
  SubgoalCost c;
  obj.evaluate(x.data(), nullptr, &c);
  EXPECT_NEAR(c.init_pose, 0.0, 1e-9);
  double coll = 0;
  for (int i = 0; i < p.collision_points.rows(); ++i)
    coll += std::max(0.0, esdf.value(p.collision_points.row(i).transpose()) + 0.10);
  EXPECT_NEAR(c.collision, 0.8 * coll, 1e-9);
  const math::Mat3 R = p.ee_pose.rotation();
  EXPECT_NEAR(c.grasp, 10 * (1 - R.col(0).dot(Eigen::Vector3d(0, 0, -1))), 1e-9);
  EXPECT_EQ(c.grasp_axis, 0.0);  // no object axis given
  p.grasp_axis = Eigen::Vector3d(0, 1, 0);
  SubgoalObjective with_axis(p, cfg);
  with_axis.evaluate(x.data(), nullptr, &c);
  EXPECT_NEAR(c.grasp_axis, 5 * std::pow(R.col(1).dot(p.grasp_axis), 2), 1e-9);
  EXPECT_NEAR(c.subgoal_constraints, 200 * (p.ee_pose.position - p.keypoints.row(1).transpose()).norm(), 1e-9);
  // Toy arm: 0.73 m from its base → one restart, two descents; reset = ‖q[:-1]‖ clipped at 3.
  const double d = (p.ee_pose.position - Eigen::Vector3d(-0.7, 0.0, 0.685)).norm();
  ASSERT_GT(d, 0.425);
  EXPECT_NEAR(c.reachability, 2.0, 0);
  // The project's default charges a pose only a restart reaches (another IK branch) ik_restart_cost more.
  const SubgoalSolverConfig project;
  ASSERT_GT(project.ik_restart_cost, 0);
  SubgoalObjective with_restart_cost(p, project);
  with_restart_cost.evaluate(x.data(), nullptr, &c);
  EXPECT_NEAR(c.reachability, 2.0 + project.ik_restart_cost, 0);
  with_axis.evaluate(x.data(), nullptr, &c);
  EXPECT_NEAR(c.reset, 0.2 * std::min(3.0, (p.ee_pose.position - Eigen::Vector3d(-0.7, 0.0, 0.685)).norm()), 1e-9);
  EXPECT_TRUE(c.ik_success);
}

// The held-tilt term (not in the reference): a held object's tilt since its grasp, against its formula here.
TEST(SubgoalObjective, HeldTiltMatchesItsFormula) {
  const scene::Esdf esdf = table_scene();
  SubgoalProblem p = pen_grasp_problem(esdf);
  const SubgoalSolverConfig cfg;
  ASSERT_GT(cfg.held_tilt_weight, 0.0);
  SubgoalCost c;
  {
    SubgoalObjective obj(p, cfg);
    const Eigen::Matrix<double, 6, 1> x = obj.normalise(p.ee_pose);
    obj.evaluate(x.data(), nullptr, &c);
    EXPECT_EQ(c.held_tilt, 0.0);  // nothing held
  }
  p.grasp_stage = false;  // carrying: the object was grasped with the hand at grasp_rotation
  const math::Mat3 Rg = math::euler_xyz_to_quat({0.1, 0.5, -1.2}).toRotationMatrix();
  p.grasp_rotation = Rg;
  SubgoalObjective obj(p, cfg);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.9, 0.9);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Matrix<double, 6, 1> x;
    for (int i = 0; i < 6; ++i) x[i] = u(rng);
    obj.evaluate(x.data(), nullptr, &c);
    // The object's up now: the hand's rotation since the grasp applied to the world's up.
    const Eigen::Vector3d up = obj.pose(x.data()).rotation() * Rg.transpose() * Eigen::Vector3d::UnitZ();
    EXPECT_NEAR(c.held_tilt, cfg.held_tilt_weight * std::acos(std::clamp(up.z(), -1.0, 1.0)), 1e-9);
  }
  // Turning about the vertical only (the hand's rotation since the grasp a yaw) costs nothing.
  math::Pose yawed;
  yawed.position = p.ee_pose.position;
  yawed.orientation = math::Quat(Eigen::AngleAxisd(1.7, Eigen::Vector3d::UnitZ()).toRotationMatrix() * Rg);
  const Eigen::Matrix<double, 6, 1> xy = obj.normalise(yawed);
  obj.evaluate(xy.data(), nullptr, &c);
  EXPECT_NEAR(c.held_tilt, 0.0, 1e-6);
}

// A pose met again within a solve is answered from the IK memo: same costs, no second solve; a cleared memo
// forgets, a full one stops remembering.
TEST(SubgoalObjective, RepeatedPosesReuseTheirIkAnswer) {
  const scene::Esdf esdf = table_scene();
  SubgoalProblem p = pen_grasp_problem(esdf);
  ToyArm arm({-0.7, 0.0, 0.685}, 0.85);
  p.ik = &arm;
  const SubgoalSolverConfig cfg;
  IkMemo memo(16), other_memo(16);
  SubgoalObjective obj(p, cfg, nullptr, nullptr, &memo), fresh(p, cfg, nullptr, nullptr, &other_memo);
  const Eigen::Matrix<double, 6, 1> x = obj.normalise(p.ee_pose) * 0.9, y = obj.normalise(p.ee_pose) * 0.8;
  SubgoalCost first, again, other, reference;
  obj.evaluate(x.data(), nullptr, &first);
  obj.evaluate(x.data(), nullptr, &again);
  EXPECT_EQ(obj.ik_calls, 1);
  EXPECT_EQ(again.total, first.total);
  EXPECT_EQ(again.reachability, first.reachability);
  EXPECT_EQ(again.reset, first.reset);
  obj.evaluate(y.data(), nullptr, &other);
  EXPECT_EQ(obj.ik_calls, 2);
  fresh.evaluate(y.data(), nullptr, &reference);  // a new objective solves it itself: the same answer
  EXPECT_EQ(other.total, reference.total);
  EXPECT_NE(other.total, first.total);
  memo.clear();  // a new solve (another seed) forgets
  obj.evaluate(x.data(), nullptr, &again);
  EXPECT_EQ(obj.ik_calls, 3);
  // A full memo remembers no more, and answers stay right.
  IkMemo tiny(1);
  SubgoalObjective small(p, cfg, nullptr, nullptr, &tiny);
  small.evaluate(x.data(), nullptr, &again);
  small.evaluate(y.data(), nullptr, &again);
  small.evaluate(y.data(), nullptr, &again);
  EXPECT_EQ(small.ik_calls, 3);
  EXPECT_EQ(again.total, reference.total);
  small.evaluate(x.data(), nullptr, &again);
  EXPECT_EQ(small.ik_calls, 3);
  EXPECT_EQ(again.total, first.total);
}

// The polish's reset-posture gradient (forward differences of the IK's answers) against an analytic one: the toy
// arm's joints are the target's offset from the base, plus 0.1 rad on the first joint after a restart (another
// branch: the term jumps where the descent count does, at reach/2), so the term is
// reset_weight · ‖t − base + 0.1·[restarted]·e_0‖. Near the jump the difference must be taken on the side without
// it; the rotation variables do not move the term.
TEST(SubgoalObjective, ResetGradientIsTheAnalyticOneAwayFromTheCountsJumps) {
  const scene::Esdf esdf = table_scene();
  SubgoalProblem p = pen_grasp_problem(esdf);
  const Eigen::Vector3d base(-0.7, 0.0, 0.685);
  struct BranchingArm final : robot::InverseKinematics {
    ToyArm toy{Eigen::Vector3d(-0.7, 0.0, 0.685), 0.85};
    int dof() const override { return 4; }
    robot::IkResult solve(const math::Pose& target, const Eigen::VectorXd& seed) const override {
      robot::IkResult r = toy.solve(target, seed);
      r.q[0] += 0.1 * r.restarts;
      return r;
    }
    const Eigen::VectorXd& reset_posture() const override { return toy.reset_posture(); }
  } arm;
  p.ik = &arm;
  const SubgoalSolverConfig cfg;
  SubgoalObjective obj(p, cfg);
  const Eigen::Vector3d dt_dx = (p.bounds_max - p.bounds_min) / 2;  // ∂t_i/∂x_i
  auto check = [&](const Eigen::Matrix<double, 6, 1>& x, int trial) {
    Eigen::Matrix<double, 6, 1> with, without;
    obj.evaluate(x.data(), without.data());
    obj.set_reset_gradient_step(cfg.polish.step);
    obj.evaluate(x.data(), with.data());
    obj.set_reset_gradient_step(0.0);
    const Eigen::Vector3d t = obj.pose(x.data()).position;
    const double d = (t - base).norm();
    const Eigen::Vector3d q = t - base + Eigen::Vector3d(d > 0.425 ? 0.1 : 0.0, 0, 0);
    const Eigen::Vector3d analytic = cfg.reset_weight * q.normalized().cwiseProduct(dt_dx);
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(with[i] - without[i], analytic[i], 2e-3) << "trial " << trial << " var " << i;
    for (int i = 3; i < 6; ++i) EXPECT_EQ(with[i], without[i]) << "trial " << trial << " var " << i;
  };
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-0.9, 0.9);
  int checked = 0;
  while (checked < 40) {  // random reachable poses
    Eigen::Matrix<double, 6, 1> x;
    for (int i = 0; i < 6; ++i) x[i] = u(rng);
    if ((obj.pose(x.data()).position - base).norm() > 0.85) continue;
    check(x, checked++);
  }
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {  // 0.1 mm either side of the jump at reach/2: within a step
    math::Pose near = p.ee_pose;
    const Eigen::Vector3d dir = Eigen::Vector3d(std::fabs(n(rng)), n(rng), std::fabs(n(rng))).normalized();
    near.position = base + (0.425 + (trial % 2 ? 1e-4 : -1e-4)) * dir;
    check(obj.normalise(near), 100 + trial);
  }
}

TEST(SubgoalSolver, SolvesAGraspSubgoalThenWarmStarts) {
  const scene::Esdf esdf = table_scene();
  SubgoalProblem p = pen_grasp_problem(esdf);
  ToyArm arm({-0.7, 0.0, 0.685}, 0.85);
  p.ik = &arm;
  // The toy arm "restarts" for everything past half its reach, the grasp included: no branch change to price.
  SubgoalSolverConfig cfg;
  cfg.ik_restart_cost = 0;
  SubgoalSolver solver(cfg);
  const SubgoalResult first = solver.solve(p, true);
  EXPECT_TRUE(first.feasible) << first.reason << " | " << first.optimizer_message << " coll " << first.cost.collision
                              << " grasp " << first.cost.grasp << " init " << first.cost.init_pose << " c "
                              << first.cost.subgoal_constraints << " total " << first.cost.total;
  EXPECT_TRUE(first.global);
  EXPECT_LT((first.pose.position - p.keypoints.row(1).transpose()).norm(), 1e-4);
  EXPECT_LT(first.pose.rotation().col(0).z(), -0.8);  // top-down approach preferred
  EXPECT_GE(first.evaluations, 5000);
  // Warm: the keypoint moved 1 cm; SLSQP from the last solution follows it.
  p.keypoints(1, 0) += 0.01;
  const SubgoalResult warm = solver.solve(p, false);
  EXPECT_FALSE(warm.global);
  EXPECT_TRUE(warm.feasible) << warm.reason;
  EXPECT_LT(warm.evaluations, 200);
  EXPECT_LT((warm.pose.position - p.keypoints.row(1).transpose()).norm(), 1e-4);
  EXPECT_LE(warm.cost.total, first.cost.total + 0.05);
}

namespace {

// A tape-like held object: a strip along the hand's +x (keypoints 0 and 1 on its centre line, 7.7 cm under the
// hand) and the dispenser's top at the hand (keypoint 2). The program (as tests/data/programs/tape_box's
// three-stage one): the direction from the dispenser's top to the strip's end, horizontal, along `seam` as
// 1 − cos² (zero slope at its optimum), the strip level, its middle at `target`.
SubgoalProblem tape_carry_problem(const Eigen::Vector3d& seam, const Eigen::Vector3d& target) {
  SubgoalProblem p;
  p.ee_pose.position = {-0.30, -0.20, 0.90};
  p.ee_pose.orientation = math::Quat(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));  // approach down
  p.joints = Eigen::VectorXd::Zero(4);
  p.keypoints.resize(3, 3);
  const Eigen::RowVector3d at = p.ee_pose.position.transpose();
  p.keypoints << at + Eigen::RowVector3d(0.30, 0, -0.077), at + Eigen::RowVector3d(0.05, 0, -0.077), at;
  p.movable.assign(3, true);
  p.grasp_rotation = p.ee_pose.rotation();  // held since this pose
  using solve::testing::make;
  p.subgoal_constraints = {
      make("along_seam",
           [seam](const Eigen::Vector3d&, const Eigen::MatrixXd& kp) {
             Eigen::Vector3d d = (kp.row(0) - kp.row(2)).transpose();
             d.z() = 0;
             const double c = d.dot(seam) / (d.norm() * seam.norm());
             return 1 - c * c;
           }),
      make("level", [](const Eigen::Vector3d&, const Eigen::MatrixXd& kp) { return std::abs(kp(0, 2) - kp(1, 2)); }),
      make("middle_at", [target](const Eigen::Vector3d&, const Eigen::MatrixXd& kp) {
        Eigen::Vector3d m = 0.5 * (kp.row(0) + kp.row(2)).transpose();
        m.z() = kp(0, 2);
        return (m - target).norm();
      })};
  return p;
}

// That problem turned 100° (or 80°, the constraint is sign-blind) from the start, on an arm that reaches it.
struct TapeCarry {
  ToyArm arm{{-0.7, 0.0, 0.685}, 2.0};
  SubgoalProblem problem = tape_carry_problem({std::cos(1.75), std::sin(1.75), 0}, {-0.25, 0.10, 0.85});
  TapeCarry() { problem.ik = &arm; }
  TapeCarry(const TapeCarry&) = delete;  // problem.ik points at arm
};

double tilt_deg(const SubgoalResult& r, const SubgoalProblem& p) {  // the held object's tilt at the solution
  const Eigen::Vector3d up = r.pose.rotation() * p.grasp_rotation->transpose() * Eigen::Vector3d::UnitZ();
  return std::acos(std::clamp(up.z(), -1.0, 1.0)) * 180 / M_PI;
}

}  // namespace

// A carried object turned 80-100° about the vertical stays level with the held-tilt term; the reference's terms
// (the rotation from the current hand) trade part of the yaw for a roll, because the program's direction runs to
// a point off the strip's axis.
TEST(SubgoalSolver, ACarriedObjectTurnsAboutTheVerticalAndStaysLevel) {
  const TapeCarry tape;
  const SubgoalProblem& p = tape.problem;
  SubgoalSolver project;
  const SubgoalResult r = project.solve(p, true);
  EXPECT_TRUE(r.feasible) << r.reason;
  EXPECT_LT(tilt_deg(r, p), 1.0);
  SubgoalSolverConfig reference_terms;
  reference_terms.held_tilt_weight = 0;
  SubgoalSolver without(reference_terms);
  const SubgoalResult w = without.solve(p, true);
  EXPECT_GT(tilt_deg(w, p), 5.0) << "the comparison shows nothing: the rotation prior did not roll the object";
}

// A solution that misses the tolerance of a constraint with zero slope at its optimum (1 − cos²), held off it by
// the other terms, is refined into a feasible one; without the refinement it stays infeasible.
TEST(SubgoalSolver, AnInfeasibleSolutionIsRefinedOntoItsFlatConstraints) {
  const TapeCarry tape;
  const SubgoalProblem& p = tape.problem;
  SubgoalSolverConfig off;
  off.refine_constraint_factor = 1;
  off.init_pose_weight = 20;  // a strong pull back to the current pose, against the 1 − cos² constraint
  SubgoalSolver plain(off);
  const SubgoalResult a = plain.solve(p, true);
  ASSERT_FALSE(a.feasible) << "the problem is not hard enough to show the refinement";
  EXPECT_NE(a.reason.find("along_seam"), std::string::npos) << a.reason;
  SubgoalSolverConfig on = off;
  on.refine_constraint_factor = SubgoalSolverConfig{}.refine_constraint_factor;
  SubgoalSolver refined(on);
  const SubgoalResult b = refined.solve(p, true);
  EXPECT_TRUE(b.feasible) << b.reason;
  EXPECT_GT(b.evaluations, a.evaluations);
}

TEST(SubgoalSolver, BadInputGivesBestPoseWithReasonNeverNaN) {
  const scene::Esdf esdf = table_scene();
  SubgoalSolverConfig cfg;
  cfg.annealing.max_evaluations = 1500;
  {  // infeasible: the sub-goal is outside the workspace
    SubgoalProblem p = pen_grasp_problem(esdf);
    p.keypoints.row(1) << 2.0, 0.0, 0.9;
    SubgoalSolver s(cfg);
    const SubgoalResult r = s.solve(p, true);
    EXPECT_FALSE(r.feasible);
    EXPECT_NE(r.reason.find("ee_at_kp1"), std::string::npos) << r.reason;
    EXPECT_TRUE(r.pose.position.allFinite());
    EXPECT_LE(r.evaluations, 1500 + cfg.local.max_evaluations);
  }
  {  // NaN keypoints
    SubgoalProblem p = pen_grasp_problem(esdf);
    p.keypoints(1, 2) = NAN;
    SubgoalSolver s(cfg);
    const SubgoalResult r = s.solve(p, true);
    EXPECT_FALSE(r.feasible);
    EXPECT_NE(r.reason.find("not finite"), std::string::npos) << r.reason;
    EXPECT_TRUE(r.pose.position.allFinite() && std::isfinite(r.cost.total));
  }
  {  // a domain error inside a constraint (arccos of 1.0000001 → NaN)
    SubgoalProblem p = pen_grasp_problem(esdf);
    p.subgoal_constraints.push_back(solve::testing::make(
        "arccos", [](const Eigen::Vector3d&, const Eigen::MatrixXd&) { return std::acos(1.0000001); }));
    SubgoalSolver s(cfg);
    const SubgoalResult r = s.solve(p, true);
    EXPECT_FALSE(r.feasible);
    EXPECT_NE(r.reason.find("arccos"), std::string::npos) << r.reason;
    EXPECT_TRUE(std::isfinite(r.cost.total));
    EXPECT_EQ(r.cost.subgoal_constraints,
              200 * (cfg.nonfinite_penalty + (r.pose.position - p.keypoints.row(1).transpose()).norm()));
  }
  {  // no constraints at all: stays near the current pose, feasible
    SubgoalProblem p = pen_grasp_problem(esdf);
    p.subgoal_constraints.clear();
    p.grasp_stage = false;
    SubgoalSolver s(cfg);
    const SubgoalResult r = s.solve(p, true);
    EXPECT_TRUE(r.feasible) << r.reason;
    EXPECT_LT((r.pose.position - p.ee_pose.position).norm(), 1e-3);
  }
  {  // a non-finite current pose
    SubgoalProblem p = pen_grasp_problem(esdf);
    p.ee_pose.position.x() = NAN;
    SubgoalSolver s(cfg);
    const SubgoalResult r = s.solve(p, true);
    EXPECT_FALSE(r.feasible);
    EXPECT_NE(r.reason.find("end-effector"), std::string::npos);
  }
}
