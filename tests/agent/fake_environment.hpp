// A scripted world for agent::Agent without a simulator: arms are free-flying grippers that reach every target
// exactly, keypoints sit on rigid objects that a closed gripper carries, and each call is recorded, so tests of
// Algorithm 1 run in milliseconds and assert what the loop did (stages, actions, grasps).
//
// Units: metres, seconds (environment time: each execute() takes action_time, sleep() its argument). An arm's
// approach axis is its end-effector +x (agent/environment.hpp); arms start pointing down (+x = world −z).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "agent/environment.hpp"
#include "robot/ik.hpp"

namespace rekep::test {

class FakeEnvironment : public agent::Environment {
 public:
  struct Object {
    math::Points3 keypoints;  // world, one row per keypoint of this object
    int held_by = -1;         // arm holding it, -1 = none
  };
  // One record per call the agent made, in order.
  struct Event {
    enum Kind { execute, open, close, sleep } kind;
    int stage = 0;         // the stage the agent was in (set_stage)
    int arm = -1;          // open/close: the arm
    agent::Action action;  // execute: what was asked
    int grasped = -1;      // close: the object the gripper took, -1 = nothing within grasp_radius
  };

  // `start[a]`: arm a's end-effector position (pointing down); objects in the program's keypoint order
  // (object 0's keypoints first, then object 1's, …).
  FakeEnvironment(std::vector<math::Vec3> start, std::vector<Object> objects);

  double action_time = 0.1;    // s an execute() takes
  double grasp_radius = 0.08;  // m, close_gripper takes the object with a keypoint nearest the fingers within this
  bool frozen = false;         // execute() moves nothing and reports every target missed (a stuck robot)
  // The next `stops_short` precise actions in stage `short_stage` end `short_by` m before their targets (on the
  // straight way there) and report a miss with `short_reconfigurations` re-configurations (a branch change that
  // ran out of time, or, with 0, a target just out of reach).
  int stops_short = 0, short_stage = 1, short_reconfigurations = 1;
  double short_by = 0.02;
  std::shared_ptr<const scene::Esdf> esdf;  // handed out by observe() (none: nothing to collide with)
  // Called after every execute() with the call's record (its index in events()); tests change the world here.
  std::function<void(FakeEnvironment&, const Event&)> after_execute;

  void set_stage(int stage) { stage_ = stage; }  // wire to agent::Agent::on_stage
  int stage() const { return stage_; }
  const std::vector<Event>& events() const { return events_; }
  std::vector<Event> events_of(Event::Kind kind) const;
  const math::Pose& ee(int arm) const { return ee_.at(arm); }
  Object& object(int o) { return objects_.at(o); }
  math::Vec3 keypoint(int k) const;  // world, row k of the program's keypoints
  void release(int arm);             // the gripper lets go (it stays open-handed: nothing held)
  void move_object(int o, const math::Vec3& by);

  // agent::Environment
  int num_arms() const override { return static_cast<int>(ee_.size()); }
  agent::Workspace workspace() const override;
  math::Points3 register_keypoints(const math::Points3& keypoints) override;
  agent::Observation observe() override;
  agent::ActionReport execute(const agent::Action& action) override;
  void open_gripper(int arm) override;
  void close_gripper(int arm) override;
  void sleep(double seconds) override;
  bool is_grasping(int object) const override;
  std::vector<perception::CameraFrame> capture(const std::vector<std::string>& cameras) override;

 private:
  void move_arm(int arm, const math::Pose& target);  // carries what the arm holds
  std::vector<math::Pose> ee_;
  std::vector<Object> objects_;
  std::vector<int> keypoint_object_;
  std::vector<Event> events_;
  double time_ = 0;
  int stage_ = 0;
};

// An arm that reaches every pose: solve() succeeds at once with the seed's joints (7, rad), so the solvers'
// reachability terms are met everywhere and cost nothing.
class ReachAnywhereIk : public robot::InverseKinematics {
 public:
  int dof() const override { return 7; }
  robot::IkResult solve(const math::Pose& target, const Eigen::VectorXd& seed) const override;
  const Eigen::VectorXd& reset_posture() const override { return reset_; }

 private:
  Eigen::VectorXd reset_ = Eigen::VectorXd::Zero(7);
};

}  // namespace rekep::test
