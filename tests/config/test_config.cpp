#include <gtest/gtest.h>

#include "config/config.hpp"
#include "config/yaml_io.hpp"

using rekep::Config;
namespace cfg = rekep::config;

TEST(Config, DefaultsAreTheReferenceValues) {
  const Config c;
  EXPECT_DOUBLE_EQ(c.main.interpolate_pos_step_size, 0.05);
  EXPECT_DOUBLE_EQ(c.main.interpolate_rot_step_size, 0.34);
  EXPECT_DOUBLE_EQ(c.main.grasp_depth, 0.10);
  EXPECT_DOUBLE_EQ(c.main.constraint_tolerance, 0.10);
  EXPECT_EQ(c.main.action_steps_per_iter, 5);
  EXPECT_DOUBLE_EQ(c.main.bounds_min.z(), 0.698);
}

TEST(Config, DumpLoadsBackToTheSameBytes) {
  Config c;
  c.main.grasp_depth = 0.123456789012345;
  c.main.bounds_max = {0.1, 0.2, 1e-7};
  c.main.stage_advance = rekep::agent::StageAdvance::near_subgoal;
  const std::string once = cfg::dump_yaml(c);
  const Config back = cfg::load_yaml(once, "dump");
  EXPECT_EQ(back.main.grasp_depth, c.main.grasp_depth);
  EXPECT_EQ(back.main.bounds_max, c.main.bounds_max);
  EXPECT_EQ(back.main.stage_advance, c.main.stage_advance);
  EXPECT_EQ(cfg::dump_yaml(back), once);
}

TEST(Config, PartialFileKeepsOtherDefaults) {
  const Config c = cfg::load_yaml("main:\n  grasp_depth: 0.2\n", "t.yaml");
  EXPECT_DOUBLE_EQ(c.main.grasp_depth, 0.2);
  EXPECT_DOUBLE_EQ(c.main.constraint_tolerance, 0.10);
}

TEST(Config, LayersGoOverTheirBase) {
  // defaults < a task's section < the user's file: each layer changes only the keys it names.
  const Config task = cfg::load_yaml("keypoint_proposer:\n  min_dist_bt_keypoints: 0.04\nmain:\n  grasp_depth: 0.2\n",
                                     "task.yaml");
  const Config user = cfg::load_yaml("main:\n  grasp_depth: 0.05\n", "user.yaml", task);
  EXPECT_DOUBLE_EQ(user.main.grasp_depth, 0.05);
  EXPECT_DOUBLE_EQ(user.keypoint_proposer.min_dist_bt_keypoints, 0.04);
  EXPECT_DOUBLE_EQ(user.main.constraint_tolerance, 0.10);
}

TEST(Config, AnOptionalFileGoesOverItsBaseOnlyWhenGiven) {
  const Config task = cfg::load_yaml("main:\n  grasp_depth: 0.2\n", "task.yaml");
  EXPECT_DOUBLE_EQ(cfg::load_file_if_given("", task).main.grasp_depth, 0.2);  // no --config: the base as it is
  const Config fast = cfg::load_file_if_given(REKEP_SOURCE_DIR "/configs/fast-replanning.yaml", task);
  EXPECT_EQ(fast.subgoal_solver.annealing.max_evaluations, 1000);
  EXPECT_DOUBLE_EQ(fast.main.grasp_depth, 0.2);
  EXPECT_THROW(cfg::load_file_if_given("/nonexistent/rekep.yaml"), cfg::ConfigError);
}

TEST(Config, ShippedPresetsLoadAndSayWhatTheyChange) {
  // configs/fast-replanning.yaml (README "Command line"): smaller annealing budgets, no sub-goal polish.
  const Config fast = cfg::load_file(REKEP_SOURCE_DIR "/configs/fast-replanning.yaml");
  const Config defaults;
  EXPECT_EQ(fast.subgoal_solver.annealing.max_evaluations, 1000);
  EXPECT_EQ(fast.path_solver.annealing.max_evaluations, 1000);
  EXPECT_EQ(fast.subgoal_solver.polish.max_evaluations, 0);
  // Everything else stays the defaults.
  auto budgets_back = [&](Config c) {
    c.subgoal_solver.annealing.max_evaluations = defaults.subgoal_solver.annealing.max_evaluations;
    c.path_solver.annealing.max_evaluations = defaults.path_solver.annealing.max_evaluations;
    c.subgoal_solver.polish.max_evaluations = defaults.subgoal_solver.polish.max_evaluations;
    return c;
  };
  EXPECT_EQ(cfg::dump_yaml(budgets_back(fast)), cfg::dump_yaml(defaults));
  // configs/replan-50hz.yaml: smaller budgets, no polish, the paper's 30 collision points, closed-form IK restarts.
  const Config hz = cfg::load_file(REKEP_SOURCE_DIR "/configs/replan-50hz.yaml");
  EXPECT_EQ(hz.subgoal_solver.annealing.max_evaluations, 1000);
  EXPECT_EQ(hz.subgoal_solver.polish.max_evaluations, 0);
  EXPECT_EQ(hz.path_solver.annealing.max_evaluations, 500);
  EXPECT_EQ(hz.subgoal_solver.max_collision_points, 30);
  EXPECT_EQ(hz.path_solver.max_collision_points, 30);
  EXPECT_TRUE(hz.ik.closed_form_reachability);
  Config back = budgets_back(hz);
  back.subgoal_solver.max_collision_points = defaults.subgoal_solver.max_collision_points;
  back.path_solver.max_collision_points = defaults.path_solver.max_collision_points;
  back.ik.closed_form_reachability = defaults.ik.closed_form_reachability;
  EXPECT_EQ(cfg::dump_yaml(back), cfg::dump_yaml(defaults));
}

TEST(Config, UnknownKeyIsAnErrorNamingIt) {
  try {
    cfg::load_yaml("main:\n  grasp_dept: 0.2\n", "t.yaml");
    FAIL() << "no error";
  } catch (const cfg::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("main.grasp_dept"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("t.yaml"), std::string::npos) << e.what();
  }
  EXPECT_THROW(cfg::load_yaml("mian: {}\n", "t.yaml"), cfg::ConfigError);
}

TEST(Config, WrongTypesAreErrors) {
  EXPECT_THROW(cfg::load_yaml("main:\n  action_steps_per_iter: 2.5\n", "t"), cfg::ConfigError);
  EXPECT_THROW(cfg::load_yaml("main:\n  bounds_min: [1, 2]\n", "t"), cfg::ConfigError);
  EXPECT_THROW(cfg::load_yaml("main:\n  stage_advance: sometimes\n", "t"), cfg::ConfigError);
  EXPECT_THROW(cfg::load_yaml("main: [1, 2]\n", "t"), cfg::ConfigError);
  EXPECT_THROW(cfg::load_yaml("main: {a: [\n", "t"), cfg::ConfigError);
}

TEST(Config, FormatDoubleRoundTrips) {
  for (double x : {0.1, 1.0, -0.0, 1e-300, 5230.0, 2.62, 0.698, 3.141592653589793}) {
    EXPECT_EQ(std::stod(cfg::format_double(x)), x) << cfg::format_double(x);
  }
  EXPECT_EQ(cfg::format_double(5.0), "5.0");
}
