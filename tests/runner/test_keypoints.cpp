// runner/keypoints.hpp: a program folder's own keypoints are used only when they lie on this scene's surfaces;
// the reference's pen folder (world points of its own scene) runs on the task's annotated keypoints.
#include <gtest/gtest.h>

#include <filesystem>
#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "runner/data_path.hpp"
#include "runner/keypoints.hpp"
#include "runner/trial.hpp"

namespace fs = std::filesystem;
using rekep::runner::choose_keypoints;
using rekep::runner::folder_keypoints;
using rekep::runner::KeypointChoice;

namespace {

const std::string kReferenceFolder = std::string(REKEP_TEST_DATA) + "/pen-reference-folder";

std::unique_ptr<rekep::sim::MujocoEnv> pen_at_seed(std::uint64_t seed) {
  const rekep::sim::Task task = rekep::sim::load_task(rekep::runner::resolve_task_dir("pen"));
  auto env = rekep::runner::make_world(task, rekep::Config{}).env;
  env->reset(seed);
  return env;
}

// A folder holding only metadata.json with these init_keypoint_positions.
fs::path folder_with(const rekep::math::Points3& p, const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("rekep_test_kp_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(d);
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < p.rows(); ++i) rows.push_back({p(i, 0), p(i, 1), p(i, 2)});
  std::ofstream(d / "metadata.json") << nlohmann::json{{"init_keypoint_positions", rows}}.dump();
  return d;
}

}  // namespace

TEST(Keypoints, TheReferencePenFolderRunsOnTheTasksAnnotatedKeypoints) {
  const auto folder = folder_keypoints(kReferenceFolder);
  ASSERT_TRUE(folder.has_value());
  ASSERT_EQ(folder->rows(), 7);
  auto env = pen_at_seed(0);
  const KeypointChoice c = choose_keypoints(*env, folder);
  EXPECT_EQ(c.source, KeypointChoice::task);
  EXPECT_TRUE(c.positions.isApprox(env->annotated_keypoints()));
  ASSERT_EQ(c.folder_distance.size(), 7u);
  EXPECT_GT(*std::max_element(c.folder_distance.begin(), c.folder_distance.end()), 0.01);
  // The user is told, with which keypoints and how far.
  EXPECT_NE(c.notice.find("not of this scene"), std::string::npos) << c.notice;
  EXPECT_NE(c.notice.find("annotated keypoints"), std::string::npos) << c.notice;
  EXPECT_NE(c.notice.find(" cm"), std::string::npos) << c.notice;
}

TEST(Keypoints, AFolderWrittenForThisSceneKeepsItsKeypoints) {
  auto env = pen_at_seed(3);
  rekep::math::Points3 here = env->annotated_keypoints();
  here(0, 2) += 0.004;  // 4 mm off the surface: still this scene's
  const fs::path d = folder_with(here, "here");
  const KeypointChoice c = choose_keypoints(*env, folder_keypoints(d.string()));
  EXPECT_EQ(c.source, KeypointChoice::folder);
  EXPECT_TRUE(c.notice.empty()) << c.notice;
  EXPECT_LT((c.positions - env->annotated_keypoints()).cwiseAbs().maxCoeff(), 0.005);
  // The same points at another seed's poses are another scene's: the task's keypoints are used there.
  auto other = pen_at_seed(4);
  EXPECT_EQ(choose_keypoints(*other, folder_keypoints(d.string())).source, KeypointChoice::task);
  fs::remove_all(d);
}

TEST(Keypoints, AnotherCountThanTheTasksIsSnappedAndSaysHowFar) {
  auto env = pen_at_seed(0);
  rekep::math::Points3 p = env->annotated_keypoints().topRows(2);
  p(1, 2) += 0.2;  // 20 cm above the pen
  const fs::path d = folder_with(p, "count");
  const KeypointChoice c = choose_keypoints(*env, folder_keypoints(d.string()));
  EXPECT_EQ(c.source, KeypointChoice::folder_snapped);
  EXPECT_EQ(c.positions.rows(), 2);
  EXPECT_NE(c.notice.find("1: "), std::string::npos) << c.notice;
  EXPECT_EQ(c.notice.find("0: "), std::string::npos) << c.notice;  // keypoint 0 lies on the pen
  fs::remove_all(d);
}

TEST(Keypoints, AnAnswerFileHasNone) {
  EXPECT_FALSE(folder_keypoints(rekep::runner::resolve_task_dir("pen") / "program.md").has_value());
  const fs::path d = fs::temp_directory_path() / ("rekep_test_kp_bad_" + std::to_string(::getpid()));
  fs::create_directories(d);
  std::ofstream(d / "metadata.json") << R"({"init_keypoint_positions": [[0, 0]]})";
  EXPECT_THROW(folder_keypoints(d.string()), std::invalid_argument);
  fs::remove_all(d);
}
