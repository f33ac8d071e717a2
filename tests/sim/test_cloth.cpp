// Cloth (tasks/fold_garment): the covered area against exact polygon areas, cloth keypoints follow their node, a
// closing gripper attaches the node nearest its fingertips and carries it, seeded deformations, the coverage
// condition, cloth nodes out of the ESDF, a disturbance on a node. A person holding cloth nodes
// (tasks/collaborative_fold): the hands' scripted path, its seeded shift, a disturbance of a held node, and the
// held_near condition (the right corner held, at the person's corner).
#include <gtest/gtest.h>

#include <mujoco/mujoco.h>

#include <cmath>
#include <random>

#include "sim/cloth.hpp"
#include "sim/mujoco_env.hpp"

namespace rekep::sim {
namespace {

namespace fs = std::filesystem;
const fs::path kFold = fs::path(REKEP_SOURCE_DIR) / "tasks" / "fold_garment";

// Shoelace area of a simple polygon (m²).
double shoelace(const std::vector<Eigen::Vector2d>& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d &u = p[i], &v = p[(i + 1) % p.size()];
    a += u.x() * v.y() - u.y() * v.x();
  }
  return std::abs(a) / 2;
}

// An r × c node grid (spacing s), its nodes (row-major) and cells.
void grid(int rows, int cols, double s, std::vector<Eigen::Vector2d>& xy, std::vector<std::array<int, 4>>& cells) {
  xy.clear();
  cells.clear();
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) xy.emplace_back(r * s, c * s);
  for (int r = 0; r + 1 < rows; ++r)
    for (int c = 0; c + 1 < cols; ++c)
      cells.push_back({r * cols + c, (r + 1) * cols + c, (r + 1) * cols + c + 1, r * cols + c + 1});
}

TEST(Cloth, CoveredAreaOfAFlatGridIsItsRectangle) {
  std::vector<Eigen::Vector2d> xy;
  std::vector<std::array<int, 4>> cells;
  grid(7, 6, 0.05, xy, cells);
  const double exact = 0.30 * 0.25;
  // A raster of pixel p errs by at most about the perimeter × p.
  EXPECT_NEAR(covered_area(xy, cells, 0.002), exact, 1.1 * 0.002 * 2 * (0.30 + 0.25));
  EXPECT_NEAR(covered_area(xy, cells, 0.0005), exact, 1.1 * 0.0005 * 2 * (0.30 + 0.25));
}

TEST(Cloth, CoveredAreaCountsOverlapsOnce) {
  std::vector<Eigen::Vector2d> xy;
  std::vector<std::array<int, 4>> cells;
  grid(7, 6, 0.05, xy, cells);
  // Fold the rows above row 3 back over rows 0..3 (a perfect fold in half along x = 0.15).
  for (Eigen::Vector2d& p : xy)
    if (p.x() > 0.15) p.x() = 0.30 - p.x();
  EXPECT_NEAR(covered_area(xy, cells, 0.001), 0.15 * 0.25, 1.1 * 0.001 * 2 * (0.15 + 0.25));
  // Random quadrilaterals that do not overlap (each in its own square): the sum of their shoelace areas.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 0.02);
  std::vector<Eigen::Vector2d> q;
  std::vector<std::array<int, 4>> quads;
  double sum = 0, perimeter = 0;
  for (int k = 0; k < 10; ++k) {
    const Eigen::Vector2d o(0.1 * k, 0.05 * (k % 3));
    const std::vector<Eigen::Vector2d> c = {
        o + Eigen::Vector2d(u(rng), u(rng)), o + Eigen::Vector2d(0.08 - u(rng), u(rng)),
        o + Eigen::Vector2d(0.08 - u(rng), 0.04 - u(rng)), o + Eigen::Vector2d(u(rng), 0.04 - u(rng))};
    const int b = int(q.size());
    q.insert(q.end(), c.begin(), c.end());
    quads.push_back({b, b + 1, b + 2, b + 3});
    sum += shoelace(c);
    for (int i = 0; i < 4; ++i) perimeter += (c[i] - c[(i + 1) % 4]).norm();
  }
  EXPECT_NEAR(covered_area(q, quads, 0.0005), sum, 1.1 * 0.0005 * perimeter);
}

TEST(Cloth, CoveredAreaRejectsBadInput) {
  const std::vector<Eigen::Vector2d> xy = {{0, 0}, {1, 0}, {1, 1}};
  EXPECT_THROW(covered_area(xy, {{0, 1, 2, 3}}), std::invalid_argument);
  EXPECT_THROW(covered_area(xy, {{0, 1, 2, 2}}, 0.0), std::invalid_argument);
  EXPECT_EQ(covered_area(xy, {}), 0.0);
}

std::unique_ptr<MujocoEnv> fold_env() { return make_panda_env(load_task(kFold)); }

int body(const MujocoEnv& env, const char* name) { return mj_name2id(env.model(), mjOBJ_BODY, name); }

Eigen::Vector3d body_position(const MujocoEnv& env, int b) {
  return Eigen::Map<const Eigen::Vector3d>(env.data()->xpos + 3 * b);
}

// Top-down end-effector orientation: approach (+x) down, closing axis (+y) along world x.
math::Quat top_down() {
  Eigen::Matrix3d R;
  R.col(0) = -Eigen::Vector3d::UnitZ();
  R.col(1) = Eigen::Vector3d::UnitX();
  R.col(2) = R.col(0).cross(R.col(1));
  return math::Quat(R);
}

// Both arms' targets: arm `a` to p, the other where it is.
agent::Action move(MujocoEnv& env, int a, const Eigen::Vector3d& p, agent::Gripper g = agent::Gripper::keep) {
  const agent::Observation obs = env.observe();
  agent::Action act;
  for (std::size_t i = 0; i < obs.arms.size(); ++i) act.targets.push_back(obs.arms[i].ee_pose);
  act.targets[a].position = p;
  act.targets[a].orientation = top_down();
  act.gripper = g;
  act.precise = true;
  return act;
}

TEST(Cloth, KeypointsFollowTheirNodeAndAGraspCarriesTheNearestNode) {
  auto env = fold_env();
  const math::Points3 k = env->annotated_keypoints();
  const int cuff = body(*env, "sweater_5_0");
  ASSERT_GT(cuff, 0);
  EXPECT_LT((k.row(0).transpose() - body_position(*env, cuff)).norm(), 1e-9);
  env->register_keypoints(k);
  // The left arm takes the left cuff from above, 1.5 cm off along the fingers' closing axis (world x: a finger
  // reaches the node while closing, not only a node on the closed fingers' line), and lifts it 10 cm.
  const Eigen::Vector3d at = k.row(0).transpose();
  env->execute(move(*env, 0, at + Eigen::Vector3d(0.015, 0, 0.08), agent::Gripper::open));
  env->execute(move(*env, 0, at + Eigen::Vector3d(0.015, 0, 0.002)));
  env->close_gripper(0);
  agent::Observation obs = env->observe();
  ASSERT_GE(obs.arms[0].held_object, 0) << "the closing gripper attached no node";
  EXPECT_EQ(obs.arms[0].held_object, obs.keypoint_object[0]) << "it attached another node than the cuff's";
  EXPECT_TRUE(env->is_grasping(obs.keypoint_object[0]));
  EXPECT_FALSE(env->is_grasping(obs.keypoint_object[1]));
  EXPECT_EQ(obs.collision_points[0].rows(), obs.collision_points[1].rows()) << "a held node adds no points";
  env->execute(move(*env, 0, at + Eigen::Vector3d(0.02, -0.05, 0.10)));
  obs = env->observe();
  const Eigen::Vector3d node = body_position(*env, cuff);
  EXPECT_GT(node.z(), 0.685 + 0.07) << "the cuff was not lifted";
  EXPECT_LT((obs.keypoints.row(0).transpose() - node).norm(), 0.011) << "keypoint 0 left its node";
  EXPECT_LT((node - obs.arms[0].ee_pose.position).norm(), 0.02) << "the node is not at the fingertips";
  // The other cuff did not move with it.
  EXPECT_LT((obs.keypoints.row(1) - k.row(1)).norm(), 0.02);
  env->open_gripper(0);
  env->sleep(0.5);
  EXPECT_EQ(env->observe().arms[0].held_object, -1);
  EXPECT_LT(body_position(*env, cuff).z(), 0.685 + 0.03) << "the released cuff did not fall";
}

TEST(Cloth, SeededDeformationsAndCoverage) {
  auto env = fold_env();
  const SuccessReport flat = env->check_success();
  EXPECT_FALSE(flat.success);
  EXPECT_NEAR(flat.conditions[0].value("fraction"), 1.0, 1e-9);
  // 42 cells of 5 cm, raster-rounded at the 2 mm pixels.
  EXPECT_NEAR(flat.conditions[0].value("reset_area_m2"), 42 * 0.0025, 0.004);
  const int cuff = body(*env, "sweater_5_0");
  const Eigen::Vector3d cuff0 = body_position(*env, cuff);
  env->reset(7);
  const Eigen::Vector3d cuff7 = body_position(*env, cuff);
  EXPECT_GT((cuff7 - cuff0).norm(), 1e-3) << "seed 7 did not turn the left sleeve";
  EXPECT_LT((cuff7 - cuff0).norm(), 0.06) << "a small deformation";
  EXPECT_LT(cuff7.z(), 0.685 + 0.012) << "the cloth lies on the table";
  env->reset(7);
  EXPECT_LT((body_position(*env, cuff) - cuff7).norm(), 1e-9) << "not reproducible";
  // Nodes teleported to the folded shape: the sleeves mirrored in about the torso's sides (|y| = 0.125), then
  // the rows above the middle row mirrored onto the lower half. Expected: the lower half of the torso alone,
  // 0.15 × 0.25 m of the 0.30 × 0.25 + 2 × 0.15 × 0.10 m at reset.
  env->reset();
  mjData* d = const_cast<mjData*>(env->data());
  const mjModel* m = env->model();
  const double x_mid = body_position(*env, body(*env, "sweater_3_5")).x();
  for (int b = 1; b < m->nbody; ++b) {
    const char* n = mj_id2name(m, mjOBJ_BODY, b);
    if (!n || std::string(n).rfind("sweater_", 0) != 0) continue;
    const int q = m->jnt_qposadr[m->body_jntadr[b]];
    const double x = d->xpos[3 * b], y = d->xpos[3 * b + 1];
    if (std::abs(y) > 0.125) d->qpos[q + 1] += std::copysign(1.0, y) * (0.25 - 2 * std::abs(y));
    if (x > x_mid) d->qpos[q] += 2 * (x_mid - x);
  }
  mj_forward(m, d);
  const SuccessReport folded = env->check_success();
  EXPECT_NEAR(folded.conditions[0].value("fraction"), (0.15 * 0.25) / (0.30 * 0.25 + 2 * 0.15 * 0.10), 0.03);
  EXPECT_TRUE(folded.success) << folded.message;
}

TEST(Cloth, NodesAreNotInTheEsdf) {
  auto env = fold_env();
  const agent::Observation obs = env->observe();
  const Eigen::Vector3d on_node = body_position(*env, body(*env, "sweater_3_5"));
  // 8 mm sphere at the node; the ESDF (inside positive) there is the table's: about -(z - table).
  EXPECT_LT(obs.esdf->value(on_node), -0.004);
}

TEST(Cloth, DisturbancePullsTheCuffBack) {
  Task t = load_task(kFold);
  t.one_disturbance_per_trial = false;
  t.disturbances.erase(t.disturbances.begin() + 1, t.disturbances.end());  // the left cuff's pull-back
  auto env = make_panda_env(t);
  const int cuff = body(*env, "sweater_5_0");
  const Eigen::Vector3d start = body_position(*env, cuff);
  // Stage 3's disturbance lifts the cuff 6 cm (half-way through its 0.8 s, 0.3 s into the stage), then puts it
  // back where it lay once reset() settled.
  env->set_stage(3);
  env->sleep(0.3 + 0.4);
  EXPECT_GT(body_position(*env, cuff).z(), start.z() + 0.05);
  env->sleep(0.8);
  EXPECT_LT((body_position(*env, cuff) - start).norm(), 0.01);
}

TEST(Cloth, BadClothKeysAreClearErrors) {
  const std::string base =
      "name: t\ninstruction: i\nscene: scene.xml\nworkspace: {min: [0,0,0], max: [1,1,1]}\n"
      "arms: [{base: [0,0,0]}]\ncameras: [{name: c}]\nvlm_camera: c\nrecord_camera: c\n";
  EXPECT_THROW(parse_task(base + "cloths: [{prefix: s_}]\nkeypoints: [{body: t_1_1, position: [0,0,0]}]\n", kFold),
               TaskError);
  EXPECT_THROW(parse_task(base + "cloths: [{prefix: s_, deformations: [{rows: [2, 1], cols: [0, 1], pivot: [0, 0], "
                                 "yaw_deg: [0, 1]}]}]\n",
                          kFold),
               TaskError);
  try {
    parse_task(base + "cloths: [{prefix: s_}]\nsuccess: {kind: cloth_coverage, cloth: q_, max_fraction: 0.5}\n", kFold);
    FAIL() << "an unknown cloth was accepted";
  } catch (const TaskError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown cloth 'q_'"), std::string::npos) << e.what();
  }
}

// ---- a person holding cloth nodes (tasks/collaborative_fold) ----

const fs::path kCollab = fs::path(REKEP_SOURCE_DIR) / "tasks" / "collaborative_fold";

TEST(Person, HandPositionFollowsTheWaypointsAndHoldsTheLast) {
  PersonHand h;
  h.waypoints = {{1.0, {0.1, 0, 0}}, {3.0, {0.1, 0.2, 0.4}}};
  const Eigen::Vector3d start(1, 2, 3), shift(0, 0, -0.1);
  EXPECT_LT((hand_position(h, start, shift, 0.0) - start).norm(), 1e-12);
  // Half-way to the first waypoint (start + shift + offset), then half-way between the two, then held.
  EXPECT_LT((hand_position(h, start, shift, 0.5) - Eigen::Vector3d(1.05, 2, 2.95)).norm(), 1e-12);
  EXPECT_LT((hand_position(h, start, shift, 2.0) - Eigen::Vector3d(1.1, 2.1, 3.1)).norm(), 1e-12);
  EXPECT_LT((hand_position(h, start, shift, 7.0) - Eigen::Vector3d(1.1, 2.2, 3.3)).norm(), 1e-12);
  // A first waypoint at time 0: held there from the start.
  h.waypoints = {{0.0, {0, 0, 0.5}}};
  EXPECT_LT((hand_position(h, start, shift, 0.0) - Eigen::Vector3d(1, 2, 3.4)).norm(), 1e-12);
}

// The task with the person's last waypoint 0.5 s after the lift (at 9 s in task.yaml): the tests wait less.
Task collab_task() {
  Task t = load_task(kCollab);
  for (PersonHand& h : t.person.hands) h.waypoints.back().time = h.waypoints.front().time + 0.5;
  return t;
}

// Both arms' targets: arm a to p[a], top-down.
agent::Action move_both(MujocoEnv& env, const Eigen::Vector3d& left, const Eigen::Vector3d& right) {
  agent::Action act = move(env, 0, left);
  act.targets[1].position = right;
  act.targets[1].orientation = top_down();
  return act;
}

TEST(Person, HandsLiftTheFarCornersAlongTheirScriptShiftedBySeed) {
  const Task t = collab_task();
  ASSERT_EQ(t.person.hands.size(), 2u);
  auto env = make_panda_env(t);
  const int corner = body(*env, "blanket_8_0"), other = body(*env, "blanket_8_8"), near = body(*env, "blanket_0_0");
  ASSERT_GT(corner, 0);
  // reset() let the scene settle for 0.2 s: the hand has started along its path from where the corner lay.
  const Eigen::Vector3d lay(0.18, 0.30, 0.685 + 0.008), other_lay(0.18, -0.30, 0.685 + 0.008);
  const Eigen::Vector3d near0 = body_position(*env, near);
  const auto& w = t.person.hands[0].waypoints;
  env->sleep(w[0].time - 1.0 - env->time());  // on the way to the first waypoint
  const Eigen::Vector3d on_the_way = lay + (w[0].offset * (env->time() / w[0].time));
  EXPECT_LT((body_position(*env, corner) - on_the_way).norm(), 0.002);
  env->sleep(w[0].time + 0.25 - env->time());  // half-way from the first waypoint to the second
  EXPECT_LT((body_position(*env, corner) - (lay + (w[0].offset + w[1].offset) / 2)).norm(), 0.002);
  EXPECT_GT(body_position(*env, corner).z(), 0.685 + 0.15) << "the far edge was not lifted";
  EXPECT_GT(body_position(*env, other).z(), 0.685 + 0.15);
  EXPECT_LT((body_position(*env, near) - near0).norm(), 0.03) << "the lift dragged the near corner";
  env->sleep(0.5);  // held at the last waypoint
  EXPECT_LT((body_position(*env, corner) - (lay + w[1].offset)).norm(), 0.002);
  // A seeded reset shifts both hands by the same draw, within task.yaml's ranges, reproducibly.
  env->reset(5);
  env->sleep(w[1].time + 0.2 - env->time());
  const Eigen::Vector3d shift = body_position(*env, corner) - (lay + w[1].offset);
  EXPECT_LT((body_position(*env, other) - (other_lay + t.person.hands[1].waypoints[1].offset) - shift).norm(), 0.002);
  EXPECT_GT(shift.norm(), 0.005) << "seed 5 drew no shift";
  EXPECT_TRUE(shift.x() >= t.person.shift_x[0] - 0.002 && shift.x() <= t.person.shift_x[1] + 0.002) << shift.x();
  EXPECT_TRUE(shift.z() >= t.person.shift_z[0] - 0.002 && shift.z() <= t.person.shift_z[1] + 0.002) << shift.z();
  env->reset(5);
  env->sleep(w[1].time + 0.2 - env->time());
  EXPECT_LT((body_position(*env, corner) - (lay + w[1].offset + shift)).norm(), 1e-6) << "not reproducible";
}

TEST(Person, ADisturbedCornerIsHeldWhereTheDisturbanceLeftIt) {
  Task t = collab_task();
  t.one_disturbance_per_trial = false;
  t.disturbances.erase(t.disturbances.begin() + 1, t.disturbances.end());  // the person's left corner, stage 2
  ASSERT_EQ(t.disturbances[0].body, "blanket_8_0");
  auto env = make_panda_env(t);
  const int corner = body(*env, "blanket_8_0");
  env->sleep(t.person.hands[0].waypoints.back().time + 0.2 - env->time());  // held at its last waypoint
  const Eigen::Vector3d held = body_position(*env, corner);
  env->set_stage(2);
  env->sleep(t.disturbances[0].start + t.disturbances[0].duration + 0.5);
  const Eigen::Vector3d moved = held + *t.disturbances[0].waypoints[0].offset;
  EXPECT_LT((body_position(*env, corner) - moved).norm(), 0.002) << "not held where the disturbance left it";
}

TEST(Person, HeldNearNeedsTheRightCornerInTheRightHandAtThePersonsCorner) {
  // The task's two conditions, and the same with the corners swapped (the left arm to hold the near-right corner
  // at the person's right one) and with the person's corners crossed (near-left at the far-right).
  Task t = collab_task();
  ASSERT_EQ(t.success.size(), 2u);
  SuccessCondition swapped = t.success[0], crossed = t.success[0];
  swapped.name = "swapped";
  swapped.body = t.success[1].body;
  swapped.near = t.success[1].near;
  crossed.name = "crossed";
  crossed.near = t.success[1].near;
  t.success.push_back(swapped);
  t.success.push_back(crossed);
  SimConfig fast;  // the arms three times as fast as the A.2 controller's (the condition is tested, not the motion)
  fast.interpolate_pos_step *= 3;
  fast.interpolate_rot_step *= 3;
  auto env = make_panda_env(t, fast);
  SuccessReport r = env->check_success();
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.conditions[0].value("held"), 0.0);
  EXPECT_NE(r.conditions[0].message.find("holds nothing, not blanket_0_0"), std::string::npos) << r.message;
  env->sleep(t.person.hands[0].waypoints.back().time - env->time());  // the person holds the far edge up
  env->register_keypoints(env->annotated_keypoints());
  // Both arms take their near corner from above (the grippers close one after the other) and lift it.
  const math::Points3 k = env->observe().keypoints;
  const Eigen::Vector3d left = k.row(0).transpose(), right = k.row(1).transpose(), up(0, 0, 0.08);
  env->execute(move_both(*env, left + up, right + up));
  env->execute(move_both(*env, left + Eigen::Vector3d(0, 0, 0.002), right + Eigen::Vector3d(0, 0, 0.002)));
  env->close_gripper(0);
  env->close_gripper(1);
  const agent::Observation obs = env->observe();
  ASSERT_EQ(obs.arms[0].held_object, obs.keypoint_object[0]);
  ASSERT_EQ(obs.arms[1].held_object, obs.keypoint_object[1]);
  env->execute(move_both(*env, left + 1.5 * up, right + 1.5 * up));
  r = env->check_success();  // held, but 0.3 m and more from the person's corners
  EXPECT_EQ(r.conditions[0].value("held"), 1.0);
  EXPECT_GT(r.conditions[0].value("distance"), 0.2);
  EXPECT_FALSE(r.conditions[0].passed);
  EXPECT_NE(r.conditions[0].message.find("blanket_0_0 lies"), std::string::npos) << r.message;
  // Each held corner brought 2.5 cm under the person's corner on its side.
  const math::Points3 person = env->observe().keypoints;
  const Eigen::Vector3d below(0, 0, 0.025);
  env->execute(move_both(*env, person.row(2).transpose() - below, person.row(3).transpose() - below));
  r = env->check_success();
  EXPECT_TRUE(r.conditions[0].passed) << r.message;
  EXPECT_TRUE(r.conditions[1].passed) << r.message;
  EXPECT_LT(r.conditions[0].value("distance"), 0.05);
  // The swapped corner is held by the other arm; the crossed pair lies the blanket's width apart.
  EXPECT_FALSE(r.conditions[2].passed);
  EXPECT_NE(r.conditions[2].message.find("holds blanket_0_0, not blanket_0_8"), std::string::npos) << r.message;
  EXPECT_FALSE(r.conditions[3].passed);
  EXPECT_GT(r.conditions[3].value("distance"), 0.4);
  EXPECT_FALSE(r.success);
}

TEST(Person, BadPersonAndHeldNearKeysAreClearErrors) {
  const std::string base =
      "name: t\ninstruction: i\nscene: scene.xml\nworkspace: {min: [0,0,0], max: [1,1,1]}\n"
      "arms: [{prefix: l_, base: [0,0,0]}]\ncameras: [{name: c}]\nvlm_camera: c\nrecord_camera: c\n"
      "cloths: [{prefix: s_}]\n";
  const auto error = [&](const std::string& yaml) {
    try {
      parse_task(base + yaml, kCollab);
    } catch (const TaskError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(error("person: {hands: [{body: q_1_1, waypoints: [{time_s: 1, offset: [0,0,0]}]}]}\n")
                .find("person.hands[0].body: 'q_1_1' is not a node of a cloth"),
            std::string::npos);
  EXPECT_NE(error("person: {hands: [{body: s_1_1, waypoints: [{time_s: 2, offset: [0,0,0]}, {time_s: 1, offset: "
                  "[0,0,0]}]}]}\n")
                .find("person.hands[0].waypoints[1].time_s: must be >= 0 and later"),
            std::string::npos);
  EXPECT_NE(error("person: {shift: {x: [1, 0]}, hands: []}\n").find("person.shift.x: lower end above upper end"),
            std::string::npos);
  EXPECT_NE(error("person: {hands: [{body: s_1_1, waypoints: [{time_s: 1}]}]}\n").find("missing key 'offset'"),
            std::string::npos);
  EXPECT_NE(error("person: {hand: []}\n").find("person: unknown key 'hand'"), std::string::npos);
  EXPECT_NE(error("success: {kind: held_near, arm: r_, body: s_0_0, near: s_1_1, max_distance: 0.05}\n")
                .find("success.arm: unknown arm 'r_'"),
            std::string::npos);
  EXPECT_NE(error("success: {kind: held_near, arm: l_, body: s_0_0, near: s_0_0, max_distance: 0.05}\n")
                .find("the same node as 'body'"),
            std::string::npos);
  EXPECT_NE(error("success: {kind: held_near, arm: l_, body: s_0_0, near: s_1_1, max_distance: 0}\n")
                .find("success.max_distance: must be > 0"),
            std::string::npos);
}

}  // namespace
}  // namespace rekep::sim
