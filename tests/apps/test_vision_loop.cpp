// The pen task from cameras alone (configs/vision.yaml): keypoints from the rigid-object tracker, the ESDF
// fused from depth. The run must succeed and the tracked keypoints stay within 1 cm (p95) of the simulator's,
// which the run only measures (summary.json "tracking", log.jsonl "track" events).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "runner/trial.hpp"

namespace fs = std::filesystem;

TEST(VisionLoop, PenTaskSucceedsFromCamerasAlone) {
  rekep::runner::TrialRequest r;
  r.task = REKEP_SOURCE_DIR "/tasks/pen";
  r.config_file = REKEP_SOURCE_DIR "/configs/vision.yaml";
  r.out = (fs::temp_directory_path() / ("rekep_test_vision_" + std::to_string(::getpid()))).string();
  r.quiet = true;
  fs::remove_all(r.out);
  const auto s = rekep::runner::run_trial(r);
  EXPECT_TRUE(s.success) << s.failure;
  ASSERT_TRUE(s.tracking.is_object());
  EXPECT_GT(s.tracking["updates"].get<int>(), 10);
  EXPECT_LE(s.tracking["p95_mm"].get<double>(), 10.0) << s.tracking.dump();
  // Every tracker update is in the log with its error; the loop's keypoints are the tracked ones.
  std::ifstream in(fs::path(r.out) / "log.jsonl");
  int tracks = 0;
  for (std::string l; std::getline(in, l);)
    if (nlohmann::json::parse(l)["event"] == "track") ++tracks;
  EXPECT_EQ(tracks, s.tracking["updates"].get<int>());
  fs::remove_all(r.out);
}
