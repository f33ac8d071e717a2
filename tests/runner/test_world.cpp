// runner::make_world: the arms' IK of a run, built from one configuration. The controller solves under
// env.ik_position_tolerance / env.ik_orientation_tolerance, the planner under section `ik`.
#include <gtest/gtest.h>

#include "robot/panda_ik.hpp"
#include "runner/data_path.hpp"
#include "runner/trial.hpp"
#include "sim/task.hpp"

using rekep::Config;
using rekep::runner::make_world;

namespace {

// One precise action 3 cm straight up from the reset pose; the report of it.
rekep::agent::ActionReport lift_3cm(const Config& cfg) {
  const rekep::sim::Task task = rekep::sim::load_task(rekep::runner::resolve_task_dir("pen"));
  rekep::runner::World w = make_world(task, cfg);
  w.env->reset();
  rekep::agent::Action a;
  a.targets = {w.env->observe().arms[0].ee_pose};
  a.targets[0].position.z() += 0.03;
  a.precise = true;
  return w.env->execute(a);
}

}  // namespace

TEST(World, ThePlannerSolvesWithTheIkSectionAndTheControllerWithTheEnvTolerances) {
  Config cfg;
  cfg.ik.position_tolerance = 0.02;
  cfg.env.ik_position_tolerance = 0.002;
  const rekep::sim::Task task = rekep::sim::load_task(rekep::runner::resolve_task_dir("pen"));
  const rekep::runner::World w = make_world(task, cfg);
  ASSERT_EQ(w.planner_ik.size(), 1u);
  const auto& planner = dynamic_cast<const rekep::robot::PandaIk&>(*w.planner_ik[0]);
  EXPECT_EQ(planner.config().position_tolerance, 0.02);
  EXPECT_EQ(planner.config().orientation_tolerance, cfg.ik.orientation_tolerance);
}

TEST(World, TheEnvIkTolerancesChangeTheController) {
  // Default (1 mm, 0.005 rad): the controller's IK follows the 5 mm interpolation steps and the arm arrives.
  const rekep::agent::ActionReport tight = lift_3cm(Config{});
  EXPECT_TRUE(tight.reached) << tight.message;
  EXPECT_LT(tight.position_error, 0.005);
  // 5 cm: every step's target lies within the tolerance of the joints the arm already holds, so the IK answers
  // with them and the arm never moves.
  Config loose;
  loose.env.ik_position_tolerance = 0.05;
  loose.env.ik_orientation_tolerance = 0.2;
  const rekep::agent::ActionReport r = lift_3cm(loose);
  EXPECT_FALSE(r.reached);
  EXPECT_GT(r.position_error, 0.025);
}
