// The pen-in-holder world as agent::Environment: control reaches targets (and reports what it cannot reach),
// assisted grasping welds and releases, keypoints snap to surfaces and follow their object, the ESDF equals the
// exact signed distances and is cached, seeded resets, disturbances, the success criterion, video.
#include <gtest/gtest.h>

#include <mujoco/mujoco.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "scene/primitive.hpp"
#include "sim/mujoco_env.hpp"
#include "sim/renderer.hpp"

namespace rekep::sim {
namespace {

namespace fs = std::filesystem;
const fs::path kPen = fs::path(REKEP_SOURCE_DIR) / "tasks" / "pen";
constexpr int kPenId = 0, kHolderId = 1;

// Top-down end-effector orientation: approach (+x) pointing down, closing axis (+y) along `closing`.
math::Quat top_down(const Eigen::Vector3d& closing = Eigen::Vector3d::UnitX()) {
  Eigen::Matrix3d R;
  R.col(0) = -Eigen::Vector3d::UnitZ();
  R.col(1) = closing.normalized();
  R.col(2) = R.col(0).cross(R.col(1));
  return math::Quat(R);
}

agent::Action action(const Eigen::Vector3d& p, const math::Quat& q, agent::Gripper g = agent::Gripper::keep,
                     bool precise = false) {
  agent::Action a;
  math::Pose t;
  t.position = p;
  t.orientation = q;
  a.targets = {t};
  a.gripper = g;
  a.precise = precise;
  return a;
}

// Grasps the pen at its grasp end (keypoint 1) from above, the fingers closing across the pen.
void grasp_pen(MujocoEnv& env) {
  const Eigen::Vector3d grasp = env.annotated_keypoints().row(1).transpose() -
                                0.02 * (env.object_pose(kPenId).orientation * Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d axis = env.object_pose(kPenId).orientation * Eigen::Vector3d::UnitZ();
  const math::Quat q = top_down(Eigen::Vector3d::UnitZ().cross(axis));
  env.execute(action(grasp + Eigen::Vector3d(0, 0, 0.10), q, agent::Gripper::open));
  env.execute(action(grasp, q, agent::Gripper::keep, true));
  env.close_gripper(0);
}

std::unique_ptr<MujocoEnv> pen_env() { return make_panda_env(load_task(kPen)); }

TEST(Env, ReachesTargetsInFreeSpace) {
  auto env = pen_env();
  const std::vector<Eigen::Vector3d> targets = {{-0.25, -0.15, 0.85}, {-0.1, 0.2, 0.95}, {-0.35, 0.0, 0.75}};
  for (const auto& p : targets) {
    const agent::ActionReport r = env->execute(action(p, top_down(), agent::Gripper::keep, true));
    EXPECT_TRUE(r.reached) << r.message;
    EXPECT_FALSE(r.clipped);
    EXPECT_EQ(r.reconfigurations, 0);  // on the arm's branch all the way
    EXPECT_LE(r.position_error, env->config().precise_position_tolerance);
    EXPECT_LE(r.orientation_error, env->config().precise_rotation_tolerance);
    const agent::Observation o = env->observe();
    EXPECT_LE((o.arms[0].ee_pose.position - p).norm(), env->config().precise_position_tolerance);
  }
}

TEST(Env, ViaPosesAreFollowedOnTheWayToTheTarget) {
  // agent::Action::via: the controller steps along start, via poses, target (5 mm steps), not the straight line:
  // a detour 20 cm up and back takes as many more control periods as its length needs, and ends at the target.
  auto env = pen_env();
  ASSERT_TRUE(env->execute(action({-0.30, -0.10, 0.85}, top_down(), agent::Gripper::keep, true)).reached);
  const double t0 = env->observe().time;
  ASSERT_TRUE(env->execute(action({-0.30, 0.00, 0.85}, top_down())).reached);  // 10 cm straight
  const double straight = env->observe().time - t0;
  agent::Action detour = action({-0.30, 0.10, 0.85}, top_down());
  math::Pose up;
  up.position = {-0.30, 0.05, 1.05};
  up.orientation = top_down();
  detour.via = {{up}};
  const double t1 = env->observe().time;
  const agent::ActionReport r = env->execute(detour);
  const double curved = env->observe().time - t1;
  EXPECT_TRUE(r.reached) << r.message;
  EXPECT_LE((env->observe().arms[0].ee_pose.position - Eigen::Vector3d(-0.30, 0.10, 0.85)).norm(),
            env->config().position_tolerance);
  // Simulated time (control periods, deterministic): 2 × 20.6 cm of 5 mm steps against 10 cm, 4.1 times as many;
  // with the via pose ignored it would be the same 10 cm.
  EXPECT_GT(curved, 3.0 * straight) << curved << " s against " << straight << " s";
  detour.via = {{up}, {up}};  // one list per arm or none
  EXPECT_THROW(env->execute(detour), std::invalid_argument);
}

TEST(Env, ReconfiguresToAnotherIkBranchThroughTheResetPostureUnlessTheHandBarelyMoves) {
  // From a pose on the right, a half-turned gripper ahead is on another IK branch: the controller's IK cannot
  // follow the interpolated poses (joint 7's limit), so the arm re-configures through joint space, reports it,
  // and reaches the target. The straight joint-space line between the branches rolls the hand about 2.5 rad, far
  // past env.straight_hand_rotation, so by default the arm goes through the reset posture, which takes longer
  // than straight across; allowed any hand motion on the straight line (the rule's other side), or with
  // reconfigure_via_reset off, it goes straight, as fast as each other.
  struct Case {
    bool via_reset;
    bool any_straight;  // the straight line's hand and link bounds lifted (10 m and rad: nothing is too far)
  };
  double elapsed[3] = {0, 0, 0};
  const Case cases[3] = {{true, false}, {true, true}, {false, false}};
  for (int c = 0; c < 3; ++c) {
    SimConfig cfg;
    cfg.reconfigure_via_reset = cases[c].via_reset;
    if (cases[c].any_straight) cfg.straight_hand_position = cfg.straight_hand_rotation = cfg.straight_sweep = 10.0;
    auto env = make_panda_env(load_task(kPen), cfg);
    ASSERT_TRUE(env->execute(action({-0.3, -0.25, 0.85}, top_down(), agent::Gripper::keep, true)).reached);
    const double t0 = env->observe().time;
    const agent::ActionReport r = env->execute(
        action({-0.2, 0.0, 0.9}, top_down({std::cos(2.5), std::sin(2.5), 0.0}), agent::Gripper::keep, true));
    EXPECT_TRUE(r.reached) << c << ": " << r.message;
    EXPECT_EQ(r.reconfigurations, 1) << c;
    elapsed[c] = env->observe().time - t0;
  }
  EXPECT_GT(elapsed[0], elapsed[1] + 1.0) << "via reset " << elapsed[0] << " s, straight " << elapsed[1] << " s";
  EXPECT_NEAR(elapsed[1], elapsed[2], 1e-9);
}

TEST(Env, ClipsToTheWorkspaceAndReportsTheUnreachable) {
  auto env = pen_env();
  const agent::Workspace ws = env->workspace();
  // Below the workspace floor: clipped up to it, then reached.
  agent::ActionReport r = env->execute(action({-0.25, 0.0, 0.5}, top_down(), agent::Gripper::keep, true));
  EXPECT_TRUE(r.clipped);
  EXPECT_TRUE(r.reached) << r.message;
  EXPECT_NEAR(env->observe().arms[0].ee_pose.position.z(), ws.min.z(), 0.006);
  // Inside the workspace but 1.05 m from the base (the Panda reaches 0.855 m): a reported failure, no throw.
  r = env->execute(action({0.10, -0.45, 1.2}, top_down()));
  EXPECT_FALSE(r.reached);
  EXPECT_NE(r.message.find("unreachable"), std::string::npos) << r.message;
  EXPECT_TRUE(env->observe().arms[0].ee_pose.position.allFinite());
  // Malformed actions.
  agent::Action bad = action({0, 0, 1}, top_down());
  bad.targets[0].position.x() = std::nan("");
  r = env->execute(bad);
  EXPECT_FALSE(r.reached);
  EXPECT_NE(r.message.find("non-finite"), std::string::npos) << r.message;
  bad.targets.clear();
  EXPECT_THROW(env->execute(bad), std::invalid_argument);
  EXPECT_THROW(env->open_gripper(3), std::out_of_range);
}

TEST(Env, AssistedGraspWeldsAndOpeningReleases) {
  auto env = pen_env();
  env->register_keypoints(env->annotated_keypoints());
  EXPECT_FALSE(env->is_grasping(kPenId));
  const long free_points = env->observe().collision_points[0].rows();
  grasp_pen(*env);
  ASSERT_TRUE(env->is_grasping(kPenId));
  EXPECT_FALSE(env->is_grasping(kHolderId));
  EXPECT_EQ(env->observe().arms[0].held_object, kPenId);
  // Lift: the pen and its keypoints follow the hand rigidly.
  agent::Observation before = env->observe();
  const Eigen::Vector3d off0 = before.keypoints.row(1).transpose() - before.arms[0].ee_pose.position;
  const agent::ActionReport r = env->execute(
      action(before.arms[0].ee_pose.position + Eigen::Vector3d(0, 0, 0.2), before.arms[0].ee_pose.orientation));
  EXPECT_TRUE(r.reached) << r.message;
  agent::Observation after = env->observe();
  const Eigen::Vector3d off1 = after.keypoints.row(1).transpose() - after.arms[0].ee_pose.position;
  EXPECT_GT(env->object_pose(kPenId).position.z(), 0.85);
  EXPECT_LT((off1 - off0).norm(), 0.005);
  EXPECT_EQ(after.keypoint_object[1], kPenId);
  // Held: the pen leaves the ESDF and joins the collision points.
  EXPECT_GE(after.collision_points[0].rows(), free_points + env->config().held_object_points);
  // Open: released, the pen falls back to the table.
  const Eigen::Vector3d hand = env->observe().arms[0].ee_pose.position;
  env->open_gripper(0);
  EXPECT_FALSE(env->is_grasping(kPenId));
  env->sleep(1.0);
  EXPECT_LT(env->object_pose(kPenId).position.z(), 0.75);
  EXPECT_GT(env->object_pose(kPenId).position.z(), 0.68) << "on the table, not flung off it";
  EXPECT_LT((env->object_pose(kPenId).position - hand).head<2>().norm(), 0.12) << "dropped below the hand";
}

TEST(Env, ClosingOnNothingGraspsNothing) {
  auto env = pen_env();
  env->execute(action({-0.3, 0.0, 0.9}, top_down()));
  env->close_gripper(0);
  EXPECT_FALSE(env->is_grasping(kPenId));
  EXPECT_FALSE(env->is_grasping(kHolderId));
  EXPECT_LT(env->observe().arms[0].gripper_opening, 0.005);
}

TEST(Env, KeypointsSnapToSurfacesAndFollowTheirObject) {
  auto env = pen_env();
  math::Points3 kp = env->annotated_keypoints();
  kp.row(0) += Eigen::RowVector3d(0, 0, 0.01);   // 1 cm above the pen's tail
  kp.row(3) += Eigen::RowVector3d(0.005, 0, 0);  // beside the rim
  const math::Points3 snapped = env->register_keypoints(kp);
  const agent::Observation o = env->observe();
  ASSERT_EQ(o.keypoints.rows(), kp.rows());
  EXPECT_EQ(o.keypoint_object, (std::vector<int>{0, 0, 1, 1, 1, 1, 1}));
  for (int i = 0; i < kp.rows(); ++i) {
    EXPECT_LT((snapped.row(i) - kp.row(i)).norm(), 0.011) << i;
    EXPECT_LT((o.keypoints.row(i) - snapped.row(i)).norm(), 1e-6) << i;
  }
  // Move the holder: its keypoints move rigidly with it, the pen's stay.
  math::Pose h = env->object_pose(kHolderId);
  const math::Pose old = h;
  h.position += Eigen::Vector3d(0.03, -0.02, 0);
  h.orientation = math::Quat(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ())) * h.orientation;
  env->set_object_pose(kHolderId, h);
  const agent::Observation o2 = env->observe();
  for (int i = 2; i < 7; ++i) {
    const Eigen::Vector3d expect = h * (old.inverse() * Eigen::Vector3d(o.keypoints.row(i).transpose()));
    EXPECT_LT((o2.keypoints.row(i).transpose() - expect).norm(), 1e-9) << i;
  }
  EXPECT_LT((o2.keypoints.row(0) - o.keypoints.row(0)).norm(), 1e-9);
  math::Points3 nan = kp;
  nan(2, 1) = std::nan("");
  EXPECT_THROW(env->register_keypoints(nan), std::invalid_argument);
}

TEST(Env, EsdfIsTheExactSignedDistanceAndIsCached) {
  auto env = pen_env();
  const agent::Observation o = env->observe();
  ASSERT_TRUE(o.esdf && !o.esdf->empty());
  const scene::GridSpec& g = o.esdf->spec();
  EXPECT_EQ(g.shape, scene::GridSpec::covering(env->workspace().min, env->workspace().max, 0.01).shape);
  // Independent reference: the pen's and the holder's geoms and the table, every one evaluated.
  const mjModel* m = env->model();
  const mjData* d = env->data();
  std::vector<scene::Primitive> prims;
  for (int gi = 0; gi < m->ngeom; ++gi) {
    const std::string name = mj_id2name(m, mjOBJ_GEOM, gi) ? mj_id2name(m, mjOBJ_GEOM, gi) : "";
    if (!(name == "table_top" || name == "pen_body" || name.rfind("holder_", 0) == 0)) continue;
    scene::Primitive p;
    p.shape = m->geom_type[gi] == mjGEOM_BOX ? scene::Shape::box : scene::Shape::cylinder;
    p.size = Eigen::Vector3d(m->geom_size[3 * gi], m->geom_size[3 * gi + 1], m->geom_size[3 * gi + 2]);
    for (int k = 0; k < 9; ++k) p.world_R(k / 3, k % 3) = d->geom_xmat[9 * gi + k];
    p.world_t = Eigen::Vector3d(d->geom_xpos[3 * gi], d->geom_xpos[3 * gi + 1], d->geom_xpos[3 * gi + 2]);
    prims.push_back(p);
  }
  ASSERT_EQ(prims.size(), 19u);  // table, pen, holder bottom + 16 walls
  int inside = 0;
  for (int i = 0; i < g.shape.x(); i += 3)
    for (int j = 0; j < g.shape.y(); j += 2)
      for (int k = 0; k < g.shape.z(); k += 1) {
        const Eigen::Vector3d p = g.point(i, j, k);
        double ref = -1e9;
        for (const auto& pr : prims) ref = std::max(ref, scene::signed_distance(pr, p));
        ASSERT_NEAR(o.esdf->values()[g.index(i, j, k)], ref, 1e-9) << p.transpose();
        inside += ref > 0;
      }
  EXPECT_GT(inside, 10);  // the holder's wall and the pen are resolved
  // Cached while nothing moves; recomputed when an object moves.
  EXPECT_EQ(env->observe().esdf.get(), o.esdf.get());
  math::Pose h = env->object_pose(kHolderId);
  h.position.x() += 0.05;
  env->set_object_pose(kHolderId, h);
  EXPECT_NE(env->observe().esdf.get(), o.esdf.get());
}

TEST(Env, SeededResetsAreReproducibleAndInRange) {
  auto env = pen_env();
  const Task& t = env->task();
  env->reset(7);
  const math::Pose p7 = env->object_pose(kPenId), h7 = env->object_pose(kHolderId);
  env->reset(8);
  const math::Pose p8 = env->object_pose(kPenId);
  env->reset(7);
  EXPECT_LT((env->object_pose(kPenId).position - p7.position).norm(), 1e-6);
  EXPECT_LT((env->object_pose(kHolderId).position - h7.position).norm(), 1e-6);
  EXPECT_GT((p8.position - p7.position).norm(), 1e-3);
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    env->reset(seed);
    for (int o = 0; o < 2; ++o) {
      const auto& r = *t.objects[o].pose_range;
      const Eigen::Vector3d p = env->object_pose(o).position;
      EXPECT_GE(p.x(), r.x[0] - 0.01);
      EXPECT_LE(p.x(), r.x[1] + 0.01);
      EXPECT_GE(p.y(), r.y[0] - 0.01);
      EXPECT_LE(p.y(), r.y[1] + 0.01);
      EXPECT_NEAR(p.z(), o == kPenId ? 0.695 : 0.685, 0.003) << "settled on the table";
    }
    EXPECT_GE((env->object_pose(0).position - env->object_pose(1).position).head<2>().norm(),
              t.min_object_separation - 0.01);
  }
}

TEST(Env, DisturbancesFollowTheTaskFile) {
  auto env = pen_env();
  const Task& t = env->task();
  // Stage 1: the pen ends at start + last waypoint's offset, yawed by its yaw.
  const math::Pose start = env->object_pose(kPenId);
  env->set_stage(1);
  env->sleep(t.disturbances[0].start + t.disturbances[0].duration + 0.3);
  const math::Pose end = env->object_pose(kPenId);
  EXPECT_NEAR((end.position - start.position).x(), 0.10, 0.01);
  const Eigen::Vector3d ax0 = start.orientation * Eigen::Vector3d::UnitZ(),
                        ax1 = end.orientation * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(std::atan2(ax0.cross(ax1).z(), ax0.dot(ax1)), -M_PI / 2, 0.05);
  // Stage 2 needs the pen in hand: without it nothing moves.
  env->set_stage(2);
  env->sleep(t.disturbances[1].start + t.disturbances[1].duration + 0.2);
  EXPECT_LT((env->object_pose(kPenId).position - end.position).norm(), 0.005);
  // Stage 3: the holder moves by its offset.
  const math::Pose h0 = env->object_pose(kHolderId);
  env->set_stage(3);
  env->sleep(t.disturbances[2].start + t.disturbances[2].duration + 0.2);
  EXPECT_LT((env->object_pose(kHolderId).position - h0.position - Eigen::Vector3d(-0.02, -0.15, 0)).norm(), 0.005);
}

TEST(Env, DisturbanceOffsetsAreMirroredIntoThePoseRange) {
  // The holder near the range's -y edge: the stage-3 move by (-0.02, -0.15) would leave the range in y, so it
  // moves +0.15 in y instead; x stays as the task file says.
  auto env = pen_env();
  const Task& t = env->task();
  math::Pose h = env->object_pose(kHolderId);
  h.position.y() = t.objects[kHolderId].pose_range->y[0] + 0.05;
  env->set_object_pose(kHolderId, h);
  env->sleep(0.2);
  const math::Pose h0 = env->object_pose(kHolderId);
  env->set_stage(3);
  env->sleep(t.disturbances[2].start + t.disturbances[2].duration + 0.2);
  EXPECT_LT((env->object_pose(kHolderId).position - h0.position - Eigen::Vector3d(-0.02, 0.15, 0)).norm(), 0.005);
}

TEST(Env, PullOutDisturbanceReleasesTheHeldPen) {
  auto env = pen_env();
  const math::Pose start = env->object_pose(kPenId);
  grasp_pen(*env);
  ASSERT_TRUE(env->is_grasping(kPenId));
  const agent::Observation o = env->observe();
  env->execute(action(o.arms[0].ee_pose.position + Eigen::Vector3d(0, 0, 0.15), o.arms[0].ee_pose.orientation));
  const Disturbance& d = env->task().disturbances[1];
  env->set_stage(2);
  env->sleep(d.start + d.duration + 0.5);
  EXPECT_FALSE(env->is_grasping(kPenId));
  // Put back where the run began with it (waypoint `initial`), lying on the table.
  ASSERT_TRUE(d.waypoints[0].initial);
  env->sleep(0.5);
  EXPECT_LT((env->object_pose(kPenId).position - start.position).norm(), 0.02);
  EXPECT_NEAR(std::abs((env->object_pose(kPenId).orientation * Eigen::Vector3d::UnitZ()).z()), 0.0, 0.05);
}

TEST(Env, SuccessCriterion) {
  auto env = pen_env();
  SuccessReport r = env->check_success();
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.message.find("tilted"), std::string::npos) << r.message;
  // Upright in the holder, resting on its bottom.
  const math::Pose h = env->object_pose(kHolderId);
  math::Pose p;
  p.position = h.position + Eigen::Vector3d(0, 0, 0.008 + 0.07 + 0.001);
  env->set_object_pose(kPenId, p);
  env->sleep(0.5);
  r = env->check_success();
  EXPECT_TRUE(r.success) << r.message;
  ASSERT_EQ(r.conditions.size(), 1u);
  EXPECT_LT(r.conditions[0].value("tilt_deg"), 3.0);
  // Upright but beside the holder.
  p.position = h.position + Eigen::Vector3d(0.15, 0, 0.071);
  env->set_object_pose(kPenId, p);
  r = env->check_success();
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.message.find("from the container axis"), std::string::npos) << r.message;
}

TEST(Env, RecordsVideoAndPng) {
  auto env = pen_env();
  const fs::path dir = fs::temp_directory_path() / ("rekep_sim_video_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  VideoFile video;
  try {
    video = env->start_video(dir / "run.mp4");
  } catch (const RenderError& e) {
    GTEST_SKIP() << "offscreen rendering unavailable: " << e.what();
  }
  // A codec browsers play (Debian's libavcodec has libx264 and libvpx): H.264 in .mp4 or VP9 in .webm.
  EXPECT_TRUE(video.codec == "avc1" || video.codec == "VP90") << video.codec << ": " << video.note;
  EXPECT_EQ(video.path.extension(), video.codec == "VP90" ? ".webm" : ".mp4");
  EXPECT_TRUE(fs::exists(video.path));
  const double t0 = env->time();
  env->sleep(0.5);
  const double t = env->time();
  env->stop_video();
  env->save_png("vlm", dir / "vlm.png");
  EXPECT_GT(fs::file_size(dir / "vlm.png"), 1000u);
  cv::VideoCapture cap(video.path.string());
  ASSERT_TRUE(cap.isOpened());
  int frames = 0;
  cv::Mat f;
  while (cap.read(f)) ++frames;
  EXPECT_NEAR(frames, (t - t0) * 30, 2);  // 30 fps of simulated time
  fs::remove_all(dir);
}

TEST(Env, RecordingDoesNotChangeThePhysics) {
  // The same motion with and without video: bit-identical states (a recorded run is the run a user evaluates).
  auto run = [](bool record) {
    auto env = pen_env();
    const fs::path dir = fs::temp_directory_path() / ("rekep_sim_same_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    if (record) env->start_video(dir / "run.mp4");
    const math::Pose e = env->observe().arms[0].ee_pose;
    if (record) env->save_still(dir / "before.jpg", 160, 120);  // the report's stills, rendered as video frames
    env->execute(action(e.position + Eigen::Vector3d(0.05, -0.1, -0.15), e.orientation, agent::Gripper::close));
    if (record) {
      env->save_still(dir / "frames" / "after.png", 160, 120);
      env->stop_video();
      const cv::Mat still = cv::imread((dir / "frames" / "after.png").string());
      EXPECT_EQ(still.cols, 160);
      EXPECT_EQ(still.rows, 120);
      EXPECT_GT(cv::imread((dir / "before.jpg").string()).cols, 0);
    }
    fs::remove_all(dir);
    const mjData* d = env->data();
    return std::vector<double>(d->qpos, d->qpos + env->model()->nq);
  };
  std::vector<double> recorded;
  try {
    recorded = run(true);
  } catch (const RenderError& e) {
    GTEST_SKIP() << "offscreen rendering unavailable: " << e.what();
  }
  EXPECT_EQ(recorded, run(false));
}

}  // namespace
}  // namespace rekep::sim

namespace rekep::sim {
namespace {

TEST(Env, GraspMotionClosesAtTheEnd) {
  auto env = pen_env();
  const Eigen::Vector3d axis = env->object_pose(kPenId).orientation * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d grasp = env->annotated_keypoints().row(1).transpose() - 0.02 * axis;
  const math::Quat q = top_down(Eigen::Vector3d::UnitZ().cross(axis));
  env->execute(action(grasp + Eigen::Vector3d(0, 0, 0.05), q, agent::Gripper::open));
  // The reference's grasp: move in along the approach axis (down) while closing, precise.
  env->execute(action(grasp - Eigen::Vector3d(0, 0, 0.05), q, agent::Gripper::close, true));
  EXPECT_TRUE(env->is_grasping(kPenId));
}

TEST(Env, BrokenSceneIsAClearError) {
  const fs::path dir = fs::temp_directory_path() / ("rekep_sim_broken_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::copy_file(kPen / "task.yaml", dir / "task.yaml", fs::copy_options::overwrite_existing);
  std::ofstream(dir / "scene.xml") << "<mujoco><worldbody><body name=\"pen\"><geom size=\"0.1\"/></worldbody></mujoco>";
  try {
    make_panda_env(load_task(dir));
    FAIL() << "no throw";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("scene.xml"), std::string::npos) << e.what();
  }
  // Well-formed but without the task's objects.
  std::ofstream(dir / "scene.xml") << "<mujoco><worldbody><camera name=\"vlm\"/><camera name=\"record\"/>"
                                      "<camera name=\"top\"/></worldbody></mujoco>";
  try {
    make_panda_env(load_task(dir));
    FAIL() << "no throw";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("pen"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rekep::sim
