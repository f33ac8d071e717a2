// Issue 27 item 3 as a user meets it: a setting out of its range stops `rekep run` / `rekep config` before
// anything runs, and `rekep check -k K` rejects a keypoint slice that is empty for K, each naming where.
#include <gtest/gtest.h>

#include <fstream>

#include "cli.hpp"

namespace rekep::app {
namespace {

using RangeChecksCli = vlm::testing::CliTest;
const auto read = vlm::testing::read_file;

TEST_F(RangeChecksCli, RunAndConfigRejectAnOutOfRangeSettingNamingIt) {
  {
    std::ofstream f(dir / "bad.yaml");
    f << "# a run that would give up after 0 iterations\nmain: {max_iterations: -5}\n";
  }
  const std::string bad = (dir / "bad.yaml").string();
  const std::string want = bad + ": main.max_iterations = -5 is outside its allowed range [1, inf) (line 2)";
  EXPECT_NE(rekep("run --config " + bad + " --out " + (dir / "run").string() + " --no-video --quiet"), 0);
  EXPECT_NE(read(dir / "stderr").find(want), std::string::npos) << read(dir / "stderr");
  EXPECT_NE(rekep("config --task pen --config " + bad + " --dump"), 0);
  EXPECT_NE(read(dir / "stderr").find(want), std::string::npos) << read(dir / "stderr");
  EXPECT_EQ(read(dir / "stdout"), "");
  // The dump states the ranges.
  ASSERT_EQ(rekep("config --dump"), 0) << read(dir / "stderr");
  EXPECT_NE(
      read(dir / "stdout").find("max_iterations: 300  # loop iterations after which a run gives up; allowed [1, inf)"),
      std::string::npos);
}

TEST_F(RangeChecksCli, CheckRejectsAKeypointSliceEmptyForTheGivenCount) {
  {
    std::ofstream f(dir / "answer.py");
    f << "num_stages = 1\n"
         "def stage1_subgoal_constraint1(end_effector, keypoints):\n"
         "    return np.linalg.norm(end_effector - np.mean(keypoints[3:7], axis=0))\n"
         "grasp_keypoints = [-1]\n"
         "release_keypoints = [-1]\n";
  }
  const std::string answer = (dir / "answer.py").string();
  EXPECT_EQ(rekep("check " + answer + " -k 3"), 1);
  EXPECT_NE(read(dir / "stderr")
                .find(answer + ":3:60: error: in stage1_subgoal_constraint1: slice keypoints[3:7] is "
                               "out of range: 3 keypoints (indices 0..2)"),
            std::string::npos)
      << read(dir / "stderr");
  // With 7 keypoints the slice selects four of them.
  EXPECT_EQ(rekep("check " + answer + " -k 7"), 0) << read(dir / "stderr");
}

}  // namespace
}  // namespace rekep::app
