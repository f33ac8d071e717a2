// The whole of ReKep on the pen-in-holder task in simulation: cached program, annotated keypoints, Algorithm 1,
// the task's success criterion (tasks/pen/task.yaml). The behaviour a user relies on from `rekep run`.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "config/config.hpp"
#include "runner/trial.hpp"

namespace fs = std::filesystem;
using rekep::runner::run_trial;
using rekep::runner::TrialRequest;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("rekep_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

// A quiet run of tasks/<task> into a fresh folder named `name`.
TrialRequest request(const std::string& task, const std::string& name) {
  TrialRequest r;
  r.task = std::string(REKEP_SOURCE_DIR "/tasks/") + task;
  r.out = fresh_dir(name).string();
  r.quiet = true;
  return r;
}

std::vector<nlohmann::json> read_log(const fs::path& dir) {
  std::vector<nlohmann::json> lines;
  std::ifstream in(dir / "log.jsonl");
  for (std::string l; std::getline(in, l);) lines.push_back(nlohmann::json::parse(l));
  return lines;
}

}  // namespace

TEST(ClosedLoop, PenTaskSucceeds) {
  const TrialRequest r = request("pen", "pen");
  const auto s = run_trial(r);
  EXPECT_TRUE(s.completed) << s.failure;
  EXPECT_TRUE(s.success) << s.failure;
  EXPECT_EQ(s.stages_visited, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(s.backtracks, 0);
  // The run folder a user reads: summary, one log line per iteration with planning time, overlay, config.
  std::ifstream sum(fs::path(r.out) / "summary.json");
  const auto j = nlohmann::json::parse(sum);
  EXPECT_EQ(j["success"], s.success);
  EXPECT_TRUE(j.contains("planning_ms_p95"));
  // One line per iteration (plan, backtrack or advance), plus a stage_end line per stage and the end line.
  const auto log = read_log(r.out);
  const auto iterations =
      std::count_if(log.begin(), log.end(), [](const nlohmann::json& l) { return l.contains("iteration"); });
  EXPECT_EQ(iterations, s.iterations);
  EXPECT_EQ(std::count_if(log.begin(), log.end(), [](const nlohmann::json& l) { return l["event"] == "stage_end"; }),
            3);
  EXPECT_EQ(log.back()["event"], "end");
  EXPECT_TRUE(log.front().contains("planning_ms"));
  EXPECT_TRUE(fs::exists(fs::path(r.out) / "overlay.png"));
  EXPECT_TRUE(fs::exists(fs::path(r.out) / "config.yaml"));
  // The page a person looks at, with the criterion's measured values and the program as the run read it.
  std::ifstream page(fs::path(r.out) / "report.html");
  const std::string html((std::istreambuf_iterator<char>(page)), std::istreambuf_iterator<char>());
  EXPECT_NE(html.find("tilt_deg = "), std::string::npos);
  EXPECT_NE(html.find("stage1_subgoal_constraint1"), std::string::npos);
  EXPECT_TRUE(fs::exists(fs::path(r.out) / "program.txt"));
  // The criterion with its limits, the constraint values of every iteration, and a still as each stage begins and
  // at the end (frames/frames.jsonl names them), each inlined in the page.
  EXPECT_NEAR(j["criterion"][0]["limits"]["tilt_deg"]["max"].get<double>(), 15.0, 1e-9);  // task.yaml's max_tilt_deg
  for (const auto& l : log) {
    if (!l.contains("iteration")) continue;
    EXPECT_GE(l["constraints"]["subgoal"].size(), 1u) << l.dump();
  }
  std::vector<std::string> stills;
  std::ifstream index(fs::path(r.out) / "frames/frames.jsonl");
  for (std::string line; std::getline(index, line);) {
    const auto still = nlohmann::json::parse(line);
    stills.push_back(still["at"]);
    EXPECT_GT(fs::file_size(fs::path(r.out) / still["file"].get<std::string>()), 1000u);
  }
  EXPECT_EQ(stills, (std::vector<std::string>{"stage 1", "stage 2", "stage 3", "end"}));
  EXPECT_NE(html.find("data:image/jpeg;base64,"), std::string::npos);
  fs::remove_all(r.out);
}

TEST(ClosedLoop, PenTaskSucceedsWithTheFiftyHertzPreset) {
  // configs/replan-50hz.yaml (README "Command line"): the demo with the preset a user picks for re-planning
  // at 50 Hz still puts the pen in the holder, re-planning after the first iterations with warm solves.
  TrialRequest r = request("pen", "pen_50hz");
  r.config_file = REKEP_SOURCE_DIR "/configs/replan-50hz.yaml";
  const auto s = run_trial(r);
  EXPECT_TRUE(s.success) << s.failure;
  EXPECT_EQ(s.stages_visited, (std::vector<int>{1, 2, 3}));
  const auto log = read_log(r.out);
  int global = 0, warm = 0;
  for (const auto& l : log)
    if (l["event"] == "plan")
      for (const auto& a : l["arms"]) (a["subgoal_global"].get<bool>() ? global : warm) += 1;
  EXPECT_EQ(global, 3);  // one first solve a stage
  EXPECT_GE(warm, 1);
  fs::remove_all(r.out);
}

TEST(ClosedLoop, RecoversWhenThePenIsPulledFromTheGripper) {
  TrialRequest r = request("pen", "pen_disturb");
  r.disturb = true;
  r.disturb_stage = 2;  // the reference's grasp removal: the held pen is put back on the table
  const auto s = run_trial(r);
  EXPECT_GE(s.backtracks, 1);
  // The loop went back to the grasp stage after entering stage 2, and finished.
  const auto& v = s.stages_visited;
  const auto first2 = std::find(v.begin(), v.end(), 2);
  ASSERT_NE(first2, v.end());
  EXPECT_NE(std::find(first2, v.end(), 1), v.end());
  EXPECT_TRUE(s.success) << s.failure;
  bool logged = false;
  for (const auto& line : read_log(r.out)) logged = logged || line["event"] == "backtrack";
  EXPECT_TRUE(logged);
  fs::remove_all(r.out);
}

TEST(ClosedLoop, TheReferencesPenFolderRunsOnTheTasksKeypoints) {
  // The reference's own cached pen query (tests/data/pen-reference-folder): its metadata.json keypoints are
  // world points of the reference's scene, so the run uses the task's annotated keypoints and says so.
  TrialRequest r = request("pen", "pen_reference_folder");
  r.program = REKEP_TEST_DATA "/pen-reference-folder";
  r.seed = 1;
  const auto s = run_trial(r);
  EXPECT_TRUE(s.success) << s.failure;
  const auto log = read_log(r.out);
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log.front()["event"], "keypoints");
  EXPECT_EQ(log.front()["source"], "task");
  EXPECT_EQ(log.front()["folder_distance"].size(), 7u);
  EXPECT_NE(log.front()["notice"].get<std::string>().find("annotated keypoints"), std::string::npos);
  fs::remove_all(r.out);
}

TEST(ClosedLoop, MissingProgramIsAClearError) {
  TrialRequest r;
  r.task = REKEP_SOURCE_DIR "/tasks/pen";
  r.program = "/nonexistent/answer.md";
  r.out = fresh_dir("noprog").string();
  try {
    run_trial(r);
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/answer.md"), std::string::npos) << e.what();
  }
}

TEST(ClosedLoop, TwoArmsSolveTogetherAndKeepApart) {
  // tasks/pen_two_arms: the left arm does the pen task while the right keeps its gripper beside the holder; in
  // the last stage the grippers meet above the holder and the joint sub-goal solve keeps them apart.
  const TrialRequest r = request("pen_two_arms", "two_arms");
  const auto s = run_trial(r);
  EXPECT_TRUE(s.success) << s.failure;
  const auto log = read_log(r.out);
  int joint = 0;
  double closest = INFINITY;
  for (const auto& l : log) {
    if (!l.contains("bimanual")) continue;
    ++joint;
    EXPECT_EQ(l["arms"].size(), 2u);
    closest = std::min(closest, l["bimanual"]["min_distance"].get<double>());
  }
  EXPECT_EQ(joint, s.iterations);  // every plan was one 12-variable solve
  const rekep::Config defaults;
  EXPECT_GE(closest, defaults.subgoal_solver.self_collision_tolerance);
  EXPECT_LT(closest, defaults.subgoal_solver.self_collision_margin);  // and the term was needed: the grippers
                                                                      // came within its margin
  fs::remove_all(r.out);
}
