// The Panda IK: solves reachable poses to the tolerances, stays in the joint limits, is deterministic and
// thread-safe, resolves redundancy toward the reset posture, and fails cleanly on bad or unreachable targets.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <thread>

#include "helpers.hpp"
#include "robot/panda_closed_form.hpp"
#include "robot/panda_ik.hpp"

namespace rekep::robot {
namespace {

// Checks a result against an independent FK of its joints.
void expect_consistent(const PandaIk& ik, const math::Pose& target, const IkResult& r) {
  ASSERT_EQ(r.q.size(), kArmDof);
  EXPECT_TRUE(((r.q.array() >= ik.arm().lower().array()) && (r.q.array() <= ik.arm().upper().array())).all());
  const math::Pose p = ik.forward(r.q);
  EXPECT_NEAR((p.position - target.position).norm(), r.position_error, 1e-9);
  EXPECT_NEAR(math::rotation_distance(p.rotation(), target.rotation()), r.orientation_error, 1e-6);
  if (r.success) {
    EXPECT_LE(r.position_error, ik.config().position_tolerance);
    EXPECT_LE(r.orientation_error, ik.config().orientation_tolerance);
  }
}

TEST(Ik, SolvesReachablePosesFromTheResetPosture) {
  const PandaIk ik;
  std::mt19937 rng(3);
  int solved = 0;
  const int n = 300;
  for (int k = 0; k < n; ++k) {
    const math::Pose target = ik.forward(random_joints(ik.arm(), rng));
    const IkResult r = ik.solve(target, ik.reset_posture());
    expect_consistent(ik, target, r);
    solved += r.success;
  }
  EXPECT_GE(solved, 0.98 * n);
}

// The defaults' light error-based damping and 1 rad step bound (robot/config.hpp) against the plain ½|e|² damping
// and 0.4 rad bound they replaced: as many reachable poses solved from the reset posture, in fewer iterations.
TEST(Ik, DefaultDampingReachesFarTargetsInFewerIterations) {
  IkConfig heavy;
  heavy.error_damping = 1.0;
  heavy.max_step = 0.4;
  const PandaIk fast, slow(std::make_shared<const PandaModel>(), heavy);
  std::mt19937 rng(11);
  int solved_fast = 0, solved_slow = 0;
  long iterations_fast = 0, iterations_slow = 0;
  for (int k = 0; k < 300; ++k) {
    const math::Pose target = fast.forward(random_joints(fast.arm(), rng));
    const IkResult a = fast.solve(target, fast.reset_posture()), b = slow.solve(target, slow.reset_posture());
    expect_consistent(fast, target, a);
    solved_fast += a.success;
    solved_slow += b.success;
    iterations_fast += a.iterations;
    iterations_slow += b.iterations;
  }
  EXPECT_GE(solved_fast, solved_slow - 1);
  EXPECT_LT(double(iterations_fast), 0.8 * double(iterations_slow));
}

TEST(Ik, SolvesFromANearbySeedAtTightTolerances) {
  IkConfig c;
  // 20× tighter than the reference's (what arm control needs); the decaying null-space pull allows this.
  c.position_tolerance = 5e-4;
  c.orientation_tolerance = 2.5e-3;
  const PandaIk ik(std::make_shared<const PandaModel>(), c);
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (int k = 0; k < 100; ++k) {
    const Joints q = random_joints(ik.arm(), rng);
    const math::Pose target = ik.forward(q);
    Eigen::VectorXd seed = q;
    for (int j = 0; j < kArmDof; ++j) seed[j] += noise(rng);
    const IkResult r = ik.solve(target, seed);
    EXPECT_TRUE(r.success) << "pose " << k << ": error " << r.position_error << " m, " << r.orientation_error << " rad";
    expect_consistent(ik, target, r);
  }
}

TEST(Ik, SeedAtTheSolutionNeedsNoIteration) {
  const PandaIk ik;
  const math::Pose target = ik.forward(ik.reset_posture());
  const IkResult r = ik.solve(target, ik.reset_posture());
  EXPECT_TRUE(r.success);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(r.restarts, 0);
  EXPECT_LT((r.q - ik.reset_posture()).norm(), 1e-15);
}

TEST(Ik, WorksInTheWorldFrameOfAMovedBase) {
  ArmPlacement p;
  p.base.position = {-0.7, 0.2, 0.685};
  p.base.orientation = math::Quat(Eigen::AngleAxisd(2.0, math::Vec3::UnitZ()));
  const PandaIk moved(std::make_shared<const PandaModel>(p));
  const PandaIk origin;
  std::mt19937 rng(9);
  for (int k = 0; k < 20; ++k) {
    const Joints q = random_joints(origin.arm(), rng);
    const math::Pose local = origin.forward(q);
    const math::Pose world = moved.forward(q);
    EXPECT_NEAR(((p.base * local).position - world.position).norm(), 0, 1e-12);
    EXPECT_TRUE(moved.solve(world, q + Joints::Constant(0.05)).success);
  }
}

TEST(Ik, NullSpacePullKeepsSolutionsNearerTheResetPosture) {
  IkConfig pull, none;
  none.nullspace_gain = 0.0;
  pull.nullspace_gain = 0.2;
  pull.position_tolerance = none.position_tolerance = 1e-4;
  pull.orientation_tolerance = none.orientation_tolerance = 1e-3;
  const auto arm = std::make_shared<const PandaModel>();
  const PandaIk with(arm, pull), without(arm, none);
  std::mt19937 rng(13);
  std::normal_distribution<double> noise(0.0, 0.3);
  double d_with = 0, d_without = 0;
  for (int k = 0; k < 50; ++k) {
    // Targets near the reset pose, seeds displaced from it: the pull should bring the redundant joints back.
    Joints q = arm->reset_posture();
    for (int j = 0; j < kArmDof; ++j) q[j] += 0.3 * noise(rng);
    const math::Pose target = with.forward(arm->reset_posture() + 0.2 * (q - arm->reset_posture()));
    const IkResult a = with.solve(target, q), b = without.solve(target, q);
    ASSERT_TRUE(a.success && b.success) << k;
    d_with += (a.q - arm->reset_posture()).norm();
    d_without += (b.q - arm->reset_posture()).norm();
  }
  EXPECT_LT(d_with, 0.8 * d_without);
}

TEST(Ik, DeterministicAndThreadSafe) {
  const PandaIk ik;
  std::mt19937 rng(17);
  std::vector<math::Pose> targets;
  for (int k = 0; k < 64; ++k) targets.push_back(ik.forward(random_joints(ik.arm(), rng)));
  std::vector<IkResult> serial;
  for (const auto& t : targets) serial.push_back(ik.solve(t, ik.reset_posture()));
  std::vector<std::vector<IkResult>> parallel(4);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (const auto& target : targets) parallel[t].push_back(ik.solve(target, ik.reset_posture()));
    });
  for (auto& th : threads) th.join();
  for (int t = 0; t < 4; ++t)
    for (std::size_t k = 0; k < targets.size(); ++k) {
      EXPECT_EQ(parallel[t][k].q, serial[k].q);
      EXPECT_EQ(parallel[t][k].iterations, serial[k].iterations);
      EXPECT_EQ(parallel[t][k].success, serial[k].success);
    }
}

// The seed's kinematics are remembered per thread for the last seed met (PandaIk::seed_pose): answers must not
// depend on what this or another IK solved before. Two arms on other bases and two seeds, interleaved, against
// each solve alone on a new thread (nothing remembered there).
TEST(Ik, AnswersDoNotDependOnWhatTheIkSolvedBefore) {
  ArmPlacement moved;
  moved.base.position = {-0.7, 0.2, 0.685};
  const auto origin_arm = std::make_shared<const PandaModel>(), moved_arm = std::make_shared<const PandaModel>(moved);
  const PandaIk a(origin_arm), b(moved_arm);
  std::mt19937 rng(19);
  const Joints seeds[2] = {origin_arm->reset_posture(), random_joints(*origin_arm, rng)};
  for (int k = 0; k < 24; ++k) {
    const Joints q = random_joints(*origin_arm, rng);
    const Eigen::VectorXd seed = seeds[k % 2];
    for (const PandaIk* ik : {&a, &b}) {
      const math::Pose target = ik->forward(q);
      const IkResult r = ik->solve(target, seed);
      IkResult fresh;
      std::thread([&] { fresh = ik->solve(target, seed); }).join();
      EXPECT_EQ(r.q, fresh.q) << k;
      EXPECT_EQ(r.iterations, fresh.iterations) << k;
      EXPECT_EQ(r.success, fresh.success) << k;
    }
  }
}

TEST(Ik, BadAndUnreachableTargetsFailWithoutThrowing) {
  const PandaIk ik;
  math::Pose nan_target;
  nan_target.position.x() = std::nan("");
  IkResult r = ik.solve(nan_target, ik.reset_posture());
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.q, ik.reset_posture());

  math::Pose far;
  far.position = {2.0, 0.0, 0.5};
  r = ik.solve(far, ik.reset_posture());
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.restarts, ik.config().num_restarts);
  EXPECT_GT(r.position_error, 1.0);
  expect_consistent(ik, far, r);

  // A seed of the wrong size or with NaN starts from the reset posture.
  const math::Pose target = ik.forward(ik.reset_posture());
  EXPECT_TRUE(ik.solve(target, Eigen::VectorXd::Zero(3)).success);
  Eigen::VectorXd nan_seed = ik.reset_posture();
  nan_seed[2] = std::nan("");
  r = ik.solve(target, nan_seed);
  EXPECT_TRUE(r.success);
  EXPECT_EQ(r.iterations, 0);
}

// The reach screen is a necessary condition: no pose the arm can take (FK of random joints) is screened out,
// targets screened out are exactly those IK cannot solve, and targets far away are screened out.
TEST(Ik, OutOfReachNeverRejectsAReachablePoseAndAgreesWithIk) {
  const PandaIk ik;
  std::mt19937 rng(21);
  for (int k = 0; k < 2000; ++k) EXPECT_FALSE(ik.out_of_reach(ik.forward(random_joints(ik.arm(), rng))));
  // Poses around the border of the workspace: whatever is screened out, IK fails on too.
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  int screened = 0;
  for (int k = 0; k < 300; ++k) {
    math::Pose target = ik.forward(random_joints(ik.arm(), rng));
    target.position += math::Vec3(u(rng), u(rng), u(rng)) * 0.5;
    if (!ik.out_of_reach(target)) continue;
    ++screened;
    EXPECT_FALSE(ik.solve(target, ik.reset_posture()).success) << "sample " << k;
  }
  EXPECT_GT(screened, 20);
  math::Pose far;
  far.position = {2.0, 0.0, 0.5};
  EXPECT_TRUE(ik.out_of_reach(far));
  far.position.x() = std::nan("");
  EXPECT_TRUE(ik.out_of_reach(far));
}

// The closed-form reachability test (ik.closed_form_reachability): the seed's descent as solve(), the restarts in
// closed form at 19 joint-7 angles. Nearly every pose the arm takes is found reachable (a pose reachable only in a
// narrow band of joint 7 between those angles is not), a success's joints reproduce the target, and on poses
// around the border of the workspace it agrees with the numeric restarts on nearly all.
TEST(Ik, ClosedFormReachabilityAgreesWithTheDescents) {
  IkConfig c;
  c.closed_form_reachability = true;
  const PandaIk cf(std::make_shared<const PandaModel>(), c), numeric;
  std::mt19937 rng(8);
  int restarted = 0, missed = 0;
  for (int k = 0; k < 1000; ++k) {
    const math::Pose target = cf.forward(random_joints(cf.arm(), rng));
    const IkResult a = cf.solve_if_reachable(target, cf.reset_posture());
    if (!a.success) {
      ++missed;
      continue;
    }
    const math::Pose at = cf.forward(a.q);
    EXPECT_LE((at.position - target.position).norm(), c.position_tolerance);
    EXPECT_LE(math::rotation_distance(at.rotation(), target.rotation()), c.orientation_tolerance);
    const IkResult b = numeric.solve(target, numeric.reset_posture());
    if (a.restarts == 0) {
      EXPECT_EQ(b.restarts, 0);
      EXPECT_EQ(a.q, b.q);  // the same descent
    } else {
      ++restarted;
    }
  }
  EXPECT_GT(restarted, 0);
  EXPECT_LE(missed, 10) << "of 1000 reachable poses";
  math::Pose far;
  far.position = {2.0, 0.0, 0.5};
  EXPECT_FALSE(cf.solve_if_reachable(far, cf.reset_posture()).success);
  // Around the border of the workspace. They may differ: the closed-form restarts try 19 joint-7 angles
  // exactly, the numeric ones move joint 7 freely but stop at a tolerance.
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int failed = 0, differ = 0;
  for (int k = 0; k < 400; ++k) {
    math::Pose target = cf.forward(random_joints(cf.arm(), rng));
    target.position += math::Vec3(u(rng), u(rng), u(rng)) * 0.3;
    const bool a = cf.solve_if_reachable(target, cf.reset_posture()).success;
    const bool b = numeric.solve(target, numeric.reset_posture()).success;
    failed += !a;
    differ += a != b;
  }
  std::printf("reachable poses missed %d of 1000; border poses: %d of 400 failed, %d disagree with the descents\n",
              missed, failed, differ);
  EXPECT_GT(failed, 20);
  EXPECT_LE(differ, 400 / 20);
}

// The solvers' failure test (ik.closed_form_failure_test, on by default): after a failed seed descent the numeric
// restarts run only if the closed form solves the target at one of 57 joint-7 angles (19 bands × 3). Around the
// border of the workspace: every success is the numeric restarts' own (same joints, same restart), every skipped
// target has no closed-form solution at those angles (checked here at the same angles, independently computed),
// the skipped failures cost fewer iterations, and a minority of the targets solved after restarts are lost: those
// the restarts solve only within the tolerances (13 of 80 here, 30 cm around the workspace's border; 14 of 257 in
// stage 2's first sub-goal solve of the pen task).
TEST(Ik, ClosedFormFailureTestSkipsOnlyTargetsWithoutAnExactSolution) {
  IkConfig all_restarts;
  all_restarts.closed_form_failure_test = false;
  const auto arm = std::make_shared<const PandaModel>();
  const PandaIk screened(arm), numeric(arm, all_restarts);
  const PandaClosedForm cf(*arm);
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int skipped = 0, lost = 0, solved_after_restarts = 0;
  Joints out[PandaClosedForm::kMaxSolutions];
  for (int k = 0; k < 600; ++k) {
    math::Pose target = screened.forward(random_joints(*arm, rng));
    target.position += math::Vec3(u(rng), u(rng), u(rng)) * 0.3;
    const IkResult a = screened.solve_if_reachable(target, arm->reset_posture());
    const IkResult b = numeric.solve_if_reachable(target, arm->reset_posture());
    solved_after_restarts += b.success && b.restarts > 0;
    if (a.success) {
      EXPECT_TRUE(b.success) << k;
      EXPECT_EQ(a.q, b.q) << k;
      EXPECT_EQ(a.restarts, b.restarts) << k;
      continue;
    }
    if (a.iterations == b.iterations) {  // the same failure (out of reach, or every restart failed)
      EXPECT_FALSE(b.success) << k;
      continue;
    }
    ++skipped;
    lost += b.success;
    EXPECT_LT(a.iterations, b.iterations) << k;
    const double lo = arm->lower()[6], range = arm->upper()[6] - lo;
    for (int i = 0; i < 57; ++i) EXPECT_EQ(cf.solve(target, lo + (i + 0.5) * range / 57, out), 0) << k << " at " << i;
  }
  std::printf("skipped %d targets' restarts; lost %d of %d solved after restarts\n", skipped, lost,
              solved_after_restarts);
  EXPECT_GT(skipped, 20);
  EXPECT_LE(lost, solved_after_restarts / 4);
}

}  // namespace
}  // namespace rekep::robot
