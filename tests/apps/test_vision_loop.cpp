// The pen task from cameras alone (configs/vision.yaml): keypoints from the rigid-object tracker, the ESDF
// fused from depth. The run must succeed and the tracked keypoints stay within 1 cm (p95) of the simulator's,
// which the run only measures (summary.json "tracking", log.jsonl "track" events).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "runner/trial.hpp"

namespace fs = std::filesystem;

namespace {

rekep::runner::TrialRequest vision_trial(const char* name) {
  rekep::runner::TrialRequest r;
  r.task = REKEP_SOURCE_DIR "/tasks/pen";
  r.config_file = REKEP_SOURCE_DIR "/configs/vision.yaml";
  r.out = (fs::temp_directory_path() / ("rekep_test_" + std::string(name) + "_" + std::to_string(::getpid()))).string();
  r.quiet = true;
  fs::remove_all(r.out);
  return r;
}

}  // namespace

TEST(VisionLoop, PenTaskSucceedsFromCamerasAlone) {
  const rekep::runner::TrialRequest r = vision_trial("vision");
  const auto s = rekep::runner::run_trial(r);
  EXPECT_TRUE(s.success) << s.failure;
  ASSERT_TRUE(s.tracking.is_object());
  EXPECT_GT(s.tracking["updates"].get<int>(), 10);
  EXPECT_LE(s.tracking["p95_mm"].get<double>(), 10.0) << s.tracking.dump();
  EXPECT_LE(s.tracking["found_p95_mm"].get<double>(), 10.0) << s.tracking.dump();
  // Every tracker update is in the log with its error; the loop's keypoints are the tracked ones.
  std::ifstream in(fs::path(r.out) / "log.jsonl");
  int tracks = 0;
  for (std::string l; std::getline(in, l);)
    if (nlohmann::json::parse(l)["event"] == "track") ++tracks;
  EXPECT_EQ(tracks, s.tracking["updates"].get<int>());
  fs::remove_all(r.out);
}

// Seed 4: the arm grasps and lifts the pen 22 cm from the holder, hiding part of it from the cameras. The holder is
// round, so a fit turned about its axis explains the depth as well; unless the tracker keeps the last pose when
// the new fit is no better (keypoint_tracker.rigid.stay_distance), its fit slid round 3-4 mm an update and the rim
// keypoints ended 25 mm off. Nothing moves the holder in this trial: its keypoints (2-6) must stay within 1 cm.
TEST(VisionLoop, AStillRoundHolderStaysPutWhileTheArmWorksBesideIt) {
  rekep::runner::TrialRequest r = vision_trial("vision_still");
  r.seed = 4;
  const auto s = rekep::runner::run_trial(r);
  std::ifstream in(fs::path(r.out) / "log.jsonl");
  double worst = 0;
  int tracks = 0;
  for (std::string l; std::getline(in, l);) {
    const nlohmann::json e = nlohmann::json::parse(l);
    if (e["event"] != "track" || e["time"].get<double>() > 9.0) continue;  // before the pen nears the holder
    ++tracks;
    for (int k = 2; k <= 6; ++k) worst = std::max(worst, e["error_mm"][k].get<double>());
  }
  EXPECT_GT(tracks, 8);
  EXPECT_LE(worst, 10.0) << "a holder keypoint " << worst << " mm from the simulator's";
  fs::remove_all(r.out);
}
