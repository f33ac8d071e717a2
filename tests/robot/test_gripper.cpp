// Gripper collision points: on the surfaces of the hand's and fingers' primitives, in the EE frame, moving with
// the fingers as the gripper opens.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <stdexcept>

#include "robot/gripper.hpp"

namespace rekep::robot {
namespace {

TEST(GripperPoints, AboutAHundredPointsBehindTheFingertips) {
  const GripperPoints g = gripper_collision_points();  // fully open, default spacing
  EXPECT_GE(g.points.cols(), 60);
  EXPECT_LE(g.points.cols(), 200);
  ASSERT_EQ(g.geom.size(), g.points.cols());
  // The fingertip centre is the EE origin and +x points out of the fingers: nothing lies beyond the tips.
  EXPECT_LE(g.points.row(0).maxCoeff(), 1e-9);
  EXPECT_NEAR(g.points.row(0).maxCoeff(), 0.0, 1e-9);  // the finger tips' faces
  // The hand reaches back to the flange, 0.1034 m behind the fingertips.
  EXPECT_NEAR(g.points.row(0).minCoeff(), -0.1034, 1e-9);
  // The hand is about 0.2 m wide along the closing axis.
  EXPECT_NEAR(g.points.row(1).maxCoeff() - g.points.row(1).minCoeff(), 0.2, 0.01);
}

TEST(GripperPoints, PointsLieOnTheirPrimitivesSurfaces) {
  const double opening = 0.05;
  const GripperPoints g = gripper_collision_points(opening, 0.02);
  // Independent check in MuJoCo: a ray cast from outside toward each point, along the direction from the geom's
  // centre, hits that geom at the point.
  const ModelPtr model = load_mjcf(arms_mjcf({ArmPlacement{}}), "arm");
  const mjModel* m = model.get();
  mjData* d = mj_makeData(m);
  for (const char* f : {"finger_joint1", "finger_joint2"})
    d->qpos[m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, f)]] = opening / 2;
  mj_kinematics(m, d);
  const int ee = mj_name2id(m, mjOBJ_SITE, "ee");
  math::Pose ee_pose;
  ee_pose.position = Eigen::Map<const math::Vec3>(d->site_xpos + 3 * ee);
  ee_pose.orientation =
      math::Quat(math::Mat3(Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->site_xmat + 9 * ee)));
  int checked = 0;
  for (Eigen::Index i = 0; i < g.points.cols(); ++i) {
    const math::Vec3 p = ee_pose * math::Vec3(g.points.col(i));
    const int geom = g.geom[i];
    const math::Vec3 centre = Eigen::Map<const math::Vec3>(d->geom_xpos + 3 * geom);
    const math::Vec3 dir = (p - centre).normalized();
    const math::Vec3 start = p + 0.5 * dir;
    const math::Vec3 back = -dir;
    const mjtByte groups[6] = {1, 0, 0, 1, 0, 0};  // groups 0 (fingers) and 3 (the arm's collision geoms)
    int hit = -1;
    const double dist = mj_ray(m, d, start.data(), back.data(), groups, 1, -1, &hit);
    if (hit != geom) continue;  // another geom in front (points inside a neighbour's volume are allowed)
    EXPECT_NEAR(dist, 0.5, 1e-6) << "point " << i << " on geom " << geom;
    ++checked;
  }
  EXPECT_GE(checked, 0.5 * g.points.cols());
  mj_deleteData(d);
}

TEST(GripperPoints, FingerPointsFollowTheOpening) {
  const GripperPoints closed = gripper_collision_points(0.0, 0.02), open = gripper_collision_points(0.08, 0.02);
  ASSERT_EQ(closed.points.cols(), open.points.cols());
  const ModelPtr model = load_mjcf(arms_mjcf({ArmPlacement{}}), "arm");
  const int f1 = mj_name2id(model.get(), mjOBJ_BODY, "finger1"), f2 = mj_name2id(model.get(), mjOBJ_BODY, "finger2");
  int fingers = 0;
  for (Eigen::Index i = 0; i < open.points.cols(); ++i) {
    const int body = model->geom_bodyid[open.geom[i]];
    const math::Vec3 shift = open.points.col(i) - closed.points.col(i);
    if (body == f1 || body == f2) {
      // Each finger slides 0.04 m along the closing axis (±y), in opposite directions.
      EXPECT_NEAR(std::abs(shift.y()), 0.04, 1e-9);
      EXPECT_NEAR(shift.x(), 0.0, 1e-9);
      EXPECT_NEAR(shift.z(), 0.0, 1e-9);
      ++fingers;
    } else {
      EXPECT_NEAR(shift.norm(), 0.0, 1e-12);
    }
  }
  EXPECT_GT(fingers, 10);
}

TEST(GripperPoints, BadArgumentsAreErrors) {
  EXPECT_THROW(gripper_collision_points(0.1, 0.02), std::invalid_argument);
  EXPECT_THROW(gripper_collision_points(0.04, 0.0), std::invalid_argument);
  EXPECT_THROW(gripper_collision_points(0.04, 0.02, "/nonexistent/arm.xml"), ModelError);
}

}  // namespace
}  // namespace rekep::robot
