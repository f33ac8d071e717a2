// Offscreen cameras: a rendered depth pixel back-projects onto the known surface (≤ 2 mm), the segmentation
// names the objects, the images have the intrinsics' size, and bad camera names are clear errors.
#include <gtest/gtest.h>

#include <mujoco/mujoco.h>

#include <opencv2/imgcodecs.hpp>

#include "scene/primitive.hpp"
#include "sim/mujoco_env.hpp"
#include "sim/renderer.hpp"

namespace rekep::sim {
namespace {

const std::filesystem::path kPen = std::filesystem::path(REKEP_SOURCE_DIR) / "tasks" / "pen";

TEST(Render, DepthBackProjectsOntoTheTableAndObjects) {
  std::vector<perception::CameraFrame> frames;
  auto env = make_panda_env(load_task(kPen));
  try {
    frames = env->capture({"vlm", "top"});
  } catch (const RenderError& e) {
    GTEST_SKIP() << "offscreen rendering unavailable: " << e.what();
  }
  ASSERT_EQ(frames.size(), 2u);
  const mjModel* m = env->model();
  const mjData* d = env->data();
  for (const perception::CameraFrame& f : frames) {
    ASSERT_NO_THROW(f.validate());
    EXPECT_EQ(f.rgb.cols, 640);
    EXPECT_EQ(f.rgb.rows, 480);
    // Every pixel with a return, back-projected, lies on the surface of the geom the segmentation... or of any
    // collision/visual primitive: the nearest |sdf| over the scene's primitive geoms must be ≤ 2 mm.
    std::vector<scene::Primitive> prims;
    for (int g = 0; g < m->ngeom; ++g) {
      if (m->geom_type[g] == mjGEOM_PLANE) continue;
      if (m->geom_type[g] != mjGEOM_BOX && m->geom_type[g] != mjGEOM_CYLINDER && m->geom_type[g] != mjGEOM_CAPSULE &&
          m->geom_type[g] != mjGEOM_SPHERE)
        continue;
      scene::Primitive p;
      p.shape = m->geom_type[g] == mjGEOM_BOX        ? scene::Shape::box
                : m->geom_type[g] == mjGEOM_CYLINDER ? scene::Shape::cylinder
                : m->geom_type[g] == mjGEOM_CAPSULE  ? scene::Shape::capsule
                                                     : scene::Shape::sphere;
      p.size = Eigen::Vector3d(m->geom_size[3 * g], m->geom_size[3 * g + 1], m->geom_size[3 * g + 2]);
      for (int i = 0; i < 9; ++i) p.world_R(i / 3, i % 3) = d->geom_xmat[9 * g + i];
      p.world_t = Eigen::Vector3d(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]);
      prims.push_back(p);
    }
    int checked = 0, object_pixels = 0;
    double worst = 0;
    for (int v = 2; v < f.depth.rows; v += 7)
      for (int u = 3; u < f.depth.cols; u += 7) {
        const float z = f.depth_at(u, v);
        if (z <= 0) continue;
        const Eigen::Vector3d p = f.back_project(u, v, z);
        if (p.z() < 0.01) continue;  // the floor plane
        double best = 1e9;
        for (const auto& g : prims) best = std::min(best, std::abs(scene::signed_distance(g, p)));
        // Silhouette edges mix two depths: skip pixels whose neighbours disagree by > 1 cm.
        const float zl = f.depth_at(u - 1, v), zr = f.depth_at(u + 1, v), zu = f.depth_at(u, v - 1),
                    zd = f.depth_at(u, v + 1);
        if (std::max({std::abs(zl - z), std::abs(zr - z), std::abs(zu - z), std::abs(zd - z)}) > 0.01f) continue;
        worst = std::max(worst, best);
        ++checked;
        if (f.segmentation.at<int>(v, u) >= 0) ++object_pixels;
      }
    EXPECT_GT(checked, 500) << f.camera;
    EXPECT_GT(object_pixels, 5) << f.camera;
    EXPECT_LE(worst, 0.002) << f.camera;
  }
}

TEST(Render, SegmentationMarksThePenHolderAndRobot) {
  std::vector<perception::CameraFrame> frames;
  auto env = make_panda_env(load_task(kPen));
  try {
    frames = env->capture({"top"});
  } catch (const RenderError& e) {
    GTEST_SKIP() << "offscreen rendering unavailable: " << e.what();
  }
  const perception::CameraFrame& f = frames[0];
  int pen = 0, holder = 0, robot = 0;
  for (int v = 0; v < f.segmentation.rows; ++v)
    for (int u = 0; u < f.segmentation.cols; ++u) {
      pen += f.segmentation.at<int>(v, u) == 0;
      holder += f.segmentation.at<int>(v, u) == 1;
      robot += f.segmentation.at<int>(v, u) == perception::kRobotSegment;
    }
  EXPECT_GT(pen, 100);
  EXPECT_GT(holder, 500);
  EXPECT_GT(robot, 500);  // the arm, apart from the table (-1), so depth fusion can leave it out
  // The hand's position projects onto a robot pixel.
  const Eigen::Vector3d h = f.world_from_camera.inverse() * env->observe().arms[0].ee_pose.position;
  const int hu = int(std::lround(f.intrinsics.fx * h.x() / h.z() + f.intrinsics.cx));
  const int hv = int(std::lround(f.intrinsics.fy * h.y() / h.z() + f.intrinsics.cy));
  ASSERT_TRUE(hu >= 0 && hv >= 0 && hu < f.segmentation.cols && hv < f.segmentation.rows);
  EXPECT_EQ(f.segmentation.at<int>(hv, hu), perception::kRobotSegment);
  // The pen's centre projects onto a pen pixel.
  const Eigen::Vector3d c = f.world_from_camera.inverse() * env->object_pose(0).position;
  const int u = int(std::lround(f.intrinsics.fx * c.x() / c.z() + f.intrinsics.cx));
  const int v = int(std::lround(f.intrinsics.fy * c.y() / c.z() + f.intrinsics.cy));
  EXPECT_EQ(f.segmentation.at<int>(v, u), 0);
}

TEST(Render, UnknownCameraIsAClearError) {
  auto env = make_panda_env(load_task(kPen));
  try {
    env->capture({"nope"});
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown camera 'nope'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("vlm"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rekep::sim
