// `rekep eval` as a user runs it on a cluster: two shards of the pen task, each its own process tree, merged
// into one results.json. Runs the built binary (two closed-loop trials: seconds).
#include <gtest/gtest.h>

#include <fstream>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli.hpp"

namespace rekep::app {
namespace {

using EvalCli = vlm::testing::CliTest;
const auto read = vlm::testing::read_file;

nlohmann::json results(const std::filesystem::path& dir) { return nlohmann::json::parse(read(dir / "results.json")); }

TEST_F(EvalCli, ShardsRunTheirSeedsAndMergeIntoOneTable) {
  const std::string a = (dir / "a").string(), b = (dir / "b").string(), merged = (dir / "merged").string();
  ASSERT_EQ(rekep("eval --task pen --trials 2 --shard 0/2 --out " + a), 0) << read(dir / "stderr");
  ASSERT_EQ(rekep("eval --task pen --trials 2 --shard 1/2 --out " + b), 0) << read(dir / "stderr");
  const nlohmann::json ra = results(a), rb = results(b);
  ASSERT_EQ(ra["trials"].size(), 1u);
  ASSERT_EQ(rb["trials"].size(), 1u);
  EXPECT_EQ(ra["trials"][0]["seed"], 0);
  EXPECT_EQ(rb["trials"][0]["seed"], 1);
  for (const nlohmann::json* r : {&ra, &rb}) {
    const nlohmann::json& t = (*r)["trials"][0];
    EXPECT_TRUE(t["success"].get<bool>()) << t.dump();  // seeds 0 and 1 succeed (docs/benchmarks.md: 10/10 on 0-9)
    EXPECT_GT(t["planning_ms_p95"].get<double>(), 0.0);
    EXPECT_TRUE(std::filesystem::exists(t["run"].get<std::string>() + "/summary.json"));
  }
  ASSERT_EQ(rekep("eval --merge " + a + "/results.json " + b + "/results.json --out " + merged), 0)
      << read(dir / "stderr");
  const nlohmann::json m = results(merged);
  ASSERT_EQ(m["trials"].size(), 2u);
  EXPECT_EQ(m["trials"][0]["seed"], 0);
  EXPECT_EQ(m["trials"][1]["seed"], 1);
  // The merged page links each shard's trial report from where it lies.
  const std::string page = read(std::filesystem::path(merged) / "report.html");
  EXPECT_NE(page.find("href=\"../a/trial_0/report.html\""), std::string::npos) << page;
  EXPECT_NE(page.find("href=\"../b/trial_1/report.html\""), std::string::npos) << page;
  EXPECT_EQ(m["successes"], ra["successes"].get<int>() + rb["successes"].get<int>());
  EXPECT_EQ(m["task"], "pen");
  const std::string table = read(dir / "stdout");
  EXPECT_NE(table.find("2/2 successes (pen); planning p95 per trial"), std::string::npos) << table;
  // A shard of another setting does not merge: the error names the file.
  nlohmann::json other = rb;
  other["disturb"] = true;
  std::ofstream(dir / "other.json") << other.dump();
  EXPECT_NE(rekep("eval --merge " + a + "/results.json " + (dir / "other.json").string()), 0);
  EXPECT_NE(read(dir / "stderr").find("other.json"), std::string::npos) << read(dir / "stderr");
}

TEST_F(EvalCli, AFailedTrialSaysWhyUnderTheTable) {
  // Stage 2 asks for the hand 10 cm above the keypoint it holds, which no pose meets: the pen is let go beside
  // the holder, and the line under the table says so and that stage 2 ended short of its sub-goal.
  std::ofstream(dir / "short.md")
      << "```python\nnum_stages = 2\n\n"
         "def stage1_subgoal_constraint1(end_effector, keypoints):\n"
         "    return np.linalg.norm(end_effector - keypoints[0])\n\n"
         "def stage2_subgoal_constraint1(end_effector, keypoints):\n"
         "    return np.linalg.norm(end_effector - (keypoints[0] + np.array([0, 0, 0.1])))\n\n"
         "grasp_keypoints = [0, -1]\nrelease_keypoints = [-1, 0]\n```\n";
  const std::string out = (dir / "eval").string();
  ASSERT_EQ(rekep("eval --task pen --trials 1 --program " + (dir / "short.md").string() + " --out " + out), 0)
      << read(dir / "stderr");
  const std::string table = read(dir / "stdout");
  EXPECT_NE(table.find("\nseed 0: task criterion not met: "), std::string::npos) << table;
  EXPECT_NE(table.find("(stage 2 ended with a sub-goal constraint violated by"), std::string::npos) << table;
  EXPECT_LT(table.find("\nseed 0: task criterion"), table.find("0/1 successes (pen)")) << table;
}

TEST_F(EvalCli, SuiteShardsOverAllTasksAndMergesIntoOneTable) {
  // Two tasks, one trial a setting: pen plain, pen disturbed, pen_two_arms plain (it defines no disturbance).
  // Shard 0/2 runs the first and third of those trials, 1/2 the second; merged, one suite.json and one table.
  const std::string a = (dir / "a").string(), b = (dir / "b").string(), merged = (dir / "merged").string();
  const std::string suite = "eval --suite --task pen,pen_two_arms --trials 1 --jobs 2 --out ";
  ASSERT_EQ(rekep(suite + a + " --shard 0/2"), 0) << read(dir / "stderr");
  ASSERT_EQ(rekep(suite + b + " --shard 1/2"), 0) << read(dir / "stderr");
  EXPECT_TRUE(std::filesystem::exists(dir / "a" / "pen" / "plain" / "trial_0" / "summary.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "a" / "pen_two_arms" / "plain" / "trial_0" / "summary.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "b" / "pen" / "disturbed" / "trial_0" / "summary.json"));
  EXPECT_FALSE(std::filesystem::exists(dir / "b" / "pen" / "plain"));
  ASSERT_EQ(rekep("eval --merge " + a + "/suite.json " + b + "/suite.json --out " + merged), 0) << read(dir / "stderr");
  const nlohmann::json m = nlohmann::json::parse(read(dir / "merged" / "suite.json"));
  ASSERT_EQ(m["results"].size(), 3u) << m.dump(2);
  // task/setting -> successes of its one trial: merged, and as the shard that ran it wrote them (the merge must
  // keep each outcome, whatever it was).
  auto by_setting = [](const nlohmann::json& suite, std::map<std::string, int>& out) {
    for (const auto& r : suite["results"]) {
      if (r["trials"].empty()) continue;  // a setting the shard ran no trial of
      ASSERT_EQ(r["trials"].size(), 1u) << r.dump(2);
      out[r["task"].get<std::string>() + (r["disturb"].get<bool>() ? "/disturbed" : "/plain")] = r["successes"];
    }
  };
  std::map<std::string, int> successes, shards;
  by_setting(m, successes);
  by_setting(nlohmann::json::parse(read(dir / "a" / "suite.json")), shards);
  by_setting(nlohmann::json::parse(read(dir / "b" / "suite.json")), shards);
  ASSERT_EQ(shards.size(), 3u);
  EXPECT_EQ(successes, shards);
  // Each task and setting reads as an eval folder: its results.json and report.
  EXPECT_EQ(results(dir / "merged" / "pen" / "disturbed")["disturb"], true);
  EXPECT_TRUE(std::filesystem::exists(dir / "merged" / "pen_two_arms" / "plain" / "report.html"));
  const std::string table = read(dir / "stdout");
  const auto row = [&](const std::string& task, const std::string& plain, const std::string& disturbed) {
    std::ostringstream r;
    r << std::left << std::setw(20) << task << std::right << std::setw(10) << plain << std::setw(12) << disturbed;
    return r.str();
  };
  auto of1 = [&](const std::string& key) { return std::to_string(shards[key]) + "/1"; };
  EXPECT_NE(table.find(row("pen", of1("pen/plain"), of1("pen/disturbed"))), std::string::npos) << table;
  EXPECT_NE(table.find(row("pen_two_arms", of1("pen_two_arms/plain"), "-")), std::string::npos) << table;
  const int total = shards["pen/plain"] + shards["pen/disturbed"] + shards["pen_two_arms/plain"];
  EXPECT_NE(table.find(std::to_string(total) + "/3 successes over 2 tasks"), std::string::npos) << table;
  // --suite runs each task's own program, plain and disturbed.
  EXPECT_NE(rekep(suite + (dir / "c").string() + " --disturb"), 0);
  EXPECT_NE(read(dir / "stderr").find("give no --disturb"), std::string::npos) << read(dir / "stderr");
}

TEST_F(EvalCli, BadArgumentsAreClearErrorsBeforeAnyTrial) {
  EXPECT_NE(rekep("eval --task pen --trials 2 --shard 2/2 --out " + (dir / "x").string()), 0);
  EXPECT_NE(read(dir / "stderr").find("--shard '2/2'"), std::string::npos) << read(dir / "stderr");
  // Disturbing a task that defines none would count undisturbed runs as disturbed successes.
  EXPECT_NE(rekep("eval --task pen_two_arms --disturb --trials 2 --out " + (dir / "y").string()), 0);
  EXPECT_NE(read(dir / "stderr").find("pen_two_arms/task.yaml) defines no disturbance"), std::string::npos)
      << read(dir / "stderr");
  EXPECT_NE(rekep("run --disturb --disturb-stage 7 --no-video --out " + (dir / "z").string()), 0);
  EXPECT_NE(read(dir / "stderr").find("defines no disturbance in stage 7"), std::string::npos) << read(dir / "stderr");
  EXPECT_FALSE(std::filesystem::exists(dir / "y" / "trial_0"));
}

}  // namespace
}  // namespace rekep::app
