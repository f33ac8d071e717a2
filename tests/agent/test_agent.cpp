// Algorithm 1 against a scripted world (fake_environment.hpp): the stage sequence, the actions and grasps the
// loop issues, backtracking, the sub-goal re-check, the budgets and two arms, each from a program in the VLM's
// answer format (tests/data/agent) compiled by lang.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "agent/agent.hpp"
#include "fake_environment.hpp"
#include "lang/program.hpp"

namespace fs = std::filesystem;
using rekep::Config;
using rekep::agent::Agent;
using rekep::agent::Summary;
using rekep::math::Points3;
using rekep::math::Vec3;
using rekep::test::FakeEnvironment;
using Event = FakeEnvironment::Event;

namespace {

const Vec3 kBlock(0.1, -0.2, 0.05), kPad(0.1, 0.05, 0.0), kMarker(0.1, 0.3, 0.0);

FakeEnvironment::Object object_at(const Vec3& p) {
  FakeEnvironment::Object o;
  o.keypoints = Points3(1, 3);
  o.keypoints.row(0) = p.transpose();
  return o;
}

// One arm above the table; keypoint 0 on the block, 1 on the pad.
FakeEnvironment one_arm_world() { return FakeEnvironment({Vec3(0.0, 0.0, 0.4)}, {object_at(kBlock), object_at(kPad)}); }

rekep::lang::Program program(const std::string& name, int keypoints) {
  return rekep::lang::load_program(std::string(REKEP_TEST_DATA) + "/agent/" + name, keypoints);
}

struct Outcome {
  Summary summary;
  std::vector<nlohmann::json> log;
};

// Runs the program to its end in `env` with `cfg`, logging to a fresh folder that is read back and removed.
Outcome run(FakeEnvironment& env, const rekep::lang::Program& p, const Config& cfg = {}) {
  std::vector<std::shared_ptr<const rekep::robot::InverseKinematics>> ik;
  for (int a = 0; a < env.num_arms(); ++a) ik.push_back(std::make_shared<rekep::test::ReachAnywhereIk>());
  env.register_keypoints(env.observe().keypoints);
  Agent agent(env, p, ik, cfg);
  agent.on_stage = [&env](int s) { env.set_stage(s); };
  const fs::path dir = fs::temp_directory_path() / ("rekep_test_agent_" + std::to_string(::getpid()) + "_" +
                                                    ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::remove_all(dir);
  Outcome r;
  {
    rekep::agent::RunLog log(dir.string());
    r.summary = agent.run(log);
  }
  std::ifstream in(dir / "log.jsonl");
  for (std::string l; std::getline(in, l);) r.log.push_back(nlohmann::json::parse(l));
  fs::remove_all(dir);
  return r;
}

// carry_block.md in `env`.
Outcome carry_block(FakeEnvironment& env, const Config& cfg = {}) {
  return run(env, program("carry_block.md", 2), cfg);
}

// The default configuration with one change.
template <class F>
Config with(F change) {
  Config c;
  change(c);
  return c;
}

int count_events(const Outcome& r, const std::string& event) {
  int n = 0;
  for (const auto& l : r.log) n += l.value("event", "") == event;
  return n;
}

}  // namespace

TEST(Agent, GraspStageEndsWithTheGraspAndReleaseStageWithOpening) {
  FakeEnvironment env = one_arm_world();
  const Outcome r = carry_block(env);
  EXPECT_TRUE(r.summary.completed) << r.summary.failure;
  EXPECT_EQ(r.summary.failure, "");
  EXPECT_EQ(r.summary.stages_visited, (std::vector<int>{1, 2}));
  EXPECT_EQ(r.summary.backtracks, 0);
  // Stage 1 ends with the approach: a precise move of grasp_depth along the approach axis, then the close,
  // which takes the block.
  const auto closes = env.events_of(Event::close);
  ASSERT_EQ(closes.size(), 1u);
  EXPECT_EQ(closes[0].stage, 1);
  EXPECT_EQ(closes[0].arm, 0);
  EXPECT_EQ(closes[0].grasped, 0);
  const auto& ev = env.events();
  const auto close_at = std::find_if(ev.begin(), ev.end(), [](const Event& e) { return e.kind == Event::close; });
  ASSERT_NE(close_at, ev.begin());
  const Event& approach = *(close_at - 1);
  ASSERT_EQ(approach.kind, Event::execute);
  EXPECT_TRUE(approach.action.precise);
  // Stage 2 carried the block to 10 cm above the pad and ended by opening: the block is let go there.
  const auto opens = env.events_of(Event::open);
  ASSERT_FALSE(opens.empty());
  EXPECT_EQ(opens.back().stage, 2);
  EXPECT_FALSE(env.is_grasping(0));
  EXPECT_LT((env.keypoint(0) - (kPad + Vec3(0, 0, 0.10))).norm(), 0.02);
  // The final sleep after the last stage, then nothing more.
  EXPECT_EQ(ev.back().kind, Event::sleep);
  EXPECT_EQ(count_events(r, "stage_end"), 2);
  EXPECT_EQ(r.log.back()["event"], "end");
}

TEST(Agent, LogsEachConstraintsValueAtEveryIterationAndStageEnd) {
  // carry_block.md's constraints computed here from each logged line's end-effector and keypoints: stage 1's
  // sub-goal with the end-effector where the sub-goal puts it (half the grasp depth ahead along the approach
  // axis, +x of the gripper), stage 2's on the keypoints alone.
  FakeEnvironment env = one_arm_world();
  const Config cfg;
  const Outcome r = carry_block(env, cfg);
  ASSERT_TRUE(r.summary.completed) << r.summary.failure;
  int lines = 0;
  for (const auto& l : r.log) {
    if (!l.contains("iteration") && l.value("event", "") != "stage_end") continue;
    ASSERT_TRUE(l.contains("constraints")) << l.dump();
    ++lines;
    const std::vector<double> ee = l["ee"][0], k0 = l["keypoints"][0], k1 = l["keypoints"][1];
    const Vec3 p(ee[0], ee[1], ee[2]), block(k0[0], k0[1], k0[2]), pad(k1[0], k1[1], k1[2]);
    const Eigen::Quaterniond q(ee[6], ee[3], ee[4], ee[5]);
    const auto& c = l["constraints"];
    if (l["stage"] == 1) {
      const Vec3 at = p + 0.5 * cfg.main.grasp_depth * (q * Vec3::UnitX());
      EXPECT_NEAR(c["subgoal"]["stage1_subgoal_constraint1"].get<double>(), (at - block).norm(), 1e-12);
      EXPECT_TRUE(c["path"].empty());
    } else {
      EXPECT_NEAR(c["subgoal"]["stage2_subgoal_constraint1"].get<double>(), (block - pad - Vec3(0, 0, 0.10)).norm(),
                  1e-12);
      EXPECT_EQ(c["path"]["stage2_path_constraint1"], 0.0);  // held all along
    }
  }
  EXPECT_EQ(lines, r.summary.iterations + 2);  // and the two stage ends
  // At stage 2's end the block is where its sub-goal asks.
  const auto end =
      std::find_if(r.log.rbegin(), r.log.rend(), [](const auto& l) { return l.value("event", "") == "stage_end"; });
  ASSERT_NE(end, r.log.rend());
  EXPECT_LT((*end)["constraints"]["subgoal"]["stage2_subgoal_constraint1"].get<double>(), 0.02);
  // The summary's subgoal_at_end: each stage's largest sub-goal violation, max(0, c), as its stage_end logged it.
  std::vector<double> logged(2, -1.0);
  for (const auto& l : r.log)
    if (l.value("event", "") == "stage_end") {
      double worst = 0.0;
      for (const auto& [name, v] : l["constraints"]["subgoal"].items()) worst = std::max(worst, v.get<double>());
      logged[l["stage"].get<std::size_t>() - 1] = worst;
    }
  EXPECT_EQ(r.summary.subgoal_at_end, logged);
  EXPECT_GT(logged[0], 0.0);  // the grasp's is not exactly met
}

TEST(Agent, BacktracksWhenTheGraspedObjectIsDroppedMidStage) {
  // The block slips out of the gripper after the first action of stage 2: the path constraint (keep holding
  // keypoint 0) breaks, the loop goes back to the grasp stage, grasps again and finishes.
  FakeEnvironment env = one_arm_world();
  bool dropped = false;
  env.after_execute = [&dropped](FakeEnvironment& e, const Event& ev) {
    if (ev.stage == 2 && !dropped) {
      e.release(0);
      dropped = true;
    }
  };
  const Outcome r = carry_block(env);
  EXPECT_TRUE(dropped);
  EXPECT_TRUE(r.summary.completed) << r.summary.failure;
  EXPECT_EQ(r.summary.stages_visited, (std::vector<int>{1, 2, 1, 2}));
  EXPECT_EQ(r.summary.backtracks, 1);
  ASSERT_EQ(count_events(r, "backtrack"), 1);
  for (const auto& l : r.log)
    if (l.value("event", "") == "backtrack") {
      EXPECT_EQ(l["stage"], 2);
      EXPECT_EQ(l["to_stage"], 1);
      EXPECT_GT(l["violation"].get<double>(), 0.1);                                    // main.constraint_tolerance
      EXPECT_EQ(l["constraints"]["path"]["stage2_path_constraint1"], l["violation"]);  // the one that broke
    }
  const auto closes = env.events_of(Event::close);
  ASSERT_EQ(closes.size(), 2u);
  EXPECT_EQ(closes[1].grasped, 0);
  EXPECT_LT((env.keypoint(0) - (kPad + Vec3(0, 0, 0.10))).norm(), 0.02);
}

namespace {
// The block is pushed 10 cm along +y right after the last action of stage 1's path (its first precise action),
// before the stage ends with the grasp.
void push_block_before_the_grasp(FakeEnvironment& env, bool& pushed) {
  env.after_execute = [&pushed](FakeEnvironment& e, const Event& ev) {
    if (ev.stage == 1 && ev.action.precise && !pushed) {
      e.move_object(0, Vec3(0, 0.10, 0));
      pushed = true;
    }
  };
}
}  // namespace

TEST(Agent, SubgoalRecheckReplansWhenTheObjectMovedBeforeTheGrasp) {
  FakeEnvironment env = one_arm_world();
  bool pushed = false;
  push_block_before_the_grasp(env, pushed);
  const Outcome r = carry_block(env);
  EXPECT_TRUE(pushed);
  EXPECT_TRUE(r.summary.completed) << r.summary.failure;
  // The re-check saw the sub-goal constraint broken, re-planned to the block's new place and grasped it there:
  // no failed grasp, no backtrack.
  EXPECT_EQ(count_events(r, "recheck"), 1);
  EXPECT_EQ(r.summary.stages_visited, (std::vector<int>{1, 2}));
  EXPECT_EQ(r.summary.backtracks, 0);
  const auto closes = env.events_of(Event::close);
  ASSERT_EQ(closes.size(), 1u);
  EXPECT_EQ(closes[0].grasped, 0);
}

TEST(Agent, WithoutTheRecheckTheGraspMissesAndTheLoopBacktracks) {
  // The same push with main.subgoal_recheck_tolerance = 0 (the reference's behaviour): the stage ends where the
  // block was, the close takes nothing, and stage 2's path constraint sends the loop back.
  FakeEnvironment env = one_arm_world();
  bool pushed = false;
  push_block_before_the_grasp(env, pushed);
  const Outcome r = carry_block(env, with([](Config& c) { c.main.subgoal_recheck_tolerance = 0; }));
  EXPECT_TRUE(pushed);
  EXPECT_EQ(count_events(r, "recheck"), 0);
  const auto closes = env.events_of(Event::close);
  ASSERT_GE(closes.size(), 2u);
  EXPECT_EQ(closes[0].grasped, -1);
  EXPECT_EQ(closes.back().grasped, 0);
  EXPECT_GE(r.summary.backtracks, 1);
  EXPECT_TRUE(r.summary.completed) << r.summary.failure;
}

// The carry's last action re-configures the arm and stops 2 cm short of the sub-goal (under the re-check's 3 cm):
// the loop re-plans before it ends the stage, and the block is let go where the program asks. A miss without a
// re-configuration (a pose just out of reach) is not re-planned: it would miss the same way again.
TEST(Agent, APathEndingShortAfterAReconfigurationIsReplannedBeforeTheStageEnds) {
  for (const int reconfigurations : {1, 0}) {
    SCOPED_TRACE("reconfigurations " + std::to_string(reconfigurations));
    FakeEnvironment env = one_arm_world();
    env.stops_short = 1;
    env.short_stage = 2;
    env.short_reconfigurations = reconfigurations;
    const Outcome r = carry_block(env);
    EXPECT_TRUE(r.summary.completed) << r.summary.failure;
    EXPECT_EQ(env.stops_short, 0);  // the short stop happened
    EXPECT_EQ(count_events(r, "recheck"), reconfigurations);
    const Vec3 target = kPad + Vec3(0, 0, 0.10);
    const auto opens = env.events_of(Event::open);
    ASSERT_FALSE(opens.empty());
    // Where the block was let go: within the solver's tolerance of the target, or 2 cm short of it.
    double at_release = -1;
    for (const auto& l : r.log)
      if (l.value("event", "") == "stage_end" && l.value("stage", 0) == 2) {
        const auto& k = l.at("keypoints").at(0);
        at_release = (Vec3(k[0], k[1], k[2]) - target).norm();
      }
    if (reconfigurations > 0)
      EXPECT_LT(at_release, 0.005);
    else
      EXPECT_NEAR(at_release, 0.02, 0.005);
  }
}

TEST(Agent, IterationBudgetEndsTheRunWithItsReason) {
  FakeEnvironment env = one_arm_world();
  const Outcome r = carry_block(env, with([](Config& c) { c.main.max_iterations = 2; }));
  EXPECT_FALSE(r.summary.completed);
  EXPECT_EQ(r.summary.failure, "gave up after 2 iterations (main.max_iterations)");
  EXPECT_EQ(r.summary.iterations, 2);
  ASSERT_EQ(r.summary.subgoal_at_end.size(), 2u);
  EXPECT_TRUE(std::isnan(r.summary.subgoal_at_end[1]));  // stage 2 never ended
  EXPECT_TRUE(r.summary.to_json()["subgoal_at_end"][1].is_null());
  EXPECT_TRUE(env.events_of(Event::sleep).empty());  // the final sleep belongs to a finished program only
  EXPECT_EQ(r.log.back()["event"], "end");
}

TEST(Agent, TimeBudgetEndsTheRunWithItsReason) {
  // Each action takes 0.1 s of environment time; the budget of 0.3 s runs out within the first iteration's
  // actions (action_steps_per_iter = 5), and the run stops at the next iteration's check.
  FakeEnvironment env = one_arm_world();
  const Outcome r = carry_block(env, with([](Config& c) { c.main.max_time = 0.3; }));
  EXPECT_FALSE(r.summary.completed);
  EXPECT_EQ(r.summary.failure.rfind("gave up after ", 0), 0u) << r.summary.failure;
  EXPECT_NE(r.summary.failure.find(" s (main.max_time)"), std::string::npos) << r.summary.failure;
  EXPECT_EQ(r.summary.iterations, 1);
  EXPECT_GT(r.summary.sim_s, 0.3);
  EXPECT_LE(r.summary.sim_s, 0.3 + 5 * env.action_time + 1e-9);
}

TEST(Agent, TwoArmProgramMovesBothArmsAndOnlyTheLeftGrasps) {
  FakeEnvironment env({Vec3(0.0, -0.25, 0.4), Vec3(0.0, 0.25, 0.4)},
                      {object_at(kBlock), object_at(kPad), object_at(kMarker)});
  const Outcome r = run(env, program("two_arms.md", 3));
  EXPECT_TRUE(r.summary.completed) << r.summary.failure;
  EXPECT_EQ(r.summary.stages_visited, (std::vector<int>{1, 2}));
  for (const Event& e : env.events_of(Event::execute)) EXPECT_EQ(e.action.targets.size(), 2u);
  const auto closes = env.events_of(Event::close);
  ASSERT_EQ(closes.size(), 1u);
  EXPECT_EQ(closes[0].arm, 0);
  EXPECT_EQ(closes[0].grasped, 0);
  EXPECT_LT((env.keypoint(0) - (kPad + Vec3(0, 0, 0.10))).norm(), 0.02);
  EXPECT_LT((env.ee(1).position - (kMarker + Vec3(0, 0, 0.15))).norm(), 0.02);
  // Every plan was one joint sub-goal solve of both arms.
  for (const auto& l : r.log) {
    if (l.value("event", "") == "plan") {
      EXPECT_TRUE(l.contains("bimanual"));
    }
  }
}

// Faults of the world (issue 29 item 4): the loop ends at once with a reason that names the fault, in the summary
// and as a `fault` event, last before `end` in the log; never a crash, a hang or a run to the time budget.
void expect_fault(const Outcome& r, const std::string& reason_part) {
  EXPECT_FALSE(r.summary.completed);
  EXPECT_NE(r.summary.failure.find(reason_part), std::string::npos) << r.summary.failure;
  ASSERT_GE(r.log.size(), 2u);
  EXPECT_EQ(r.log[r.log.size() - 2]["event"], "fault");
  EXPECT_EQ(r.log[r.log.size() - 2]["reason"], r.summary.failure);
  EXPECT_LT(r.summary.sim_s, 5.0);  // far inside max_time (300 s)
}

TEST(AgentFaults, NanKeypointEndsTheRunNamingIt) {
  FakeEnvironment env = one_arm_world();
  env.after_execute = [](FakeEnvironment& e, const Event&) {
    if (e.events_of(Event::execute).size() == 3) e.object(1).keypoints(0, 1) = NAN;  // the pad's keypoint (1)
  };
  expect_fault(carry_block(env), "keypoint 1 is not finite in the observation");
}

TEST(AgentFaults, FrozenRobotEndsTheRunAfterTheStallLimit) {
  FakeEnvironment env = one_arm_world();
  env.frozen = true;
  const Outcome r = carry_block(env, with([](Config& c) { c.main.max_stalled_iterations = 4; }));
  expect_fault(r, "the robot did not move in 4 iterations while every action missed its target");
  EXPECT_NE(r.summary.failure.find("the arm does not move (frozen)"), std::string::npos) << r.summary.failure;
  EXPECT_EQ(r.summary.iterations, 4);  // the fourth iteration's actions are the fourth miss; the fifth observes it
}

TEST(AgentFaults, ObjectFallenOffTheTableEndsTheGraspStage) {
  // The block slides off the table (the fake's workspace floor is z = 0) during the approach: 0.5 m below.
  FakeEnvironment env = one_arm_world();
  env.after_execute = [](FakeEnvironment& e, const Event&) {
    if (e.events_of(Event::execute).size() == 2) e.move_object(0, Vec3(0, 0, -0.55));
  };
  const Outcome r = carry_block(env);
  expect_fault(r, "stage 1: grasp keypoint 0 at (0.1, -0.2, -0.5) lies 0.5");
  EXPECT_NE(r.summary.failure.find("outside the workspace"), std::string::npos);
}

TEST(AgentFaults, EsdfWithNanCellsEndsTheRunBeforeAnyPlan) {
  FakeEnvironment env = one_arm_world();
  const rekep::scene::GridSpec spec =
      rekep::scene::GridSpec::covering(Eigen::Vector3d(-0.5, -0.5, 0.0), Eigen::Vector3d(0.5, 0.5, 0.6), 0.05);
  std::vector<double> cells(static_cast<std::size_t>(spec.size()), -0.1);
  cells[static_cast<std::size_t>(spec.index(3, 4, 5))] = NAN;
  cells[static_cast<std::size_t>(spec.index(6, 2, 1))] = INFINITY;
  env.esdf = std::make_shared<rekep::scene::Esdf>(spec, cells);
  const Outcome r = carry_block(env);
  expect_fault(r, "the collision ESDF has 2 non-finite cells of " + std::to_string(cells.size()));
  EXPECT_TRUE(env.events_of(Event::execute).empty());  // nothing planned on it
}
