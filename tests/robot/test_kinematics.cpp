// Kinematics through MuJoCo against an independent chain: the modified-DH fixed transforms of the reference's
// Panda description (tests/data/robot/panda_dh.json) and finite differences for the Jacobian.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include <mujoco/mujoco.h>

#include "robot/kinematics.hpp"

namespace rekep::robot {
namespace {

math::Mat4 matrix(const nlohmann::json& j) {
  math::Mat4 T;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) T(r, c) = j.at(r).at(c).get<double>();
  return T;
}

struct DhChain {
  math::Mat4 base, tool;
  std::vector<math::Mat4> fixed;
  Joints lower, upper, reset;

  DhChain() {
    std::ifstream in(REKEP_TEST_DATA "/robot/panda_dh.json");
    const auto j = nlohmann::json::parse(in);
    base = matrix(j.at("base_pose"));
    tool = matrix(j.at("tool_transform"));
    for (const auto& t : j.at("joint_fixed_transforms")) fixed.push_back(matrix(t));
    for (int i = 0; i < kArmDof; ++i) {
      lower[i] = j.at("lower").at(i);
      upper[i] = j.at("upper").at(i);
      reset[i] = j.at("reset_joint_pos").at(i);
    }
  }
  math::Mat4 fk(const Joints& q) const {
    math::Mat4 T = base;
    for (int i = 0; i < kArmDof; ++i) {
      math::Mat4 Rz = math::Mat4::Identity();
      Rz.block<3, 3>(0, 0) = Eigen::AngleAxisd(q[i], math::Vec3::UnitZ()).toRotationMatrix();
      T = T * fixed[i] * Rz;
    }
    return T * tool;
  }
  Joints random(std::mt19937& rng) const {
    Joints q;
    for (int i = 0; i < kArmDof; ++i) q[i] = std::uniform_real_distribution<double>(lower[i], upper[i])(rng);
    return q;
  }
};

std::shared_ptr<const PandaModel> arm_at(const math::Mat4& base) {
  return std::make_shared<const PandaModel>(ArmPlacement{"", math::Pose::from_matrix(base)});
}

TEST(Kinematics, LimitsAndResetPostureMatchTheDescription) {
  const DhChain dh;
  const PandaModel arm;
  EXPECT_LT((arm.lower() - dh.lower).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((arm.upper() - dh.upper).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((arm.reset_posture() - dh.reset).cwiseAbs().maxCoeff(), 1e-11);
  EXPECT_DOUBLE_EQ(arm.velocity_limit()[0], 2.175);
  EXPECT_DOUBLE_EQ(arm.velocity_limit()[6], 2.61);
}

TEST(Kinematics, EndEffectorPoseMatchesTheDhChainAtRandomJoints) {
  const DhChain dh;
  const auto arm = arm_at(dh.base);
  PandaKinematics kin(arm);  // MuJoCo's mj_kinematics
  std::mt19937 rng(7);
  double worst_p = 0, worst_r = 0, worst_mj = 0;
  for (int k = 0; k < 1000; ++k) {
    const Joints q = dh.random(rng);
    const math::Mat4 T = dh.fk(q);
    const math::Pose p = arm->ee_pose(q);
    worst_p = std::max(worst_p, (p.position - T.block<3, 1>(0, 3)).norm());
    worst_r = std::max(worst_r, (p.rotation() - T.block<3, 3>(0, 0)).cwiseAbs().maxCoeff());
    const math::Pose mj = kin.site_pose(arm->ee_site(), q);
    worst_mj =
        std::max({worst_mj, (p.position - mj.position).norm(), (p.rotation() - mj.rotation()).cwiseAbs().maxCoeff()});
  }
  EXPECT_LE(worst_p, 1e-9);
  EXPECT_LE(worst_r, 1e-9);
  EXPECT_LE(worst_mj, 1e-12);
  // A base turned about a skew axis: its rotation is no signed permutation (the chain's general product).
  math::Pose skew;
  skew.position = {0.1, -0.2, 0.7};
  skew.orientation = math::Quat(Eigen::AngleAxisd(0.9, math::Vec3(1, 2, 3).normalized()));
  const auto turned = std::make_shared<const PandaModel>(ArmPlacement{"", skew});
  PandaKinematics turned_kin(turned);
  for (int k = 0; k < 200; ++k) {
    const Joints q = dh.random(rng);
    const math::Pose p = turned->ee_pose(q), mj = turned_kin.site_pose(turned->ee_site(), q);
    ASSERT_LE((p.position - mj.position).norm(), 1e-12);
    ASSERT_LE((p.rotation() - mj.rotation()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Kinematics, EndEffectorFrameConvention) {
  // At the reset posture the fingers point straight down: +x (approach) = −z world, and the fingertip centre is
  // 0.1034 m past the flange along the approach axis.
  PandaKinematics kin(std::make_shared<const PandaModel>());
  const math::Pose ee = kin.arm().ee_pose(panda_reset_posture());
  EXPECT_NEAR((ee.rotation().col(0) - math::Vec3(0, 0, -1)).norm(), 0, 1e-9);
  EXPECT_NEAR((ee.position - math::Vec3(0.30689, 0, 0.48688)).norm(), 0, 1e-4);
  const int flange = mj_name2id(kin.arm().model(), mjOBJ_SITE, "flange");
  ASSERT_GE(flange, 0);
  const math::Pose f = kin.site_pose(flange, panda_reset_posture());
  EXPECT_NEAR((f.position - ee.position - 0.1034 * math::Vec3::UnitZ()).norm(), 0, 1e-9);
}

TEST(Kinematics, JacobianMatchesMujocoJacSiteAndFiniteDifferences) {
  const DhChain dh;
  const auto arm = arm_at(dh.base);
  const mjModel* m = arm->model();
  mjData* d = mj_makeData(m);
  Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> jacp(3, m->nv), jacr(3, m->nv);
  std::mt19937 rng(11);
  const double h = 1e-6;
  for (int k = 0; k < 50; ++k) {
    const Joints q = dh.random(rng);
    Jacobian J;
    const math::Pose p0 = arm->ee_pose(q, &J);
    for (int j = 0; j < kArmDof; ++j) d->qpos[arm->qpos_address(j)] = q[j];
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mj_jacSite(m, d, jacp.data(), jacr.data(), arm->ee_site());
    for (int j = 0; j < kArmDof; ++j) {
      const int dof = m->jnt_dofadr[arm->joint_id(j)];
      EXPECT_NEAR((J.block<3, 1>(0, j) - jacp.col(dof)).norm(), 0, 1e-12) << "sample " << k << " joint " << j;
      EXPECT_NEAR((J.block<3, 1>(3, j) - jacr.col(dof)).norm(), 0, 1e-12) << "sample " << k << " joint " << j;
    }
    for (int j = 0; j < kArmDof; ++j) {
      Joints qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      const math::Pose pp = arm->ee_pose(qp), pm = arm->ee_pose(qm);
      const math::Vec3 dp = (pp.position - pm.position) / (2 * h);
      // Angular velocity from the rotation change: log(R+ R−ᵀ) / 2h, world frame.
      const Eigen::AngleAxisd aa(pp.rotation() * pm.rotation().transpose());
      const math::Vec3 dw = aa.axis() * aa.angle() / (2 * h);
      EXPECT_NEAR((J.block<3, 1>(0, j) - dp).norm(), 0, 1e-7) << "sample " << k << " joint " << j;
      EXPECT_NEAR((J.block<3, 1>(3, j) - dw).norm(), 0, 1e-7) << "sample " << k << " joint " << j;
    }
    EXPECT_NEAR((p0.position - arm->ee_pose(q).position).norm(), 0, 1e-15);
  }
  mj_deleteData(d);
}

}  // namespace
}  // namespace rekep::robot
