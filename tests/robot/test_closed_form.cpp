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

// The elbow test is a necessary condition of reachability: no pose the arm takes, moved anywhere within the slack,
// is rejected; every pose it rejects has no solution at any of 2001 joint-7 angles; and it rejects more than the
// reach bound (targets whose wrist the elbow cannot fold back to, or that need the shoulder-wrist distance
// between the arcs joint 7 allows).
void expect_elbow_test_necessary(const PandaModel& arm) {
  const PandaClosedForm cf(arm);
  ASSERT_TRUE(cf.applicable());
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  auto direction = [&] { return math::Vec3(n(rng), n(rng), n(rng)).normalized(); };
  constexpr double kPos = 0.01, kRot = 0.05;
  for (int k = 0; k < 3000; ++k) {
    const math::Pose exact = arm.ee_pose(random_joints(arm, rng));
    ASSERT_TRUE(cf.elbow_can_reach(exact, 0.0, 0.0)) << "sample " << k;
    math::Pose moved = exact;  // a target the joints meet within the slack, at its edge
    moved.position += kPos * direction();
    moved.orientation = math::Quat(Eigen::AngleAxisd(kRot, direction())) * exact.orientation;
    ASSERT_TRUE(cf.elbow_can_reach(moved, kPos, kRot)) << "sample " << k;
  }
  int rejected = 0, beyond_reach = 0;
  std::uniform_real_distribution<double> u(-0.9, 0.9);
  Joints sols[PandaClosedForm::kMaxSolutions];
  for (int k = 0; k < 1500; ++k) {
    math::Pose target;
    target.position = arm.placement().base * math::Vec3(u(rng), u(rng), 0.3 + u(rng));
    target.orientation = math::Quat(Eigen::AngleAxisd(M_PI * std::abs(u(rng)), direction()));
    if (cf.elbow_can_reach(target, 0.0, 0.0)) continue;
    ++rejected;
    const math::Vec3 wrist = target.position + target.orientation * arm.wrist_in_ee();
    beyond_reach += (wrist - arm.shoulder()).norm() > arm.reach();
    for (int i = 0; i <= 2000; ++i)
      ASSERT_EQ(cf.solve(target, arm.lower()[6] + (arm.upper()[6] - arm.lower()[6]) * i / 2000.0, sols), 0)
          << "sample " << k << " rejected but solved at joint 7 step " << i;
  }
  EXPECT_GT(rejected, 100);
  EXPECT_GT(rejected - beyond_reach, 50) << "the elbow test rejects no more than the reach bound";
}

TEST(ClosedForm, ElbowTestRejectsOnlyPosesNoJointsReach) {
  expect_elbow_test_necessary(PandaModel());
  ArmPlacement place;
  place.base.position = {-0.1, 0.2, 0.6};
  place.base.orientation = math::Quat(Eigen::AngleAxisd(0.7, math::Vec3::UnitZ()));
  expect_elbow_test_necessary(PandaModel(place));
  math::Pose nan_target;
  nan_target.position.x() = std::nan("");
  EXPECT_FALSE(PandaClosedForm(PandaModel()).elbow_can_reach(nan_target, 0.01, 0.05));
}

}  // namespace
}  // namespace rekep::robot
