#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "math/bounds.hpp"
#include "math/pose.hpp"
#include "math/sampling.hpp"

using namespace rekep::math;

namespace {
Mat3 rx(double a) { return Eigen::AngleAxisd(a, Vec3::UnitX()).toRotationMatrix(); }
Mat3 ry(double a) { return Eigen::AngleAxisd(a, Vec3::UnitY()).toRotationMatrix(); }
Mat3 rz(double a) { return Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix(); }
}  // namespace

TEST(Euler, ExtrinsicXyzIsRzRyRx) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 e(u(rng), u(rng), u(rng));
    EXPECT_LT((euler_xyz_to_matrix(e) - rz(e.z()) * ry(e.y()) * rx(e.x())).norm(), 1e-12);
  }
}

TEST(Euler, MatrixToEulerRoundTrip) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 e(u(rng), u(rng) / 2, u(rng));
    const Vec3 back = matrix_to_euler_xyz(euler_xyz_to_matrix(e));
    EXPECT_LT((back - e).norm(), 1e-9) << e.transpose();
  }
}

TEST(Pose, Pose7AndMatrixAgree) {
  const Pose p = Pose::from_pose6((Pose6() << 0.1, -0.2, 0.3, 0.4, -0.5, 0.6).finished());
  const Pose q = Pose::from_pose7(p.pose7());
  EXPECT_LT((p.matrix() - q.matrix()).norm(), 1e-15);
  EXPECT_LT((Pose::from_matrix(p.matrix()).matrix() - p.matrix()).norm(), 1e-14);
  const Vec3 x(0.3, 0.2, 0.1);
  EXPECT_LT(((p.inverse() * p) * x - x).norm(), 1e-15);
  EXPECT_LT((p * x - (p.matrix() * x.homogeneous()).head<3>()).norm(), 1e-15);
}

TEST(Pose, BadPose7IsAnError) {
  Pose7 z = Pose7::Zero();
  EXPECT_THROW(Pose::from_pose7(z), std::invalid_argument);
  z[6] = NAN;
  EXPECT_THROW(Pose::from_pose7(z), std::invalid_argument);
}

TEST(Rotation, DistanceIsTheAngle) {
  EXPECT_NEAR(rotation_distance(Mat3::Identity(), rz(0.7)), 0.7, 1e-12);
  EXPECT_NEAR(rotation_distance(rx(0.2), rx(-0.3)), 0.5, 1e-12);
  EXPECT_NEAR(rotation_distance(Mat3::Identity(), rz(M_PI)), M_PI, 1e-7);
}

TEST(Interpolation, StepsAsTheReference) {
  Pose a, b;
  b.position = {0.26, 0, 0};
  EXPECT_EQ(linear_interpolation_steps(a, b, 0.05, 0.34), 6);  // ceil(5.2)
  b.position = {0.0, 0, 0};
  EXPECT_EQ(linear_interpolation_steps(a, b, 0.05, 0.34), 2);  // at least 2
  b.orientation = Quat(Eigen::AngleAxisd(1.0, Vec3::UnitY()));
  EXPECT_EQ(linear_interpolation_steps(a, b, 0.05, 0.34), 3);  // ceil(2.94)
  const Pose m = interpolate(a, b, 0.5);
  EXPECT_NEAR(rotation_distance(a.orientation, m.orientation), 0.5, 1e-12);
}

TEST(Bounds, NormaliseRoundTrip) {
  Bounds b{Eigen::Vector3d(-1, 0, 2), Eigen::Vector3d(1, 4, 3)};
  b.validate();
  const Eigen::VectorXd v = Eigen::Vector3d(0, 1, 2.5);
  EXPECT_LT((normalize(v, b) - Eigen::Vector3d(0, -0.5, 0)).norm(), 1e-15);
  EXPECT_LT((normalize(v, b, NormalRange::unit) - Eigen::Vector3d(0.5, 0.25, 0.5)).norm(), 1e-15);
  EXPECT_LT((unnormalize(normalize(v, b), b) - v).norm(), 1e-15);
  EXPECT_LT((unnormalize(normalize(v, b, NormalRange::unit), b, NormalRange::unit) - v).norm(), 1e-15);
  Bounds bad{Eigen::Vector2d(0, 1), Eigen::Vector2d(1, 1)};
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(Sampling, FarthestPointsOnALine) {
  Points3 p(5, 3);
  p << 0, 0, 0, 1, 0, 0, 2, 0, 0, 3, 0, 0, 10, 0, 0;
  const auto idx = farthest_point_sampling(p, 3);
  ASSERT_EQ(idx.size(), 3u);
  EXPECT_EQ(idx[0], 0);
  EXPECT_EQ(idx[1], 4);
  EXPECT_EQ(idx[2], 3);  // min distance to {0, 10}: 1→1, 2→2, 3→3: the farthest is 3
}
