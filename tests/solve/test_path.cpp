#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include "helpers.hpp"
#include "solve/path.hpp"

using namespace rekep;
using namespace rekep::solve;

namespace {

scene::Esdf ball_scene() {  // table at z = 0.685 and a ball between start and goal
  const auto spec = scene::GridSpec::covering({-0.45, -0.75, 0.6}, {0.10, 0.60, 1.2}, 0.01);
  return scene::Esdf::from_function(spec, [](const Eigen::Vector3d& p) {
    return std::max(0.685 - p.z(), 0.08 - (p - Eigen::Vector3d(-0.25, 0.0, 0.9)).norm());
  });
}

PathProblem carry_problem(const scene::Esdf& esdf) {
  PathProblem p;
  p.start.position = {-0.3, -0.3, 0.95};
  p.start.orientation = math::euler_xyz_to_quat({M_PI, 0.1, 0.2});
  p.goal.position = {-0.25, 0.3, 0.9};
  p.goal.orientation = math::euler_xyz_to_quat({M_PI - 0.3, -0.2, 1.1});
  p.joints = Eigen::VectorXd::Zero(4);
  p.keypoints.resize(3, 3);
  p.keypoints << -0.3, -0.3, 0.85, -0.3, -0.3, 0.80, -0.25, 0.3, 0.7;  // 0, 1: a held pen below the gripper
  p.movable = {true, true, false};
  // "The pen stays upright within 0.2" along the path: a constraint on moved keypoints.
  p.path_constraints = {solve::testing::make("upright", [](const Eigen::Vector3d&, const Eigen::MatrixXd& kp) {
    const Eigen::Vector3d axis = (kp.row(1) - kp.row(0)).transpose();
    return axis.normalized().cross(Eigen::Vector3d::UnitZ()).norm() - 0.6;
  })};
  p.esdf = &esdf;
  p.collision_points.resize(8, 3);
  for (int i = 0; i < 8; ++i)
    p.collision_points.row(i) =
        p.start.position.transpose() + 0.03 * Eigen::RowVector3d(std::cos(i), std::sin(i), (i % 3) - 1.0);
  return p;
}

}  // namespace

TEST(PathObjective, GradientMatchesCentralDifferencesForEveryTerm) {
  const scene::Esdf esdf = ball_scene();
  PathProblem p = carry_problem(esdf);
  PathSolverConfig cfg;
  cfg.collision_margin = 0.3;
  cfg.table_clearance_weight = 2.0;
  cfg.table_clearance = 0.3;
  cfg.table_z = 0.685;
  cfg.consistency_weight = 3.0;
  const std::vector<math::Vec3> previous{{-0.3, -0.2, 1.0}, {-0.35, 0.0, 1.05}, {-0.3, 0.2, 0.95}};
  cfg.self_collision_weight = 2.0;  // the other arm's path crosses this one's straight line
  cfg.self_collision_margin = 0.25;
  for (int i = 0; i <= 10; ++i) p.other_arm_path.push_back({-0.5 + 0.05 * i, 0.05, 0.92});
  // The collision term as the reference's, and forgiving the ends' clearance (the table's points are within the
  // margin at both ends).
  for (bool forgive : {false, true}) {
    cfg.forgive_end_clearance = forgive;
    PathObjective obj(p, cfg, 3, &previous);
    int self_active = 0;
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> u(-0.8, 0.8);
    int checked = 0;
    for (int trial = 0; trial < 15; ++trial) {
      Eigen::VectorXd x(18);
      for (int i = 0; i < 18; ++i) x[i] = u(rng) * ((i % 6) == 4 ? 0.7 : 1.0);
      Eigen::VectorXd g(18);
      PathCost c;
      obj.evaluate(x.data(), g.data(), &c);
      EXPECT_GT(c.length, 0);
      self_active += c.self_collision > 0;
      auto fd = [&](int i, double h) {
        Eigen::VectorXd a = x, b = x;
        a[i] += h;
        b[i] -= h;
        return (obj.evaluate(a.data(), nullptr) - obj.evaluate(b.data(), nullptr)) / (2 * h);
      };
      const double f0 = obj.evaluate(x.data(), nullptr);
      auto one_sided = [&](int i, double h) {  // (f(x + h) − f(x)) / h
        Eigen::VectorXd a = x;
        a[i] += h;
        return (obj.evaluate(a.data(), nullptr) - f0) / h;
      };
      for (int i = 0; i < 18; ++i) {
        const double f1 = fd(i, 1e-6), f2 = fd(i, 2e-6);
        // A kink (sample count, max(0, ·), voxel face, a level's max): the central differences disagree, or,
        // with the kink within a step of x, the slopes on its two sides do.
        if (std::fabs(f1 - f2) > 1e-5 * (1 + std::fabs(f1))) continue;
        if (std::fabs(one_sided(i, 1e-6) - one_sided(i, -1e-6)) > 1e-4 * (1 + std::fabs(f1))) continue;
        EXPECT_NEAR(g[i], f1, 3e-4 * (1 + std::fabs(f1)))
            << "trial " << trial << " var " << i << " forgive " << forgive;
        ++checked;
      }
    }
    EXPECT_GT(checked, 150) << forgive;
    EXPECT_GT(self_active, 5);
  }
}

TEST(PathObjective, DenseSamplesAndLengthFollowTheReference) {
  const scene::Esdf esdf = ball_scene();
  PathProblem p = carry_problem(esdf);
  p.esdf = nullptr;
  p.path_constraints.clear();
  PathSolverConfig cfg;
  PathObjective obj(p, cfg, 1);
  // One intermediate pose at the midpoint: the length is that of the straight line.
  const math::Pose mid = math::interpolate(p.start, p.goal, 0.5);
  const Eigen::VectorXd x = obj.normalise(mid);
  PathCost c;
  obj.evaluate(x.data(), nullptr, &c);
  const double dist = (p.goal.position - p.start.position).norm();
  const double ang = math::rotation_distance(p.start.orientation, p.goal.orientation);
  EXPECT_NEAR(c.length, 4.0 * (dist + ang), 1e-6);
  const int per_segment = std::max({int(std::ceil(dist / 2 / 0.02)), int(std::ceil(ang / 2 / 0.10)), 2});
  EXPECT_EQ(c.samples, 2 * per_segment);
}

TEST(PathSolver, AvoidsTheObstacleKeepsConstraintsAndWarmStarts) {
  const scene::Esdf esdf = ball_scene();
  PathProblem p = carry_problem(esdf);
  PathSolver solver;
  const int n = std::clamp(math::linear_interpolation_steps(p.start, p.goal, 0.20, 0.78), 3, 6);
  EXPECT_EQ(solver.control_points(p.start, p.goal), n);
  const PathResult first = solver.solve(p, true);
  EXPECT_TRUE(first.feasible) << first.reason;
  EXPECT_TRUE(first.global);
  ASSERT_EQ(first.control.size(), std::size_t(n));
  EXPECT_EQ(first.evaluations, 5000);
  // The executed path starts and ends at start and goal.
  EXPECT_LT((first.path.front().position - p.start.position).norm(), 1e-9);
  EXPECT_LT((first.path.back().position - p.goal.position).norm(), 1e-9);
  EXPECT_LT(first.path.back().orientation.angularDistance(p.goal.orientation), 1e-9);
  // The ball (radius 8 cm at (-0.25, 0, 0.9)) is cleared by the gripper's origin.
  for (const math::Pose& q : first.path) EXPECT_GT((q.position - Eigen::Vector3d(-0.25, 0.0, 0.9)).norm(), 0.08);
  const PathResult warm = solver.solve(p, false);
  EXPECT_FALSE(warm.global);
  EXPECT_TRUE(warm.feasible) << warm.reason;
  EXPECT_LE(warm.cost.total, first.cost.total + 1e-9);
  EXPECT_LT(warm.evaluations, 200);
}

// The loop re-plans after a few actions, from a pose part-way along the last path. The warm start must not lead
// back to where the last path began: the reference's keeps the last n control poses, so while the pose count is
// the same it starts from poses the arm has passed (tape_box seeds 2 and 17 went back and forth for 300 s, each
// re-plan's SLSQP staying near such a start). The warm starts themselves, with SLSQP given one evaluation.
TEST(PathSolver, AWarmStartFromPartWayAlongBeginsAheadOfTheArm) {
  const scene::Esdf esdf = ball_scene();
  const PathProblem p = carry_problem(esdf);
  for (const WarmStart w : {WarmStart::shift, WarmStart::reference}) {
    PathSolverConfig cfg;
    cfg.warm_start = w;
    cfg.opt_pos_step_size = 0.05;  // the pose count stays at its upper clip (6) as the start moves along
    cfg.local.max_evaluations = 1;
    PathSolver solver(cfg);
    const PathResult first = solver.solve(p, true);
    ASSERT_TRUE(first.feasible) << first.reason;
    // Arc length (m) along the first solution's control polyline of the point on it nearest q.
    const auto arc = [&](const Eigen::Vector3d& q) {
      double best = INFINITY, at = 0, run = 0;
      for (std::size_t j = 0; j + 1 < first.control.size(); ++j) {
        const Eigen::Vector3d a = first.control[j].position, ab = first.control[j + 1].position - a;
        const double t = std::clamp((q - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        if ((a + t * ab - q).norm() < best) best = (a + t * ab - q).norm(), at = run + t * ab.norm();
        run += ab.norm();
      }
      return at;
    };
    // The new start: on the first path 2 cm past its first intermediate pose, the held pen moved with the hand.
    const double s0 = arc(first.control[1].position) + 0.02;
    std::size_t k = 1;
    while (k + 1 < first.path.size() && arc(first.path[k].position) < s0) ++k;
    PathProblem later = p;
    later.start = first.path[k];
    const Eigen::Vector3d moved = later.start.position - p.start.position;
    for (int i = 0; i < 2; ++i) later.keypoints.row(i) += moved.transpose();
    later.collision_points.rowwise() += moved.transpose();
    ASSERT_EQ(solver.control_points(later.start, later.goal), solver.control_points(p.start, p.goal));
    const PathResult warm = solver.solve(later, false);
    ASSERT_FALSE(warm.global);
    ASSERT_EQ(warm.control.size(), first.control.size());
    const double behind = arc(later.start.position) - arc(warm.control[1].position);  // m
    if (w == WarmStart::shift) {
      EXPECT_LT(behind, 1e-6);
      for (std::size_t j = 2; j + 1 < warm.control.size(); ++j)
        EXPECT_GT(arc(warm.control[j].position), arc(warm.control[j - 1].position));
    } else {
      EXPECT_GT(behind, 0.01) << "the reference's warm start begins ahead (this test's premise)";
    }
  }
}

TEST(PathSolver, SecondArmsPathKeepsTheMarginFromTheFirstArmsPath) {
  // No scene, no constraints: alone, the path is the straight line start → goal, through the middle of the
  // other arm's path (a line across it, 1 cm below). With it, every executed sample keeps ~the margin away.
  PathProblem p;
  p.start.position = {-0.2, -0.3, 0.95};
  p.goal.position = {-0.2, 0.3, 0.95};
  p.start.orientation = p.goal.orientation = math::euler_xyz_to_quat({M_PI, 0.0, 0.0});
  p.joints = Eigen::VectorXd::Zero(7);
  for (int i = 0; i <= 40; ++i) p.other_arm_path.push_back({-0.4 + 0.01 * i, 0.0, 0.94});
  auto closest = [&](const PathResult& r) {
    double d = INFINITY;
    for (const math::Pose& s : r.path)
      for (const math::Vec3& q : p.other_arm_path) d = std::min(d, (s.position - q).norm());
    return d;
  };
  PathSolverConfig cfg;
  cfg.annealing.max_evaluations = 3000;
  cfg.opt_pos_step_size = 0.12;  // 4 intermediate poses: room to go round
  cfg.self_collision_weight = 0.0;
  const PathResult alone = PathSolver(cfg).solve(p, true);
  EXPECT_LT(closest(alone), 0.05);
  cfg.self_collision_weight = 1.0;
  PathSolver solver(cfg);
  const PathResult first = solver.solve(p, true);
  EXPECT_TRUE(first.feasible) << first.reason;
  EXPECT_GT(closest(first), 0.8 * cfg.self_collision_margin);
  EXPECT_LT(first.cost.self_collision, 0.05);
  const PathResult warm = solver.solve(p, false);
  EXPECT_GT(closest(warm), 0.8 * cfg.self_collision_margin);
  EXPECT_LE(warm.cost.total, first.cost.total + 1e-9);
}

TEST(PathSolver, TwoArmsPathsThatCrossAloneKeepApartWhenSolvedTogether) {
  // No scene, no constraints: arm 0 goes along y, arm 1 along x, the two straight lines crossing at
  // (-0.2, 0, 0.95). Solved one at a time without the other, each path is its straight line and the two meet;
  // solved together (solve_paths_together), every sample of one keeps about the margin from every sample of the
  // other. The distances are computed here from the executed paths, sample against sample.
  std::array<PathProblem, 2> p;
  p[0].start.position = {-0.2, -0.3, 0.95};
  p[0].goal.position = {-0.2, 0.3, 0.95};
  p[1].start.position = {-0.42, 0.0, 0.93};  // 2 cm lower: exactly coplanar lines give no side to go round by
  p[1].goal.position = {0.02, 0.0, 0.93};
  for (PathProblem& q : p) {
    q.start.orientation = q.goal.orientation = math::euler_xyz_to_quat({M_PI, 0.0, 0.0});
    q.joints = Eigen::VectorXd::Zero(7);
  }
  const auto positions = [](const PathProblem& q, const PathResult& r) {
    std::vector<math::Vec3> out{q.start.position};
    for (const math::Pose& s : r.path) out.push_back(s.position);
    return out;
  };
  const auto closest = [&](const std::array<PathResult, 2>& r) {
    double d = INFINITY;
    for (const math::Vec3& a : positions(p[0], r[0]))
      for (const math::Vec3& b : positions(p[1], r[1])) d = std::min(d, (a - b).norm());
    return d;
  };
  PathSolverConfig cfg;
  cfg.annealing.max_evaluations = 3000;
  cfg.opt_pos_step_size = 0.12;  // 4 intermediate poses: room to go round
  {
    PathSolver s0(cfg), s1(cfg);  // alone: neither knows the other's path
    const std::array<PathResult, 2> alone{s0.solve(p[0], true), s1.solve(p[1], true)};
    EXPECT_TRUE(alone[0].feasible && alone[1].feasible);
    EXPECT_LT(closest(alone), 0.5 * cfg.self_collision_margin);  // 2 cm apart where they cross
  }
  PathSolver s0(cfg), s1(cfg);
  const BimanualPathResult together = solve_paths_together({&s0, &s1}, p, true);
  const std::array<PathResult, 2> r{together.arms[0], together.arms[1]};
  EXPECT_TRUE(r[0].feasible) << r[0].reason;
  EXPECT_TRUE(r[1].feasible) << r[1].reason;
  EXPECT_GE(together.solves, 2);
  EXPECT_LE(together.solves, 2 * cfg.bimanual_rounds);
  const double d = closest(r);
  EXPECT_GT(d, 0.8 * cfg.self_collision_margin);
  EXPECT_NEAR(together.min_distance, d, 1e-9);
  // Each path still goes where it must.
  for (int a = 0; a < 2; ++a) {
    EXPECT_LT((r[a].path.front().position - p[a].start.position).norm(), 1e-9);
    EXPECT_LT((r[a].path.back().position - p[a].goal.position).norm(), 1e-9);
  }
  // Re-planned from there (warm starts), they stay apart.
  const BimanualPathResult warm = solve_paths_together({&s0, &s1}, p, false);
  EXPECT_FALSE(warm.arms[0].global || warm.arms[1].global);
  EXPECT_GT(closest({warm.arms[0], warm.arms[1]}), 0.8 * cfg.self_collision_margin);
}

TEST(PathSolver, BadInputReportsAReason) {
  const scene::Esdf esdf = ball_scene();
  PathSolverConfig cfg;
  cfg.annealing.max_evaluations = 500;
  {
    PathProblem p = carry_problem(esdf);
    p.goal.position.y() = NAN;
    const PathResult r = PathSolver(cfg).solve(p, true);
    EXPECT_FALSE(r.feasible);
    EXPECT_NE(r.reason.find("goal"), std::string::npos);
  }
  {
    PathProblem p = carry_problem(esdf);
    p.path_constraints.push_back(solve::testing::make(
        "domain", [](const Eigen::Vector3d&, const Eigen::MatrixXd&) { return std::acos(1.0000001); }));
    const PathResult r = PathSolver(cfg).solve(p, true);
    EXPECT_FALSE(r.feasible);
    EXPECT_NE(r.reason.find("domain"), std::string::npos) << r.reason;
    EXPECT_TRUE(std::isfinite(r.cost.total));
    for (const math::Pose& q : r.path) EXPECT_TRUE(q.position.allFinite());
  }
}

TEST(PathSolver, PolylineExecutionFollowsTheCheckedSegmentsAtTheirSteps) {
  // path_solver.executed_path: the reference's number of samples, and between them via poses on the lerp/slerp
  // segments the objective checked, at most its checking steps apart; `spline` leaves them empty.
  const scene::Esdf esdf = ball_scene();
  const PathProblem p = carry_problem(esdf);
  PathSolverConfig cfg;
  const PathResult reference = PathSolver(cfg).solve(p, true);
  EXPECT_EQ(reference.via.size(), reference.path.size());
  for (const auto& v : reference.via) EXPECT_TRUE(v.empty());
  cfg.executed_path = ExecutedPath::polyline;
  const PathResult r = PathSolver(cfg).solve(p, true);
  ASSERT_EQ(r.via.size(), r.path.size());
  EXPECT_EQ(r.path.size(), std::size_t(math::linear_interpolation_steps(p.start, p.goal, 0.05, 0.34)));
  EXPECT_TRUE(r.via.front().empty());
  EXPECT_LT((r.path.back().position - p.goal.position).norm(), 1e-9);
  std::vector<math::Pose> chain{r.path.front()};
  for (std::size_t i = 1; i < r.path.size(); ++i) {
    chain.insert(chain.end(), r.via[i].begin(), r.via[i].end());
    chain.push_back(r.path[i]);
  }
  // The poses passed are the objective's own dense samples (each segment's junction once), in order.
  PathObjective obj(p, cfg, int(r.control.size()) - 2);
  std::vector<Eigen::Vector3d> dense;
  for (const Eigen::Vector3d& q : obj.dense_positions(r.x.data()))
    if (dense.empty() || (q - dense.back()).norm() > 1e-12) dense.push_back(q);
  ASSERT_EQ(chain.size(), dense.size());
  for (std::size_t i = 0; i < chain.size(); ++i) EXPECT_LT((chain[i].position - dense[i]).norm(), 1e-9) << i;
  // Consecutive ones at most twice the checking step apart (⌈Δp / step⌉ samples a segment, both ends included).
  for (std::size_t i = 1; i < chain.size(); ++i)
    EXPECT_LE((chain[i].position - chain[i - 1].position).norm(), 2 * cfg.opt_interpolate_pos_step_size + 1e-9);
}

TEST(PathObjective, PenetrationTermChargesPointsNearTheScene) {
  // path_solver.penetration_weight: 0 (the reference) adds nothing; on, it charges the samples whose collision
  // points come within the clearance of the ball, and a path kept away from it pays nothing.
  const scene::Esdf esdf = ball_scene();
  PathProblem p = carry_problem(esdf);
  PathSolverConfig cfg;
  PathObjective off(p, cfg, 1);
  Eigen::VectorXd x = off.normalise(math::interpolate(p.start, p.goal, 0.5));  // through the ball
  PathCost c;
  off.evaluate(x.data(), nullptr, &c);
  EXPECT_EQ(c.penetration, 0.0);
  cfg.penetration_weight = 100;
  PathObjective on(p, cfg, 1);
  on.evaluate(x.data(), nullptr, &c);
  EXPECT_GT(c.penetration, 0.0);
  math::Pose high = math::interpolate(p.start, p.goal, 0.5);
  high.position.z() = 1.15;  // over the ball (top at 0.98)
  const Eigen::VectorXd y = on.normalise(high);
  PathCost h;
  on.evaluate(y.data(), nullptr, &h);
  EXPECT_LT(h.penetration, c.penetration);
}

TEST(PathObjective, ForgivingEndClearanceLeavesAMotionInPlaceNearTheSceneWhereItIs) {
  // path_solver.forgive_end_clearance: a hand turning in place 7.5 cm over the table (a held teapot tilted over a
  // cup). The reference's term (false) pays the 0.20 m margin at every sample and pays less for lifting the motion
  // off the table; this one pays less for the motion, and lifting gains it less. With both ends beyond the margin it is
  // the reference's term to the bit.
  const auto spec = scene::GridSpec::covering({-0.45, -0.75, 0.6}, {0.10, 0.60, 1.2}, 0.01);
  const scene::Esdf table = scene::Esdf::from_function(spec, [](const Eigen::Vector3d& p) { return 0.685 - p.z(); });
  PathProblem p = carry_problem(table);
  p.path_constraints.clear();
  p.start.position = p.goal.position = {-0.2, 0.0, 0.76};
  p.start.orientation = math::euler_xyz_to_quat({M_PI, 0.0, 0.0});
  p.goal.orientation = math::euler_xyz_to_quat({M_PI, 1.0, 0.0});  // turned 57° about y
  auto place_points = [&] {
    for (int i = 0; i < 8; ++i)
      p.collision_points.row(i) =
          p.start.position.transpose() +
          Eigen::RowVector3d(0.03 * std::cos(i) + (i == 0 ? 0.10 : 0.0), 0.03 * std::sin(i), 0.03 * ((i % 3) - 1.0));
  };
  place_points();
  PathSolverConfig on, off;
  on.forgive_end_clearance = true;
  ASSERT_FALSE(off.forgive_end_clearance);  // the default
  auto collision = [&](const PathSolverConfig& cfg, double lift) {
    PathObjective obj(p, cfg, 1);
    math::Pose mid = math::interpolate(p.start, p.goal, 0.5);
    mid.position.z() += lift;
    const Eigen::VectorXd x = obj.normalise(mid);
    PathCost c;
    obj.evaluate(x.data(), nullptr, &c);
    return c.collision;
  };
  const double off_in_place = collision(off, 0.0), on_in_place = collision(on, 0.0);
  EXPECT_GT(off_in_place, 0.5);
  EXPECT_LT(on_in_place, 0.25 * off_in_place);
  const double off_gain = off_in_place - collision(off, 0.10), on_gain = on_in_place - collision(on, 0.10);
  EXPECT_GT(off_gain, 0.2);
  EXPECT_LT(on_gain, 0.5 * off_gain);
  EXPECT_GT(collision(on, -0.04), on_in_place + 0.05);  // 4 cm nearer the table still pays
  // Ends 0.40 m over the table, every point beyond the margin: the reference's term to the bit, over and near the
  // table.
  p.start.position = p.goal.position = {-0.2, 0.0, 1.1};
  place_points();
  for (double lift : {0.0, -0.3, -0.38}) EXPECT_EQ(collision(on, lift), collision(off, lift)) << lift;
  EXPECT_GT(collision(on, -0.38), 0.5);
}
