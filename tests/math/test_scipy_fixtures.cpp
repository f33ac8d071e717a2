// Pose conversions against SciPy 1.10 (fixtures made by tests/data/math/make_fixtures.py): ≥ 1000 random cases
// each plus rotations at and near gimbal lock, to 1e-12.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "math/pose.hpp"

using namespace rekep::math;
using nlohmann::json;

namespace {

const json& fixtures() {
  static const json j = [] {
    std::ifstream in(REKEP_TEST_DATA "/math/scipy_rotations.json");
    if (!in) throw std::runtime_error("missing " REKEP_TEST_DATA "/math/scipy_rotations.json");
    return json::parse(in);
  }();
  return j;
}

Quat quat_xyzw(const json& a) {
  return Quat(a[3].get<double>(), a[0].get<double>(), a[1].get<double>(), a[2].get<double>());
}

double angle_diff(double a, double b) { return std::abs(std::remainder(a - b, 2 * M_PI)); }

}  // namespace

TEST(SciPy, FromEulerQuaternionAndMatrix) {
  const json& f = fixtures()["from_euler"];
  const std::size_t n = f["euler"].size();
  ASSERT_GE(n, 1000u);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 e(f["euler"][i][0], f["euler"][i][1], f["euler"][i][2]);
    const Quat q = euler_xyz_to_quat(e);
    const Quat ref = quat_xyzw(f["quat_xyzw"][i]);
    EXPECT_LT((q.coeffs() - ref.coeffs()).norm(), 1e-12) << "case " << i << " euler " << e.transpose();
    const Mat3 m = euler_xyz_to_matrix(e);
    for (int k = 0; k < 9; ++k) EXPECT_NEAR(m(k / 3, k % 3), f["matrix"][i][k].get<double>(), 1e-12) << "case " << i;
  }
}

TEST(SciPy, AsEulerIncludingGimbalLock) {
  const json& f = fixtures()["as_euler"];
  const std::size_t n = f["quat_xyzw"].size();
  ASSERT_GE(n, 1000u);
  int gimbal = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Quat q = quat_xyzw(f["quat_xyzw"][i]);
    const Vec3 e = quat_to_euler_xyz(q);
    const Vec3 ref(f["euler"][i][0], f["euler"][i][1], f["euler"][i][2]);
    if (std::abs(std::abs(ref.y()) - M_PI / 2) < 1e-6) ++gimbal;
    // Angles are compared modulo 2π: ±π are the same angle and SciPy's wrap can land on either.
    for (int k = 0; k < 3; ++k)
      EXPECT_LT(angle_diff(e[k], ref[k]), 1e-12)
          << "case " << i << " got " << e.transpose() << " scipy " << ref.transpose();
    // The angles must describe the same rotation whatever the branch.
    EXPECT_LT((euler_xyz_to_matrix(e) - quat_to_matrix(q)).norm(), 1e-6)
        << "case " << i;  // in lock: SciPy drops ≤ 1e-7 rad
  }
  EXPECT_GE(gimbal, 50);  // the near-gimbal-lock cases are really there
}

TEST(SciPy, FromMatrixQuaternionSign) {
  const json& f = fixtures();
  const std::size_t n = f["from_matrix"]["quat_xyzw"].size();
  for (std::size_t i = 0; i < n; ++i) {
    const Mat3 m = quat_to_matrix(quat_xyzw(f["as_euler"]["quat_xyzw"][i]));
    const Quat q = matrix_to_quat(m);
    const Quat ref = quat_xyzw(f["from_matrix"]["quat_xyzw"][i]);
    EXPECT_LT((q.coeffs() - ref.coeffs()).norm(), 1e-12) << "case " << i;
  }
}

TEST(SciPy, RotationDistance) {
  const json& f = fixtures()["rotation_distance"];
  for (std::size_t i = 0; i < f["angle"].size(); ++i) {
    const double d = rotation_distance(quat_xyzw(f["P_quat"][i]), quat_xyzw(f["Q_quat"][i]));
    EXPECT_NEAR(d, f["angle"][i].get<double>(), 1e-12) << "case " << i;
  }
}
