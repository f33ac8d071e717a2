#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>
#include <vector>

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
  c.main.bounds_max = {0.1, 0.2, 1.0000001};  // above bounds_min, as the loader checks
  c.main.stage_advance = rekep::agent::StageAdvance::near_subgoal;
  const std::string once = cfg::dump_yaml(c);
  const Config back = cfg::load_yaml(once, "dump");
  EXPECT_EQ(back.main.grasp_depth, c.main.grasp_depth);
  EXPECT_EQ(back.main.bounds_max, c.main.bounds_max);
  EXPECT_EQ(back.main.stage_advance, c.main.stage_advance);
  EXPECT_EQ(cfg::dump_yaml(back), once);
}

TEST(Config, KeyThatIsNotANameIsAnErrorNotACrash) {
  // Found by fuzz_config: an empty key ("? \n  :") threw yaml-cpp's bad conversion past the loader's checks.
  for (const std::string text : {"? \n  :", "main:\n  ? [a, b]\n  : 1\n"}) {
    try {
      cfg::load_yaml(text, "bad.yaml");
      ADD_FAILURE() << "no error for " << text;
    } catch (const cfg::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.yaml"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("a key must be a name"), std::string::npos) << e.what();
    }
  }
}

TEST(Config, PartialFileKeepsOtherDefaults) {
  const Config c = cfg::load_yaml("main:\n  grasp_depth: 0.2\n", "t.yaml");
  EXPECT_DOUBLE_EQ(c.main.grasp_depth, 0.2);
  EXPECT_DOUBLE_EQ(c.main.constraint_tolerance, 0.10);
}

TEST(Config, LayersGoOverTheirBase) {
  // defaults < a task's section < the user's file: each layer changes only the keys it names.
  const Config task =
      cfg::load_yaml("keypoint_proposer:\n  min_dist_bt_keypoints: 0.04\nmain:\n  grasp_depth: 0.2\n", "task.yaml");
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

// The message of the ConfigError that loading `yaml` throws ("" when it loads).
std::string load_error(const std::string& yaml, const std::string& source = "t.yaml") {
  try {
    cfg::load_yaml(yaml, source);
  } catch (const cfg::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigRanges, DefaultsAndEveryShippedPresetAndTaskSectionPass) {
  EXPECT_NO_THROW(cfg::validate(Config{}));
  EXPECT_EQ(load_error(cfg::dump_yaml(Config{})), "");  // every default, read back through the loader
  int presets = 0, tasks = 0;
  for (const auto& f : std::filesystem::directory_iterator(REKEP_SOURCE_DIR "/configs")) {
    if (f.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(cfg::load_file(f.path().string())) << f.path();
    ++presets;
  }
  for (const auto& d : std::filesystem::directory_iterator(REKEP_SOURCE_DIR "/tasks")) {
    const auto file = d.path() / "task.yaml";
    if (!std::filesystem::exists(file)) continue;
    const YAML::Node section = YAML::LoadFile(file.string())["config"];
    if (!section) continue;
    YAML::Emitter out;
    out << section;
    EXPECT_EQ(load_error(out.c_str(), file.string()), "") << file;
    ++tasks;
  }
  EXPECT_GE(presets, 2);
  EXPECT_GE(tasks, 1);
}

TEST(ConfigRanges, OutOfRangeValuesNameTheKeyTheValueAndTheRange) {
  struct Case {
    std::string yaml, key_and_value, range;
  };
  const std::vector<Case> cases = {
      {"main: {max_iterations: -5}", "main.max_iterations = -5", "[1, inf)"},
      {"main: {action_steps_per_iter: 0}", "main.action_steps_per_iter = 0", "[1, inf)"},
      {"main: {grasp_depth: -0.1}", "main.grasp_depth = -0.1", "[0, inf)"},
      {"main: {sdf_voxel_size: .nan}", "main.sdf_voxel_size = nan", "(0, inf)"},
      {"main: {bounds_max: [0.1, .inf, 1.2]}", "main.bounds_max[1] = inf", "(-inf, inf)"},
      {"ik: {position_tolerance: 0}", "ik.position_tolerance = 0.0", "(0, inf)"},
      {"subgoal_solver: {annealing: {visit: 3.5}}", "subgoal_solver.annealing.visit = 3.5", "(1, 3]"},
      {"subgoal_solver: {annealing: {visit: 1}}", "subgoal_solver.annealing.visit = 1.0", "(1, 3]"},
      {"path_solver: {annealing: {accept: -4}}", "path_solver.annealing.accept = -4.0", "(-10000, -5]"},
      {"path_solver: {annealing: {initial_temp: 0.01}}", "path_solver.annealing.initial_temp = 0.01", "(0.01, 50000]"},
      {"path_solver: {annealing: {restart_temp_ratio: 1}}", "path_solver.annealing.restart_temp_ratio = 1.0", "(0, 1)"},
      {"subgoal_solver: {polish: {max_evaluations: -1}}", "subgoal_solver.polish.max_evaluations = -1", "[0, inf)"},
      {"keypoint_tracker: {min_similarity: 1.5}", "keypoint_tracker.min_similarity = 1.5", "[-1, 1]"},
      {"keypoint_proposer: {max_mask_ratio: 0}", "keypoint_proposer.max_mask_ratio = 0.0", "(0, 1]"},
      {"env: {video_width: 0}", "env.video_width = 0", "[1, inf)"},
      {"constraint_generator: {temperature: 3}", "constraint_generator.temperature = 3.0", "[0, 2]"},
  };
  for (const Case& c : cases) {
    const std::string e = load_error(c.yaml);
    EXPECT_NE(e.find("t.yaml: " + c.key_and_value + " is outside its allowed range " + c.range), std::string::npos)
        << c.yaml << " -> " << e;
  }
  // The ends of the ranges that are closed load.
  EXPECT_EQ(load_error("subgoal_solver: {annealing: {visit: 3, accept: -5, initial_temp: 50000}}"), "");
  EXPECT_EQ(load_error("subgoal_solver: {polish: {max_evaluations: 0}}\nkeypoint_tracker: {min_similarity: -1}"), "");
}

TEST(ConfigRanges, TheErrorGivesTheLineOfTheKeyAndTheFileOfItsLayer) {
  EXPECT_NE(load_error("main:\n  grasp_depth: 0.2\n  max_iterations: -5\n").find("(line 3)"), std::string::npos);
  const Config task = cfg::load_yaml("main:\n  grasp_depth: 0.2\n", "task.yaml");
  try {
    cfg::load_yaml("ik:\n  max_iterations: 0\n", "user.yaml", task);
    FAIL() << "no error";
  } catch (const cfg::ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "user.yaml: ik.max_iterations = 0 is outside its allowed range [1, inf) (line 2)");
  }
}

TEST(ConfigRanges, RulesBetweenFields) {
  EXPECT_NE(load_error("main: {bounds_min: [0, 0, 1], bounds_max: [1, 1, 1]}")
                .find("main.bounds_min = [0.0, 0.0, 1.0] must be below main.bounds_max = [1.0, 1.0, 1.0] in every "
                      "coordinate"),
            std::string::npos);
  EXPECT_NE(load_error("path_solver: {min_control_points: 5, max_control_points: 4}")
                .find("path_solver.min_control_points = 5 must be at most path_solver.max_control_points = 4"),
            std::string::npos);
  EXPECT_EQ(load_error("path_solver: {min_control_points: 4, max_control_points: 4}"), "");
  EXPECT_NE(load_error("features: {input_width: 100}").find("features.input_width = 100 must be 0 or a multiple of 14"),
            std::string::npos);
  EXPECT_EQ(load_error("features: {input_width: 224, input_height: 0}"), "");
  // A config built in code is checked the same way.
  Config c;
  c.subgoal_solver.annealing.max_evaluations = 0;
  EXPECT_THROW(cfg::validate(c), cfg::ConfigError);
}

TEST(ConfigRanges, TheDumpStatesEachRange) {
  const std::string d = cfg::dump_yaml(Config{});
  EXPECT_NE(d.find("max_iterations: 300  # loop iterations after which a run gives up; allowed [1, inf)"),
            std::string::npos)
      << d.substr(0, 2000);
  EXPECT_NE(d.find("visit: 2.62  # visiting distribution parameter; allowed (1, 3]"), std::string::npos);
}
