// The paper's A.4.1 tasks under tasks/ (task.yaml, scene, annotated keypoints, the program written for the
// project): one seeded trial each, judged by the task's own criterion measured from physics.
#include <gtest/gtest.h>

#include <filesystem>

#include "runner/trial.hpp"

namespace fs = std::filesystem;

namespace {

// One quiet trial of tasks/<task> at `seed` (poses drawn from the task's ranges), in a fresh folder.
rekep::agent::Summary trial(const std::string& task, std::uint64_t seed) {
  rekep::runner::TrialRequest r;
  r.task = std::string(REKEP_SOURCE_DIR "/tasks/") + task;
  r.out = (fs::temp_directory_path() / ("rekep_test_task_" + task + "_" + std::to_string(::getpid()))).string();
  fs::remove_all(r.out);
  r.seed = seed;
  r.quiet = true;
  auto s = rekep::runner::run_trial(r);
  fs::remove_all(r.out);
  return s;
}

}  // namespace

TEST(Tasks, RecycleCanGoesThroughTheNarrowOpening) {
  // The can is grasped lying, turned upright above the recycle bin and dropped through its 10 cm hole.
  const auto s = trial("recycle_can", 1);
  EXPECT_TRUE(s.completed) << s.failure;
  EXPECT_TRUE(s.success) << s.failure;
  EXPECT_EQ(s.stages_visited, (std::vector<int>{1, 2}));
}

TEST(Tasks, PackShoesPutsBothShoesInTheBoxWithoutSelfCollision) {
  // Two arms: each grasps its shoe, both carry them into their halves of the box together; the criterion
  // includes no_self_collision (no overlap between the arms over the whole run).
  const auto s = trial("pack_shoes", 1);
  EXPECT_TRUE(s.completed) << s.failure;
  EXPECT_TRUE(s.success) << s.failure;
  EXPECT_EQ(s.stages_visited, (std::vector<int>{1, 2}));
}

TEST(Tasks, TapeBoxTapeLaidAlongTheSeam) {
  // The tape is grasped by its dispenser, carried over the box and laid along the seam of its top, then released.
  const auto s = trial("tape_box", 1);
  EXPECT_TRUE(s.completed) << s.failure;
  EXPECT_TRUE(s.success) << s.failure;
  EXPECT_EQ(s.stages_visited, (std::vector<int>{1, 2}));
}

TEST(Tasks, PourTeaPoursMostOfTheTeaIntoTheCup) {
  // The teapot is grasped by its handle, carried upright until its spout is over the cup and tilted: most of
  // its 30 spheres (the tea) end in the cup, and it was upright wherever it was away from the cup.
  const auto s = trial("pour_tea", 1);
  EXPECT_TRUE(s.completed) << s.failure;
  EXPECT_TRUE(s.success) << s.failure;
  EXPECT_EQ(s.stages_visited, (std::vector<int>{1, 2, 3}));
}

TEST(Tasks, FoldGarmentFoldsTheSweaterTwice) {
  // Cloth (MuJoCo element bodies and tendons): both arms fold the sleeves in over the torso, then the neckline
  // onto the hem; the criterion is the area the cloth covers on the table, at most half of that at reset.
  const auto s = trial("fold_garment", 0);
  EXPECT_TRUE(s.completed) << s.failure;
  EXPECT_TRUE(s.success) << s.failure;
  EXPECT_EQ(s.stages_visited.back(), 4);
}

TEST(Tasks, CollaborativeFoldBringsTheNearCornersToThePersons) {
  // Cloth and a person (scripted hands holding the blanket's far corners, lifted over its middle): the left arm
  // takes the near-left corner and the right arm the near-right one and brings each to the person's corner on its
  // side; the criterion is each held corner, the right one in the right hand, within 5 cm of the person's.
  const auto s = trial("collaborative_fold", 0);
  EXPECT_TRUE(s.completed) << s.failure;
  EXPECT_TRUE(s.success) << s.failure;
  EXPECT_EQ(s.stages_visited, (std::vector<int>{1, 2}));
}
