// The Panda MJCF: it loads alone, composes into scenes with prefixes and base poses, and bad files name themselves.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cstdio>
#include <fstream>

#include "robot/kinematics.hpp"
#include "robot/mjcf.hpp"

namespace rekep::robot {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ModelError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Mjcf, ArmFileLoadsAloneWithTheExpectedStructure) {
  const ModelPtr m = load_mjcf_file(panda_arm_file());
  EXPECT_EQ(m->nq, 9);  // 7 hinges + 2 finger slides
  EXPECT_EQ(m->nu, 8);  // 7 joint servos + gripper
  const ArmNames n("");
  for (int i = 1; i <= 7; ++i) {
    EXPECT_GE(mj_name2id(m.get(), mjOBJ_JOINT, n.joint(i).c_str()), 0) << i;
    EXPECT_GE(mj_name2id(m.get(), mjOBJ_ACTUATOR, n.actuator(i).c_str()), 0) << i;
  }
  EXPECT_GE(mj_name2id(m.get(), mjOBJ_ACTUATOR, n.gripper.c_str()), 0);
  const int tendon = mj_name2id(m.get(), mjOBJ_TENDON, n.opening.c_str());
  ASSERT_GE(tendon, 0);
  EXPECT_DOUBLE_EQ(m->tendon_range[2 * tendon + 1], 0.08);
  // Franka's datasheet: the arm with its hand weighs about 18 kg.
  double mass = 0;
  for (int b = 1; b < m->nbody; ++b) mass += m->body_mass[b];
  EXPECT_NEAR(mass, 18.0, 1.0);
}

TEST(Mjcf, DualArmSceneHasTwoPrefixedArmsAtTheirBases) {
  const std::string scene = R"(<mujoco model="table"><worldbody>
      <geom name="table" type="box" size="0.4 0.6 0.02" pos="0 0 0.4"/></worldbody></mujoco>)";
  const auto arms = dual_arm_placements(1.1, 0.0);
  const ModelPtr m = load_mjcf(compose_mjcf(scene, "table.xml", arms), "table.xml");
  EXPECT_EQ(m->nq, 18);
  EXPECT_EQ(m->nu, 16);
  EXPECT_GE(mj_name2id(m.get(), mjOBJ_GEOM, "table"), 0);
  mjData* d = mj_makeData(m.get());
  mj_kinematics(m.get(), d);
  for (const auto& arm : arms) {
    const ArmNames n(arm.prefix);
    const int base = mj_name2id(m.get(), mjOBJ_BODY, n.base.c_str());
    ASSERT_GE(base, 0) << arm.prefix;
    EXPECT_NEAR((Eigen::Map<const math::Vec3>(d->xpos + 3 * base) - arm.base.position).norm(), 0, 1e-12);
    // Identical arms from one description: the EE in the base frame is the same for both.
    const int ee = mj_name2id(m.get(), mjOBJ_SITE, n.ee.c_str());
    ASSERT_GE(ee, 0);
    const math::Vec3 ee_local = arm.base.inverse() * math::Vec3(Eigen::Map<const math::Vec3>(d->site_xpos + 3 * ee));
    const ModelPtr single = load_mjcf_file(panda_arm_file());
    mjData* ds = mj_makeData(single.get());
    mj_kinematics(single.get(), ds);
    const int ee_single = mj_name2id(single.get(), mjOBJ_SITE, "ee");
    EXPECT_NEAR((ee_local - Eigen::Map<const math::Vec3>(ds->site_xpos + 3 * ee_single)).norm(), 0, 1e-9) << arm.prefix;
    mj_deleteData(ds);
  }
  // The arms face each other: left's base x axis is +x, right's is −x.
  EXPECT_NEAR(arms[0].base.rotation()(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(arms[1].base.rotation()(0, 0), -1.0, 1e-12);
  mj_deleteData(d);
}

TEST(Mjcf, JointServosTrackTwentyHertzCommands) {
  // A joint path from the reset posture, sent as 20 Hz position targets (5 mm-scale steps of 0.02 rad per joint),
  // with gravity compensated as the sim does (qfrc_applied = qfrc_bias). The servos (kv/kp = 0.1 s) lag a ramp of
  // v = 0.4 rad/s by about v·kv/kp = 0.04 rad, i.e. two commands; they settle within 1 mrad.
  const ModelPtr m = load_mjcf_file(panda_arm_file());
  mjData* d = mj_makeData(m.get());
  const Joints reset = panda_reset_posture();
  for (int j = 0; j < kArmDof; ++j) d->qpos[j] = reset[j];
  const int per_command = static_cast<int>(std::lround(0.05 / m->opt.timestep));
  double worst_lag = 0;
  Joints target = reset;
  for (int k = 0; k < 40; ++k) {
    if (k < 30) target.array() += 0.02;
    for (int j = 0; j < kArmDof; ++j) d->ctrl[j] = target[j];
    for (int s = 0; s < per_command; ++s) {
      mj_step1(m.get(), d);
      for (int j = 0; j < kArmDof; ++j) d->qfrc_applied[j] = d->qfrc_bias[j];
      mj_step2(m.get(), d);
    }
    if (k < 30) worst_lag = std::max(worst_lag, (Eigen::Map<const Joints>(d->qpos) - target).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst_lag, 0.045);
  EXPECT_LT((Eigen::Map<const Joints>(d->qpos) - target).cwiseAbs().maxCoeff(), 1e-3);
  mj_deleteData(d);
}

TEST(Mjcf, BadInputIsAnErrorNamingTheSource) {
  EXPECT_THAT(error_of([] { load_mjcf_file("/nonexistent/scene.xml"); }), HasSubstr("/nonexistent/scene.xml"));
  EXPECT_THAT(error_of([] { compose_mjcf("<mujoco><worldbody>", "broken.xml", {}); }),
              HasSubstr("broken.xml: malformed XML"));
  EXPECT_THAT(error_of([] { compose_mjcf("<robot/>", "urdf.xml", {}); }), HasSubstr("urdf.xml: not an MJCF"));
  EXPECT_THAT(
      error_of([] { compose_mjcf("<mujoco><compiler angle=\"degree\"/></mujoco>", "deg.xml", {ArmPlacement{}}); }),
      HasSubstr("deg.xml"));
  EXPECT_THAT(error_of([] {
                compose_mjcf("<mujoco/>", "twice.xml", {ArmPlacement{}, ArmPlacement{}});
              }),
              HasSubstr("share the name prefix"));
  // MuJoCo's own compile error comes through with the source name.
  const std::string bad = "<mujoco><worldbody><geom type=\"sphere\" size=\"-1\"/></worldbody></mujoco>";
  EXPECT_THAT(error_of([&] { load_mjcf(bad, "neg.xml"); }), HasSubstr("neg.xml: MuJoCo"));
  EXPECT_THAT(error_of([] { PandaModel({}, "/nonexistent/arm.xml"); }), HasSubstr("/nonexistent/arm.xml"));
  // A malformed arm file.
  const std::string path = ::testing::TempDir() + "bad_arm.xml";
  std::ofstream(path) << "<mujoco><worldbody><body name=\"link0\"></worldbody></mujoco>";
  EXPECT_THAT(error_of([&] { PandaModel({}, path); }), HasSubstr(path));
  std::remove(path.c_str());
}

}  // namespace
}  // namespace rekep::robot
