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
  RenderedView views[2] = {scene.render("front", k, test::front_camera()),
                           scene.render("side", k, test::side_camera())};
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
  const scene::Esdf truth = scene::Esdf::from_function(
      grid, [&](const Eigen::Vector3d& p) { return scene.signed_distance(p, {test::kArm}); });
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
  const scene::Esdf truth = scene::Esdf::from_function(
      grid, [&](const Eigen::Vector3d& p) { return scene.signed_distance(p, {test::kArm}); });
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

// An open box (inner 10 × 10 cm, 10 cm deep) seen from above and from the side; an "arm" (excluded) can hover
// over it and hide its inside from the top camera, as the hand does when it lowers an object into a container.
SyntheticScene open_box(bool arm_over_it, bool block_inside) {
  using S = Primitive::Shape;
  SyntheticScene s;
  const cv::Vec3b grey{120, 120, 120};
  s.primitives.push_back(test::make(S::box, test::kTable, {-0.2, 0.0, 0.68}, {0.45, 0.85, 0.02}, {150, 110, 70}));
  s.primitives.push_back(test::make(S::box, test::kHolder, {-0.2, 0.0, 0.705}, {0.06, 0.06, 0.005}, grey));
  for (int side = -1; side <= 1; side += 2) {
    s.primitives.push_back(
        test::make(S::box, test::kHolder, {-0.2 + 0.055 * side, 0.0, 0.76}, {0.005, 0.06, 0.05}, grey));
    s.primitives.push_back(test::make(S::box, test::kHolder, {-0.2, 0.055 * side, 0.76}, {0.06, 0.005, 0.05}, grey));
  }
  if (arm_over_it) s.primitives.push_back(test::make(S::box, test::kArm, {-0.2, 0.0, 0.90}, {0.07, 0.07, 0.03}, grey));
  if (block_inside)
    s.primitives.push_back(test::make(S::box, test::kBlock, {-0.2, 0.0, 0.73}, {0.02, 0.02, 0.02}, grey));
  return s;
}

TEST(FusionMemory, InsideOfAContainerStaysFreeWhileTheArmHidesIt) {
  const Intrinsics k = Intrinsics::from_fovy(320, 240, 0.9);
  const Eigen::Isometry3d top = look_at({-0.2, 0.0, 1.5}, {-0.2, 0.001, 0.70});
  const auto frames_of = [&](const SyntheticScene& scene) {
    return std::vector<RenderedView>{scene.render("top", k, top), scene.render("side", k, test::side_camera())};
  };
  const auto fuse = [&](DepthFusion& f, const std::vector<RenderedView>& views) {
    std::vector<const CameraFrame*> frames;
    for (const RenderedView& v : views) frames.push_back(&v.frame);
    return f.esdf(frames, {test::kArm});
  };
  const scene::GridSpec grid = scene::GridSpec::covering({-0.45, -0.75, 0.66}, {0.10, 0.60, 1.2}, 0.01);
  const Eigen::Vector3d inside(-0.2, 0.0, 0.74);  // 3.5 cm over the box's floor, 5 cm from each wall
  const std::vector<RenderedView> open = frames_of(open_box(false, false)), hidden = frames_of(open_box(true, false));

  DepthFusion fresh(grid);  // never saw the box without the arm over it: its inside is carved solid
  EXPECT_GT(fuse(fresh, hidden).value(inside), 0.0);

  DepthFusion fusion(grid);
  EXPECT_LT(fuse(fusion, open).value(inside), -0.02);  // seen free from above
  const scene::Esdf later = fuse(fusion, hidden);
  EXPECT_LT(later.value(inside), -0.02) << "the arm hides the inside from the top camera: it stays free";
  EXPECT_GT(later.value({-0.2, 0.055, 0.76}), 0.0);  // the walls are still obstacles

  FusionConfig no_memory;
  no_memory.remember_free = false;
  DepthFusion forgetful(grid, no_memory);
  fuse(forgetful, open);
  EXPECT_GT(fuse(forgetful, hidden).value(inside), 0.0);

  // A surface measured where the memory says free wins: a block put into the box is an obstacle.
  EXPECT_GT(fuse(fusion, frames_of(open_box(false, true))).value({-0.2, 0.0, 0.745}), -0.005);
  fusion.forget();
  EXPECT_GT(fuse(fusion, hidden).value(inside), 0.0);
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
