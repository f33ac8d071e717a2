// The rigid-object tracker on synthetic table-top scenes (exact depth): still, pushed, jumped, held, occluded.
#include <gtest/gtest.h>

#include "perception/rigid_tracker.hpp"
#include "scenes.hpp"

namespace rekep::perception {
namespace {

using test::kHolder;
using test::kPen;

struct Rig {
  SyntheticScene scene = test::tabletop(false);
  Intrinsics k = Intrinsics::from_fovy(320, 240, 50.0 * M_PI / 180.0);
  std::vector<RenderedView> views;
  std::vector<const CameraFrame*> frames() {
    views = {scene.render("front", k, test::front_camera()), scene.render("side", k, test::side_camera())};
    return {&views[0].frame, &views[1].frame};
  }
  // Moves every primitive of `object` by `t` (world).
  void move(int object, const Eigen::Isometry3d& t) {
    for (Primitive& p : scene.primitives)
      if (p.object == object) p.world_from_local = t * p.world_from_local;
  }
};

// Pen ends and holder bottom/rim points, world, with their groups.
math::Points3 keypoints() {
  math::Points3 k(4, 3);
  k << -0.3, -0.23, 0.712, -0.3, -0.07, 0.712, -0.3, 0.15, 0.70, -0.255, 0.15, 0.80;
  return k;
}
const std::vector<int> kGroups{kPen, kPen, kHolder, kHolder};

Eigen::Isometry3d about(const Eigen::Vector3d& centre, double yaw, const Eigen::Vector3d& shift) {
  return Eigen::Translation3d(centre + shift) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
         Eigen::Translation3d(-centre);
}

RigidTracker make_tracker() {
  return RigidTracker({}, Eigen::AlignedBox3d(Eigen::Vector3d(-0.7, -0.6, 0.5), Eigen::Vector3d(0.3, 0.6, 1.3)));
}

// Largest keypoint error (m) of the result against `truth`.
double worst(const RigidTrackResult& r, const math::Points3& truth) {
  return (r.positions - truth).rowwise().norm().maxCoeff();
}

math::Points3 moved(math::Points3 k, int from, int to, const Eigen::Isometry3d& t) {
  for (int i = from; i < to; ++i) k.row(i) = (t * Eigen::Vector3d(k.row(i).transpose())).transpose();
  return k;
}

TEST(RigidTracker, FindsTheSupportPlaneAndBuildsOneModelPerGroup) {
  Rig rig;
  RigidTracker t = make_tracker();
  EXPECT_EQ(t.initialize(keypoints(), kGroups, rig.frames(), {}), 2);
  EXPECT_NEAR(t.support_height(), 0.70, 0.0015);
  const RigidTrackResult& r = t.update(rig.frames(), {});
  for (const GroupTrack& g : r.groups) EXPECT_EQ(g.status, TrackStatus::tracked) << g.group;
  EXPECT_LT(worst(r, keypoints()), 0.002);
}

TEST(RigidTracker, FollowsAPushedPenAndReacquiresAJumpedHolder) {
  Rig rig;
  RigidTracker t = make_tracker();
  t.initialize(keypoints(), kGroups, rig.frames(), {});
  math::Points3 truth = keypoints();
  // Pushed: 1 cm and 6 degrees a frame, five frames.
  const Eigen::Isometry3d step = about({-0.3, -0.15, 0.712}, 6.0 * M_PI / 180.0, {0.01, 0.0, 0.0});
  for (int f = 0; f < 5; ++f) {
    rig.move(kPen, step);
    truth = moved(truth, 0, 2, step);
    const RigidTrackResult& r = t.update(rig.frames(), {});
    EXPECT_LT(worst(r, truth), 0.006) << "frame " << f;
    EXPECT_TRUE(r.found[0] && r.found[1]);
  }
  // Jumped: the holder 15 cm sideways between two frames (a disturbance).
  const Eigen::Isometry3d jump(Eigen::Translation3d(0.02, 0.15, 0.0));
  rig.move(kHolder, jump);
  truth = moved(truth, 2, 4, jump);
  const RigidTrackResult& r = t.update(rig.frames(), {});
  EXPECT_EQ(r.groups[1].status, TrackStatus::reacquired);
  EXPECT_LT(worst(r, truth), 0.008);
}

TEST(RigidTracker, AHeldObjectMovesWithTheEndEffector) {
  Rig rig;
  RigidTracker t = make_tracker();
  // The hand above the pen's far end, fingers down (+x of the end-effector = world −z).
  ArmPrior arm;
  arm.ee.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  arm.ee.translation() = Eigen::Vector3d(-0.3, -0.08, 0.72);
  t.initialize(keypoints(), kGroups, rig.frames(), {});
  t.update(rig.frames(), {arm});
  arm.held_group = kPen;
  const Eigen::Isometry3d lift(Eigen::Translation3d(0.0, 0.05, 0.15));
  arm.ee = lift * arm.ee;
  rig.move(kPen, lift);
  const RigidTrackResult& r = t.update(rig.frames(), {arm});
  EXPECT_EQ(r.groups[0].status, TrackStatus::held);
  EXPECT_LT(worst(r, moved(keypoints(), 0, 2, lift)), 0.004);
}

TEST(RigidTracker, HoldsAnOccludedObjectAndFindsItAgain) {
  Rig rig;
  RigidTracker t = make_tracker();
  t.initialize(keypoints(), kGroups, rig.frames(), {});
  // A board hovering over the holder hides it from both cameras.
  rig.scene.primitives.push_back(
      test::make(Primitive::Shape::box, 7, {-0.3, 0.15, 1.0}, {0.4, 0.4, 0.01}, {90, 90, 90}));
  RigidTrackResult r = t.update(rig.frames(), {});
  EXPECT_FALSE(r.found[2]);
  EXPECT_EQ(r.groups[1].status, TrackStatus::occluded);
  EXPECT_LT(worst(r, keypoints()), 0.002);  // the last good estimate held
  rig.scene.primitives.pop_back();
  r = t.update(rig.frames(), {});
  EXPECT_TRUE(r.found[2] && r.found[3]);
}

TEST(RigidTracker, RejectsMalformedInput) {
  Rig rig;
  RigidTracker t = make_tracker();
  EXPECT_THROW(t.initialize(keypoints(), {kPen}, rig.frames(), {}), std::invalid_argument);
  EXPECT_THROW(t.initialize(keypoints(), kGroups, {}, {}), std::invalid_argument);
  math::Points3 bad = keypoints();
  bad(0, 0) = NAN;
  EXPECT_THROW(t.initialize(bad, kGroups, rig.frames(), {}), std::invalid_argument);
  EXPECT_THROW(RigidTracker({}, Eigen::AlignedBox3d()), std::invalid_argument);
}

}  // namespace
}  // namespace rekep::perception
