// The success condition kinds (sim::SuccessCondition) on a small test world (tests/data/sim/conditions): each
// kind passes and fails on poses set by hand, reports its measured values, and its loader errors name the key.
#include <gtest/gtest.h>

#include <mujoco/mujoco.h>

#include "edited_task.hpp"
#include "sim/mujoco_env.hpp"

namespace rekep::sim {
namespace {

namespace fs = std::filesystem;
const fs::path kDir = fs::path(REKEP_SOURCE_DIR) / "tests" / "data" / "sim" / "conditions";
constexpr int kBlock = 0, kTray = 1;

const ConditionReport& condition(const SuccessReport& r, const std::string& name) {
  for (const ConditionReport& c : r.conditions)
    if (c.name == name) return c;
  throw std::out_of_range("no condition " + name);
}

math::Pose at(const Eigen::Vector3d& p, double yaw = 0, double roll = 0) {
  math::Pose q;
  q.position = p;
  q.orientation =
      math::Quat(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
  return q;
}

// Moves the block and the beads into the tray and lets them settle.
void fill_tray(MujocoEnv& env) {
  const Eigen::Vector3d tray = env.object_pose(kTray).position;
  env.set_object_pose(kBlock, at(tray + Eigen::Vector3d(0, 0, 0.035)));
  const mjModel* m = env.model();
  for (int i = 0; i < 3; ++i) {
    const int b = mj_name2id(m, mjOBJ_BODY, ("bead" + std::to_string(i)).c_str());
    mjData* d = const_cast<mjData*>(env.data());
    const int q = m->jnt_qposadr[m->body_jntadr[b]];
    d->qpos[q] = tray.x() - 0.05 + 0.05 * i;
    d->qpos[q + 1] = tray.y() + 0.05;
    d->qpos[q + 2] = tray.z() + 0.03;
  }
  env.sleep(0.5);
}

// A copy of the test task with `from` replaced by `to` in its task.yaml, removed when it goes out of scope.
testing::EditedTask edited(const std::string& name, const std::string& from, const std::string& to) {
  return testing::edited_task(kDir, "conditions_" + name, [&](std::string s) {
    const auto i = s.find(from);
    EXPECT_NE(i, std::string::npos) << from;
    if (i != std::string::npos) s.replace(i, from.size(), to);
    return s;
  });
}

TEST(Conditions, LoadAsAList) {
  const Task t = load_task(kDir);
  ASSERT_EQ(t.success.size(), 5u);
  EXPECT_EQ(t.success[0].kind, ConditionKind::inside_region);
  EXPECT_EQ(t.success[0].points.size(), 2u);
  EXPECT_TRUE(t.success[0].released);
  EXPECT_EQ(t.success[1].kind, ConditionKind::not_disturbed);
  EXPECT_EQ(t.success[1].bodies, std::vector<std::string>{"tray"});
  EXPECT_NEAR(t.success[1].max_rotation, 5 * M_PI / 180, 1e-12);
  EXPECT_EQ(t.success[2].kind, ConditionKind::particles_in);
  EXPECT_EQ(t.success[3].kind, ConditionKind::aligned);
  EXPECT_EQ(t.success[4].kind, ConditionKind::upright);
  EXPECT_EQ(t.success[4].frame, kTray);
}

TEST(Conditions, EachFailsWithItsMeasuredValuesThenPasses) {
  auto env = make_panda_env(load_task(kDir));
  SuccessReport r = env->check_success();
  EXPECT_FALSE(r.success);
  // The block lies beside the tray, the beads on the table.
  EXPECT_FALSE(condition(r, "block_in_tray").passed);
  EXPECT_GT(condition(r, "block_in_tray").value("outside"), 0.2);
  EXPECT_NE(r.message.find("block_in_tray (inside_region): a point is"), std::string::npos) << r.message;
  EXPECT_EQ(condition(r, "beads_in_tray").value("inside"), 0);
  EXPECT_NE(r.message.find("0 of 3 particles inside"), std::string::npos) << r.message;
  EXPECT_FALSE(condition(r, "block_along_x").passed);
  EXPECT_TRUE(condition(r, "tray_still").passed) << r.message;
  EXPECT_TRUE(condition(r, "block_flat").passed) << r.message;

  fill_tray(*env);
  r = env->check_success();
  EXPECT_TRUE(r.success) << r.message;
  EXPECT_TRUE(r.message.empty());
  EXPECT_EQ(condition(r, "beads_in_tray").value("fraction"), 1.0);
  EXPECT_LT(condition(r, "block_along_x").value("distance"), 0.02);
  EXPECT_LT(condition(r, "block_along_x").value("angle_deg"), 1.0);

  // Turned 30 degrees in the tray: inside still, no longer along the line.
  env->set_object_pose(kBlock, at(env->object_pose(kTray).position + Eigen::Vector3d(0, 0, 0.03), 30 * M_PI / 180));
  r = env->check_success();
  EXPECT_NEAR(condition(r, "block_along_x").value("angle_deg"), 30.0, 0.5);
  EXPECT_NE(r.message.find("block_along_x (aligned): "), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("at 30"), std::string::npos) << r.message;
  EXPECT_TRUE(condition(r, "block_in_tray").passed) << r.message;
}

TEST(Conditions, NotDisturbedRemembersTheLargestMotion) {
  auto env = make_panda_env(load_task(kDir));
  const math::Pose start = env->object_pose(kTray);
  math::Pose moved = start;
  moved.position.x() += 0.05;
  env->set_object_pose(kTray, moved);
  env->sleep(0.1);
  env->set_object_pose(kTray, start);  // put back: the motion is remembered
  env->sleep(0.1);
  SuccessReport r = env->check_success();
  EXPECT_NEAR(condition(r, "tray_still").value("displacement"), 0.05, 0.005);
  EXPECT_NE(r.message.find("tray_still (not_disturbed): moved 0.05"), std::string::npos) << r.message;
  env->reset();
  EXPECT_TRUE(condition(env->check_success(), "tray_still").passed);
}

TEST(Conditions, NotDisturbedMeasuresTheArmsContactForce) {
  auto env = make_panda_env(load_task(kDir));
  // Gripper pointing down, pressed onto the tray's near wall.
  Eigen::Matrix3d R;
  R.col(0) = -Eigen::Vector3d::UnitZ();
  R.col(1) = Eigen::Vector3d::UnitY();
  R.col(2) = R.col(0).cross(R.col(1));
  agent::Action a;
  math::Pose t;
  t.orientation = math::Quat(R);
  t.position = env->object_pose(kTray).position + Eigen::Vector3d(-0.085, 0, 0.15);
  a.targets = {t};
  env->execute(a);
  EXPECT_TRUE(condition(env->check_success(), "tray_still").passed) << env->check_success().message;
  a.targets[0].position.z() = env->object_pose(kTray).position.z() + 0.02;
  env->execute(a);
  const ConditionReport c = condition(env->check_success(), "tray_still");
  EXPECT_GT(c.value("contact_force"), 5.0);
  EXPECT_NE(c.message.find("the arm pushed them with"), std::string::npos) << c.message;
  // When and where: during the press (after the first motion), an arm geom on one of the tray's.
  EXPECT_GT(c.value("contact_force_time_s"), 0.0);
  EXPECT_NE(c.message.find(") on "), std::string::npos) << c.message;
  EXPECT_NE(c.message.find(" (tray)"), std::string::npos) << c.message;
}

TEST(Conditions, UprightCountsTiltOnlyAwayFromTheFrameObject) {
  auto env = make_panda_env(load_task(kDir));
  const Eigen::Vector3d tray = env->object_pose(kTray).position;
  // On its side over the tray: allowed there.
  env->set_object_pose(kBlock, at(tray + Eigen::Vector3d(0, 0, 0.1), 0, M_PI / 2));
  env->sleep(0.05);
  EXPECT_TRUE(condition(env->check_success(), "block_flat").passed);
  // On its side away from the tray: remembered after it is put flat again.
  env->set_object_pose(kBlock, at(tray + Eigen::Vector3d(0, -0.3, 0.1), 0, M_PI / 2));
  env->sleep(0.05);
  env->set_object_pose(kBlock, at(tray + Eigen::Vector3d(0, -0.3, 0.03)));
  env->sleep(0.05);
  const ConditionReport c = condition(env->check_success(), "block_flat");
  EXPECT_NEAR(c.value("max_tilt_deg"), 90.0, 1.0);
  EXPECT_NE(c.message.find("block_flat (upright): tilted up to 9"), std::string::npos) << c.message;
}

TEST(Conditions, NoSelfCollisionCountsContactsBetweenTheTwoArms) {
  // The dual-arm platform of tasks/pack_shoes: apart at reset; then the left hand is sent to where the right one
  // is, and the arms overlap on the way (the physics lets one arm pass through the other; the condition sees it).
  auto env = make_panda_env(load_task(fs::path(REKEP_SOURCE_DIR) / "tasks" / "pack_shoes"));
  ASSERT_EQ(env->num_arms(), 2);
  env->sleep(0.2);
  EXPECT_TRUE(condition(env->check_success(), "no_self_collision").passed);
  EXPECT_EQ(condition(env->check_success(), "no_self_collision").value("contact_steps"), 0.0);
  const agent::Observation o = env->observe();
  agent::Action a;
  a.targets = {o.arms[1].ee_pose, o.arms[1].ee_pose};
  env->execute(a);
  const ConditionReport c = condition(env->check_success(), "no_self_collision");
  EXPECT_FALSE(c.passed);
  EXPECT_GT(c.value("contact_time_s"), 0.0);
  EXPECT_GT(c.value("depth"), 0.0);
  EXPECT_GT(c.value("contact_steps"), 0.0);
  EXPECT_NE(c.message.find("the arms overlapped for"), std::string::npos) << c.message;
  EXPECT_NE(c.message.find("(left_"), std::string::npos) << c.message;  // a geom of each arm, by its body
  EXPECT_NE(c.message.find("(right_"), std::string::npos) << c.message;
}

TEST(Conditions, ErrorsNameTheFileAndKey) {
  struct Case {
    std::string from, to, expect;
  };
  const std::vector<Case> cases = {
      {"kind: aligned", "kind: parallel", "success[3].kind: unknown kind 'parallel'"},
      {"    frame: tray\n    min: [-0.08, -0.08, 0.0]\n    max: [0.08, 0.08, 0.06]\n    released",
       "    min: [-0.08, -0.08, 0.0]\n    max: [0.08, 0.08, 0.06]\n    released", "success[0]: missing key 'frame'"},
      {"    max_displacement: 0.01\n    max_rotation_deg: 5\n    max_contact_force: 5\n", "", "give at least one of"},
      {"min_fraction: 0.6", "min_fraction: 1.5", "success[2].min_fraction: must lie in (0, 1]"},
      {"max_angle_deg: 10", "max_angle: 10", "success[3]: unknown key 'max_angle'"},
      {"name: block_flat", "name: block_in_tray", "two conditions named 'block_in_tray'"},
      {"frame: tray\n    near_radius: 0.12", "near_radius: 0.12", "needs 'frame'"},
      {"  - name: block_in_tray\n", "  - name: arms_apart\n    kind: no_self_collision\n  - name: block_in_tray\n",
       "success[0]: needs two arms (the task has 1)"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    std::string e;
    const auto dir = edited("bad" + std::to_string(i), cases[i].from, cases[i].to);
    try {
      load_task(dir);
    } catch (const TaskError& x) {
      e = x.what();
    }
    EXPECT_NE(e.find(cases[i].expect), std::string::npos) << "case " << i << ": " << e;
    EXPECT_NE(e.find("task.yaml"), std::string::npos) << e;
  }
  // Names checked against the scene when the world is built.
  for (const auto& [from, to, expect] : std::vector<Case>{
           {"bodies: [tray]", "bodies: [shelf]", "success[1] (tray_still).bodies: the scene has no body 'shelf'"},
           {"particles: bead", "particles: tea", "no free body of the scene is named 'tea"}}) {
    std::string e;
    const auto dir = edited("scene_" + to.substr(0, 5), from, to);
    try {
      make_panda_env(load_task(dir));
    } catch (const TaskError& x) {
      e = x.what();
    }
    EXPECT_NE(e.find(expect), std::string::npos) << e;
    EXPECT_NE(e.find("task.yaml"), std::string::npos) << e;
  }
}

}  // namespace
}  // namespace rekep::sim
