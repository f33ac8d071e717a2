#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "math/spline.hpp"

using namespace rekep::math;

namespace {
Quat quat_xyzw(const nlohmann::json& q) { return Quat(q[3].get<double>(), q[0], q[1], q[2]); }
}  // namespace

// Against SciPy's splprep/splev and RotationSpline (tests/data/solve/make_spline_fixture.py).
TEST(Spline, MatchesScipySplprepAndRotationSpline) {
  std::ifstream in(std::string(REKEP_TEST_DATA) + "/solve/spline_fixture.json");
  ASSERT_TRUE(in.good());
  const nlohmann::json fx = nlohmann::json::parse(in);
  for (const auto& c : fx["cases"]) {
    std::vector<Pose> control;
    for (std::size_t i = 0; i < c["positions"].size(); ++i) {
      Pose p;
      p.position = Vec3(c["positions"][i][0], c["positions"][i][1], c["positions"][i][2]);
      p.orientation = quat_xyzw(c["quats_xyzw"][i]);
      control.push_back(p);
    }
    const std::vector<Pose> out = spline_interpolate_poses(control, c["num_steps"]);
    ASSERT_EQ(out.size(), c["num_steps"].get<std::size_t>());
    for (std::size_t s = 0; s < out.size(); ++s) {
      const Vec3 p(c["sample_positions"][s][0], c["sample_positions"][s][1], c["sample_positions"][s][2]);
      EXPECT_LT((out[s].position - p).norm(), 1e-9) << control.size() << " poses, sample " << s;
      EXPECT_LT(out[s].orientation.angularDistance(quat_xyzw(c["sample_quats_xyzw"][s])), 1e-8)
          << control.size() << " poses, sample " << s;
    }
  }
}

TEST(Spline, DropsNearDuplicatesKeepsEndsAndRejectsBadInput) {
  Pose a, b, c;
  b.position = {0.0005, 0, 0};  // within 1 mm of a: dropped
  c.position = {0.3, 0.1, 0};
  c.orientation = euler_xyz_to_quat({0, 0, 1.0});
  const std::vector<Pose> out = spline_path({a, b, c}, 0.05, 0.34);
  ASSERT_EQ(out.size(), 7u);  // max(ceil(0.316/0.05), ceil(1.0/0.34), 2)
  EXPECT_LT((out.front().position - a.position).norm(), 1e-12);
  EXPECT_LT((out.back().position - c.position).norm(), 1e-12);
  EXPECT_LT(out.back().orientation.angularDistance(c.orientation), 1e-9);
  EXPECT_LT((out[3].position - 0.5 * c.position).norm(), 1e-9);  // two points: a straight line
  EXPECT_THROW(spline_interpolate_poses({}, 5), std::invalid_argument);
  EXPECT_THROW(spline_interpolate_poses({a, c}, 1), std::invalid_argument);
  Pose bad;
  bad.position.x() = NAN;
  EXPECT_THROW(spline_interpolate_poses({a, bad}, 3), std::invalid_argument);
  EXPECT_EQ(spline_interpolate_poses({a}, 3).size(), 3u);
}
