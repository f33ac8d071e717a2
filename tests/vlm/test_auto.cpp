// `rekep run --auto` as a user runs it (the paper's auto mode): the real binary proposes keypoints on the pen
// task's VLM camera, asks a loopback VLM for the program, and runs the closed loop on it.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli.hpp"

// after Eigen: httplib.h brings <resolv.h>, whose `_res` macro breaks Eigen's headers
#include "fake_server.hpp"

namespace rekep::vlm {
namespace {

namespace fs = std::filesystem;
using testing::FakeServer;

using Auto = testing::CliTest;
const auto read = testing::read_file;

TEST_F(Auto, ProposesQueriesAndRunsTheAnswer) {
  // Valid for any number of proposed keypoints: grasp keypoint 0 (on the pen or the holder), lift it 10 cm.
  const std::string answer =
      "```python\nnum_stages = 2\n\n"
      "def stage1_subgoal_constraint1(end_effector, keypoints):\n"
      "    return np.linalg.norm(end_effector - keypoints[0])\n\n"
      "def stage2_subgoal_constraint1(end_effector, keypoints):\n"
      "    return np.linalg.norm(end_effector - (keypoints[0] + np.array([0, 0, 0.1])))\n\n"
      "grasp_keypoints = [0, -1]\nrelease_keypoints = [-1, 0]\n```\n";
  FakeServer server([&](int, const httplib::Request&, httplib::Response& res) {
    res.set_content(testing::completion_json(answer), "application/json");
  });
  ::setenv("OPENAI_API_KEY", "sk-auto", 1);
  ::setenv("OPENAI_BASE_URL", server.base_url().c_str(), 1);
  const fs::path run = dir / "run";
  // The pen is not in the holder at the end, so the task's criterion fails (exit 3) but the run completes.
  EXPECT_EQ(rekep("run --auto --quiet --no-video --out " + run.string()), 3) << read(dir / "stderr");
  ASSERT_EQ(server.seen().size(), 1u);
  const nlohmann::json meta = nlohmann::json::parse(read(run / "program" / "metadata.json"));
  EXPECT_GE(meta["num_keypoints"].get<int>(), 2);
  EXPECT_TRUE(fs::exists(run / "program" / "query_img.png"));
  const nlohmann::json summary = nlohmann::json::parse(read(run / "summary.json"));
  EXPECT_TRUE(summary["completed"].get<bool>()) << summary.dump();
  EXPECT_EQ(summary["stages_visited"], nlohmann::json::array({1, 2}));
  EXPECT_NE(read(dir / "stdout").find("task criterion not met"), std::string::npos) << read(dir / "stdout");
  // Stage 2 asks for the hand 10 cm above the keypoint it holds, which no pose meets: the failure says that stage
  // ended short of its sub-goal, and the grasp's held.
  const std::string failure = summary["failure"];
  EXPECT_NE(failure.find("(stage 2 ended with a sub-goal constraint violated by 0.1"), std::string::npos) << failure;
  ASSERT_EQ(summary["subgoal_at_end"].size(), 2u);
  EXPECT_LE(summary["subgoal_at_end"][0].get<double>(), 0.03) << summary.dump();
  EXPECT_GT(summary["subgoal_at_end"][1].get<double>(), 0.09) << summary.dump();
}

TEST_F(Auto, NoKeyIsAClearErrorBeforeAnythingRuns) {
  ::unsetenv("OPENAI_API_KEY");
  EXPECT_EQ(rekep("run --auto --quiet --no-video --out " + (dir / "run").string()), 1);
  EXPECT_NE(read(dir / "stderr").find("OPENAI_API_KEY is unset"), std::string::npos) << read(dir / "stderr");
  EXPECT_FALSE(fs::exists(dir / "run" / "log.jsonl"));
}

TEST_F(Auto, AutoAndProgramExcludeEachOther) {
  ::setenv("OPENAI_API_KEY", "sk-auto", 1);
  EXPECT_EQ(rekep("run --auto --program x.md --quiet --no-video --out " + (dir / "run").string()), 1);
  EXPECT_NE(read(dir / "stderr").find("give no program"), std::string::npos) << read(dir / "stderr");
}

}  // namespace
}  // namespace rekep::vlm
