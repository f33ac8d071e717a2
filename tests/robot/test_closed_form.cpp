// The Panda's closed-form IK against the arm's own forward kinematics: every pose the arm takes is solved back
// to the joints it came from (given their joint 7), every answer lies in the limits and reproduces the target,
// and the branches it returns are distinct.
#include <gtest/gtest.h>

#include <random>

#include "helpers.hpp"
#include "robot/panda_closed_form.hpp"

namespace rekep::robot {
namespace {

void expect_recovers(const PandaModel& arm, std::mt19937& rng, int samples) {
  const PandaClosedForm cf(arm);
  ASSERT_TRUE(cf.applicable());
  int branches = 0;
  for (int k = 0; k < samples; ++k) {
    const Joints q = random_joints(arm, rng);
    const math::Pose target = arm.ee_pose(q);
    Joints sols[PandaClosedForm::kMaxSolutions];
    const int n = cf.solve(target, q[6], sols);
    ASSERT_GE(n, 1) << "sample " << k << ": q = " << q.transpose();
    double nearest = INFINITY;
    for (int i = 0; i < n; ++i) {
      EXPECT_TRUE(((sols[i].array() >= arm.lower().array()) && (sols[i].array() <= arm.upper().array())).all());
      EXPECT_EQ(sols[i][6], q[6]);
      const math::Pose p = arm.ee_pose(sols[i]);
      EXPECT_LT((p.position - target.position).norm(), 1e-6);
      EXPECT_LT(p.orientation.angularDistance(target.orientation), 1e-6);
      nearest = std::min(nearest, (sols[i] - q).norm());
      for (int j = 0; j < i; ++j) EXPECT_GT((sols[i] - sols[j]).norm(), 1e-6) << "a branch returned twice";
    }
    EXPECT_LT(nearest, 1e-6) << "sample " << k << ": the joints the pose came from are not among the solutions";
    branches += n;
  }
  EXPECT_GT(branches, samples);  // other branches exist for many poses
}

TEST(ClosedForm, RecoversTheJointsOfEveryPoseTheArmTakes) {
  std::mt19937 rng(5);
  expect_recovers(PandaModel(), rng, 3000);
}

TEST(ClosedForm, WorksForAMovedAndTurnedBase) {
  ArmPlacement place;
  place.base.position = {0.25, 0.15, 0.685};
  place.base.orientation = math::Quat(Eigen::AngleAxisd(M_PI, math::Vec3::UnitZ()));
  std::mt19937 rng(6);
  expect_recovers(PandaModel(place), rng, 500);
}

TEST(ClosedForm, UnreachableOrBadTargetsHaveNoSolution) {
  const PandaModel arm;
  const PandaClosedForm cf(arm);
  Joints sols[PandaClosedForm::kMaxSolutions];
  math::Pose far;
  far.position = {2.0, 0.0, 0.5};
  EXPECT_EQ(cf.solve(far, 0.0, sols), 0);
  const math::Pose reachable = arm.ee_pose(arm.reset_posture());
  EXPECT_GE(cf.solve(reachable, arm.reset_posture()[6], sols), 1);
  EXPECT_EQ(cf.solve(reachable, arm.upper()[6] + 0.1, sols), 0);  // joint 7 beyond its limit
  math::Pose nan_target = reachable;
  nan_target.position.y() = std::nan("");
  EXPECT_EQ(cf.solve(nan_target, 0.0, sols), 0);
}

}  // namespace
}  // namespace rekep::robot
