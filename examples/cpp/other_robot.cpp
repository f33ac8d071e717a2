// agent::Environment for another robot: a floating gripper that moves exactly where it is told, with one
// object (two keypoints) that it can pick up. ReKep's loop (agent::Agent) runs a two-stage program on it:
// grasp the object at keypoint 0, then lift it 10 cm. A real robot implements the same ten methods.
#include <iostream>
#include <memory>

#include "agent/agent.hpp"
#include "lang/program.hpp"

using namespace rekep;

class FloatingGripper final : public agent::Environment {
 public:
  int num_arms() const override { return 1; }
  agent::Workspace workspace() const override { return {{-0.5, -0.5, 0.0}, {0.5, 0.5, 0.8}}; }
  math::Points3 register_keypoints(const math::Points3& k) override { return object_ = k; }
  agent::Observation observe() override {
    agent::Observation o;
    o.time = time_;
    o.arms = {{pose_, Eigen::VectorXd::Zero(1), held_ ? 0.0 : 0.08, held_ ? 0 : -1}};
    o.keypoints = object_;
    o.keypoint_valid.assign(std::size_t(object_.rows()), true);
    o.keypoint_object.assign(std::size_t(object_.rows()), 0);
    o.collision_points = {math::Points3::Zero(0, 3)};  // no scene to collide with (no ESDF)
    return o;
  }
  agent::ActionReport execute(const agent::Action& a) override {
    if (a.gripper == agent::Gripper::open) held_ = false;
    const math::Vec3 move = a.targets.at(0).position - pose_.position;
    pose_ = a.targets.at(0);
    if (held_) object_.rowwise() += move.transpose();  // the held object follows the gripper
    if (a.gripper == agent::Gripper::close) close_gripper(0);
    time_ += 0.1;
    return {true, 0.0, 0.0, false, 0, ""};
  }
  void open_gripper(int) override { held_ = false; }
  void close_gripper(int) override { held_ = (pose_.position - object_.row(0).transpose()).norm() < 0.06; }
  void sleep(double s) override { time_ += s; }
  bool is_grasping(int object) const override { return held_ && object == 0; }
  std::vector<perception::CameraFrame> capture(const std::vector<std::string>&) override { return {}; }

 private:
  math::Pose pose_ = math::Pose::from_pose7((math::Pose7() << 0, 0, 0.5, 0, 0.7071068, 0, 0.7071068).finished());
  math::Points3 object_;
  bool held_ = false;
  double time_ = 0;
};

// Any arm's IK plugs in here (robot::InverseKinematics); the floating gripper reaches every pose.
class ReachesEverything final : public robot::InverseKinematics {
 public:
  int dof() const override { return 1; }
  robot::IkResult solve(const math::Pose&, const Eigen::VectorXd& seed) const override {
    return {true, 1, 0, 0.0, 0.0, seed};
  }
  const Eigen::VectorXd& reset_posture() const override { return reset_; }

 private:
  Eigen::VectorXd reset_ = Eigen::VectorXd::Zero(1);
};

int main() {
  const lang::Program program = lang::parse_answer(R"(
num_stages = 2
grasp_keypoints = [0, -1]
release_keypoints = [-1, 0]

def stage1_subgoal_constraint1(end_effector, keypoints):
    return np.linalg.norm(end_effector - keypoints[0])

def stage2_subgoal_constraint1(end_effector, keypoints):
    return np.abs(keypoints[0][2] - 0.15) - 0.01

def stage2_path_constraint1(end_effector, keypoints):
    return get_grasping_cost_by_keypoint_idx(0)
)",
                                                   2, "lift");
  FloatingGripper env;
  env.register_keypoints((math::Points3(2, 3) << 0.2, 0.1, 0.05, 0.2, 0.15, 0.05).finished());
  Config cfg;
  cfg.main.bounds_min = env.workspace().min;
  cfg.main.bounds_max = env.workspace().max;
  agent::Agent agent(env, program, {std::make_shared<ReachesEverything>()}, cfg);
  agent::RunLog log;  // no run folder
  const agent::Summary s = agent.run(log);
  std::cout << "completed " << s.completed << " " << s.failure << ", " << s.iterations
            << " iterations, object at z = " << env.observe().keypoints(0, 2) << " m\n";
  return s.completed && std::abs(env.observe().keypoints(0, 2) - 0.15) < 0.03 ? 0 : 1;
}
