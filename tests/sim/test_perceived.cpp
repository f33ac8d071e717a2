// Vision in the loop on the rendered pen scene (agent::PerceivedEnvironment over sim::MujocoEnv): the fused ESDF
// against the simulator's exact one, with the robot left out; the tracker starting at the registered keypoints.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "agent/perceived_environment.hpp"
#include "sim/mujoco_env.hpp"
#include "sim/renderer.hpp"

namespace rekep::sim {
namespace {

const std::filesystem::path kPen = std::filesystem::path(REKEP_SOURCE_DIR) / "tasks" / "pen";

Config vision_config(const MujocoEnv& env, bool track, bool fuse) {
  Config c;
  c.main.bounds_min = env.workspace().min;
  c.main.bounds_max = env.workspace().max;
  c.main.keypoint_source = track ? agent::KeypointSource::tracker : agent::KeypointSource::ground_truth;
  c.main.esdf_source = fuse ? agent::EsdfSource::fused : agent::EsdfSource::ground_truth;
  return c;
}

TEST(Perceived, FusedEsdfMatchesTheExactOneAndLeavesTheRobotOut) {
  auto env = make_panda_env(load_task(kPen));
  agent::PerceivedEnvironment perceived(*env, vision_config(*env, false, true));
  agent::Observation fused;
  try {
    perceived.register_keypoints(env->annotated_keypoints());
    fused = perceived.observe();
  } catch (const RenderError& e) {
    GTEST_SKIP() << "offscreen rendering unavailable: " << e.what();
  }
  const agent::Observation truth = env->observe();
  ASSERT_TRUE(fused.esdf && truth.esdf);
  ASSERT_NE(fused.esdf, truth.esdf);
  // Mean absolute error on the exact grid's voxels (the workspace at 1 cm) within 15 cm of a surface.
  const scene::GridSpec& g = truth.esdf->spec();
  double sum = 0;
  long n = 0;
  for (int i = 0; i < g.shape.x(); ++i)
    for (int j = 0; j < g.shape.y(); ++j)
      for (int k = 0; k < g.shape.z(); ++k) {
        const Eigen::Vector3d p = g.point(i, j, k);
        const double t = truth.esdf->value(p);
        if (std::abs(t) > 0.15) continue;
        sum += std::abs(fused.esdf->value(p) - t);
        ++n;
      }
  ASSERT_GT(n, 1000);
  std::printf("fused ESDF of the rendered pen scene: mean |error| %.1f mm over %ld voxels within 15 cm\n",
              1e3 * sum / n, n);
  EXPECT_LT(sum / n, 0.01) << "mean |fused − exact| over " << n << " voxels";
  // The hand is in the cameras' view but not in the fused obstacles.
  const math::Points3& hand = truth.collision_points[0];
  int inside = 0;
  for (Eigen::Index r = 0; r < hand.rows(); ++r) inside += fused.esdf->value(hand.row(r).transpose()) > 0.0;
  EXPECT_EQ(inside, 0);
  // Everything else passes through.
  EXPECT_EQ(fused.keypoints, truth.keypoints);
  EXPECT_EQ(fused.arms.size(), truth.arms.size());
}

TEST(Perceived, TrackerStartsAtTheRegisteredKeypoints) {
  auto env = make_panda_env(load_task(kPen));
  agent::PerceivedEnvironment perceived(*env, vision_config(*env, true, false));
  math::Points3 registered;
  agent::Observation obs;
  try {
    registered = perceived.register_keypoints(env->annotated_keypoints());
    obs = perceived.observe();
  } catch (const RenderError& e) {
    GTEST_SKIP() << "offscreen rendering unavailable: " << e.what();
  }
  ASSERT_EQ(obs.keypoints.rows(), registered.rows());
  for (Eigen::Index i = 0; i < registered.rows(); ++i) {
    EXPECT_TRUE(obs.keypoint_valid[i]) << "keypoint " << i;
    EXPECT_LT((obs.keypoints.row(i) - registered.row(i)).norm(), 0.02) << "keypoint " << i;
  }
  EXPECT_EQ(obs.esdf, env->observe().esdf);  // the ground-truth ESDF, cached
}

}  // namespace
}  // namespace rekep::sim
