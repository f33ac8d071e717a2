// Depth fusion against the exact ESDF of the same synthetic scene (Esdf::from_function of its analytic SDF).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "perception/depth_fusion.hpp"
#include "scenes.hpp"

namespace rekep::perception {
namespace {

struct FusionFixture : ::testing::Test {
  SyntheticScene scene = test::tabletop(true);
  Intrinsics k = Intrinsics::from_fovy(320, 240, 0.9);
  RenderedView views[2] = {scene.render("front", k, test::front_camera()), scene.render("side", k, test::side_camera())};
  std::vector<const CameraFrame*> frames = {&views[0].frame, &views[1].frame};
  // The reference's pen-task workspace.
  scene::GridSpec grid = scene::GridSpec::covering({-0.45, -0.75, 0.698}, {0.10, 0.60, 1.2}, 0.01);
};

struct Comparison {
  double near_surface = 0, free_space = 0;  // mean |fused − truth| (m) on |truth| ≤ 0.15 m, and on −0.15 ≤ truth < 0
  long voxels = 0;
};

Comparison compare(const scene::Esdf& fused, const scene::Esdf& truth) {
  Comparison c;
  long free = 0;
  for (std::size_t i = 0; i < truth.values().size(); ++i) {
    const double t = truth.values()[i], e = std::abs(fused.values()[i] - t);
    if (std::abs(t) > 0.15) continue;
    c.near_surface += e;
    ++c.voxels;
    if (t < 0) {
      c.free_space += e;
      ++free;
    }
  }
  c.near_surface /= double(c.voxels);
  c.free_space /= double(free);
  return c;
}

TEST_F(FusionFixture, FusedEsdfMatchesTheExactEsdfNearSurfaces) {
  DepthFusion fusion(grid);
  const scene::Esdf fused = fusion.esdf(frames, {test::kArm});
  const scene::Esdf truth =
      scene::Esdf::from_function(grid, [&](const Eigen::Vector3d& p) { return scene.signed_distance(p, {test::kArm}); });
  const Comparison c = compare(fused, truth);
  std::cout << "[fusion] 2 cameras 320x240, 1 cm grid " << grid.shape.transpose() << ": mean |error| "
            << 1e3 * c.near_surface << " mm on " << c.voxels << " voxels within 15 cm of a surface ("
            << 1e3 * c.free_space << " mm in free space)\n";
  EXPECT_LT(c.near_surface, 0.02);
  EXPECT_LT(c.free_space, 0.012);
  // Obstacles are where the scene is: object centres occupied (positive), the arm is not an obstacle.
  EXPECT_GT(fused.value({-0.3, 0.15, 0.75}), 0.0);   // holder
  EXPECT_GT(fused.value({-0.12, 0.0, 0.73}), 0.0);   // block
  EXPECT_LT(fused.value({-0.05, -0.3, 0.92}), 0.0);  // arm, excluded by its id
  EXPECT_LT(fused.value({-0.05, 0.3, 0.95}), -0.1);  // open air above the table
}

TEST_F(FusionFixture, UnmaskedArmIsAnObstacle) {
  DepthFusion fusion(grid);
  const scene::Esdf fused = fusion.esdf(frames, {});
  EXPECT_GT(fused.value({-0.05, -0.3, 0.92}), 0.0);
}

TEST_F(FusionFixture, SecondCameraReducesTheErrorAndCarvingFillsInteriors) {
  // The side camera sees what the front camera cannot (behind the holder, the block's far faces).
  const scene::Esdf truth =
      scene::Esdf::from_function(grid, [&](const Eigen::Vector3d& p) { return scene.signed_distance(p, {test::kArm}); });
  DepthFusion fusion(grid);
  const double one = compare(fusion.esdf({frames[0]}, {test::kArm}), truth).near_surface;
  const double two = compare(fusion.esdf(frames, {test::kArm}), truth).near_surface;
  std::cout << "[fusion] mean |error| near surfaces: front camera " << 1e3 * one << " mm, both " << 1e3 * two
            << " mm\n";
  EXPECT_LT(two, one);
  // Surfaces only: object interiors are free (the holder's centre has a negative distance).
  FusionConfig surfaces_only;
  surfaces_only.carve = false;
  DepthFusion thin(grid, surfaces_only);
  EXPECT_LT(thin.esdf(frames, {test::kArm}).value({-0.3, 0.15, 0.75}), 0.0);
}

TEST_F(FusionFixture, MalformedFramesNameTheCamera) {
  CameraFrame bad = views[0].frame;
  bad.camera = "wrist";
  bad.depth = cv::Mat(10, 10, CV_32FC1, cv::Scalar(1.0f));
  DepthFusion fusion(grid);
  try {
    fusion.fuse({&bad});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'wrist'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(fusion.fuse({nullptr}), std::invalid_argument);
}

}  // namespace
}  // namespace rekep::perception
