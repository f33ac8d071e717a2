// agent::free_descent, the straight descent before a release (main.release_descent): how far points can move
// down over an ESDF while keeping a clearance, on a synthetic scene (a table top and a block on it); and the
// physics it answers: the pen let go low in its holder stands, let go high it tips over against the wall.
#include <gtest/gtest.h>

#include <cmath>

#include "agent/agent.hpp"
#include "sim/mujoco_env.hpp"

namespace rekep::agent {
namespace {

// A 1 cm grid over x, y in [0, 0.4], z in [0.70, 1.20]: the table top at z = 0.70 (inside below) and a block of
// half size 5 cm centred at (0.3, 0.2, 0.75), standing on it; distances positive inside, as the ESDF's.
scene::Esdf table_and_block() {
  const scene::GridSpec g = scene::GridSpec::covering({0, 0, 0.70}, {0.4, 0.4, 1.20}, 0.01);
  return scene::Esdf::from_function(g, [](const Eigen::Vector3d& p) {
    const double table = 0.70 - p.z();
    const Eigen::Vector3d q = (p - Eigen::Vector3d(0.3, 0.2, 0.75)).cwiseAbs() - Eigen::Vector3d::Constant(0.05);
    const double block = q.maxCoeff() > 0 ? -q.cwiseMax(0.0).norm() : -q.maxCoeff();
    return std::max(table, block);
  });
}

math::Points3 points(std::initializer_list<Eigen::Vector3d> ps) {
  math::Points3 m(ps.size(), 3);
  int i = 0;
  for (const Eigen::Vector3d& p : ps) m.row(i++) = p.transpose();
  return m;
}

TEST(FreeDescent, StopsTheClearanceAboveWhatLiesBelow) {
  const scene::Esdf e = table_and_block();
  // Over bare table: from z = 1.0 down to 0.70 + 0.015 (5 mm steps, the last clear one).
  EXPECT_NEAR(free_descent(e, points({{0.1, 0.1, 1.0}}), 0.5, 0.015, 0.005), 0.285, 0.0051);
  // Over the block (top at 0.80): the lowest point decides.
  EXPECT_NEAR(free_descent(e, points({{0.3, 0.2, 1.0}, {0.3, 0.2, 0.95}}), 0.5, 0.015, 0.005), 0.135, 0.0051);
  // Beside the block, 3 cm from its side: the block's side keeps it above only where closer than the clearance.
  EXPECT_NEAR(free_descent(e, points({{0.3, 0.12, 1.0}}), 0.5, 0.015, 0.005), 0.285, 0.0051);
  EXPECT_NEAR(free_descent(e, points({{0.3, 0.145, 1.0}}), 0.5, 0.015, 0.005), 0.185, 0.0101);
}

TEST(FreeDescent, RespectsTheLimitAndTheGrid) {
  const scene::Esdf e = table_and_block();
  EXPECT_NEAR(free_descent(e, points({{0.1, 0.1, 1.0}}), 0.10, 0.015, 0.005), 0.10, 1e-9);
  // Already within the clearance: no descent.
  EXPECT_EQ(free_descent(e, points({{0.1, 0.1, 0.71}}), 0.5, 0.015, 0.005), 0.0);
  // A point beside the grid (no scene known there) does not block; the others decide.
  EXPECT_NEAR(free_descent(e, points({{0.1, 0.1, 1.0}, {-0.2, 0.1, 1.1}}), 0.5, 0.015, 0.005), 0.285, 0.0051);
  // Below the grid's floor is blocked, whatever the distance field says there.
  const scene::GridSpec g = scene::GridSpec::covering({0, 0, 0.70}, {0.4, 0.4, 1.20}, 0.01);
  const scene::Esdf free_space = scene::Esdf::from_function(g, [](const Eigen::Vector3d&) { return -1.0; });
  EXPECT_NEAR(free_descent(free_space, points({{0.1, 0.1, 0.80}}), 0.5, 0.015, 0.005), 0.10, 0.0051);
  EXPECT_THROW(free_descent(e, points({{0.1, 0.1, 1.0}}), 0.5, 0.015, 0.0), std::invalid_argument);
}

// Tilt (rad) of the pen 2 s after it is let go above the holder's floor: its lower end `height` (m) above the
// floor and `offset` (m) off the holder's axis, its axis tilted by `tilt` (rad) from vertical.
double tilt_after_drop(double height, double offset, double tilt) {
  auto env = sim::make_panda_env(sim::load_task(std::filesystem::path(REKEP_SOURCE_DIR) / "tasks" / "pen"));
  const int pen = env->object_id("pen"), holder = env->object_id("holder");
  const math::Pose h = env->object_pose(holder);
  math::Pose p;
  p.orientation = math::Quat(Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY()));
  const Eigen::Vector3d axis = p.orientation * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d lower_end = h.position + Eigen::Vector3d(offset, 0, 0.008 + height + 0.01 * std::sin(tilt));
  p.position = lower_end + 0.07 * axis;
  env->set_object_pose(pen, p);
  env->sleep(2.0);
  return std::acos(std::abs((env->object_pose(pen).orientation * Eigen::Vector3d::UnitZ()).z()));
}

TEST(PenDrop, StandsWhenLetGoLowAndTipsOverFromHigh) {
  constexpr double kDeg = M_PI / 180;
  // 1 cm off the axis, 2° from vertical: from 1.5 cm it stands; from 10 cm (the program's release height) it
  // tips over and leans on the wall, far beyond the task's 15°.
  EXPECT_LT(tilt_after_drop(0.015, 0.01, 2 * kDeg), 5 * kDeg);
  EXPECT_GT(tilt_after_drop(0.10, 0.01, 2 * kDeg), 15 * kDeg);
}

}  // namespace
}  // namespace rekep::agent
