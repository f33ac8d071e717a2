#include "fake_environment.hpp"

#include <stdexcept>

namespace rekep::test {

namespace {
// Pointing down: the approach axis +x along world −z.
const math::Quat kDown(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
}  // namespace

FakeEnvironment::FakeEnvironment(std::vector<math::Vec3> start, std::vector<Object> objects)
    : objects_(std::move(objects)) {
  for (const math::Vec3& p : start) {
    math::Pose e;
    e.position = p;
    e.orientation = kDown;
    ee_.push_back(e);
  }
  for (std::size_t o = 0; o < objects_.size(); ++o)
    for (Eigen::Index i = 0; i < objects_[o].keypoints.rows(); ++i) keypoint_object_.push_back(static_cast<int>(o));
}

std::vector<FakeEnvironment::Event> FakeEnvironment::events_of(Event::Kind kind) const {
  std::vector<Event> out;
  for (const Event& e : events_)
    if (e.kind == kind) out.push_back(e);
  return out;
}

math::Vec3 FakeEnvironment::keypoint(int k) const {
  const int o = keypoint_object_.at(k);
  int row = k;
  for (int p = 0; p < o; ++p) row -= static_cast<int>(objects_[p].keypoints.rows());
  return objects_[o].keypoints.row(row).transpose();
}

void FakeEnvironment::release(int arm) {
  for (Object& o : objects_)
    if (o.held_by == arm) o.held_by = -1;
}

void FakeEnvironment::move_object(int o, const math::Vec3& by) { objects_.at(o).keypoints.rowwise() += by.transpose(); }

agent::Workspace FakeEnvironment::workspace() const {
  return {Eigen::Vector3d(-0.5, -0.5, 0.0), Eigen::Vector3d(0.5, 0.5, 0.6)};
}

math::Points3 FakeEnvironment::register_keypoints(const math::Points3& keypoints) {
  if (keypoints.rows() != static_cast<Eigen::Index>(keypoint_object_.size()))
    throw std::invalid_argument("FakeEnvironment: " + std::to_string(keypoints.rows()) + " keypoints registered, the " +
                                "scene has " + std::to_string(keypoint_object_.size()));
  math::Points3 now(keypoints.rows(), 3);
  for (Eigen::Index k = 0; k < keypoints.rows(); ++k) now.row(k) = keypoint(static_cast<int>(k)).transpose();
  return now;
}

agent::Observation FakeEnvironment::observe() {
  agent::Observation obs;
  obs.time = time_;
  for (int a = 0; a < num_arms(); ++a) {
    agent::ArmState s;
    s.ee_pose = ee_[a];
    s.joints = Eigen::VectorXd::Zero(7);
    for (std::size_t o = 0; o < objects_.size(); ++o)
      if (objects_[o].held_by == a) s.held_object = static_cast<int>(o);
    obs.arms.push_back(s);
    math::Points3 fingers(1, 3);
    fingers.row(0) = ee_[a].position.transpose();
    obs.collision_points.push_back(fingers);
  }
  const int k = static_cast<int>(keypoint_object_.size());
  obs.keypoints.resize(k, 3);
  for (int i = 0; i < k; ++i) obs.keypoints.row(i) = keypoint(i).transpose();
  obs.keypoint_valid.assign(k, true);
  obs.keypoint_object = keypoint_object_;
  obs.esdf = esdf;
  return obs;
}

void FakeEnvironment::move_arm(int arm, const math::Pose& target) {
  const math::Pose delta = target * ee_[arm].inverse();
  for (Object& o : objects_)
    if (o.held_by == arm)
      for (Eigen::Index i = 0; i < o.keypoints.rows(); ++i)
        o.keypoints.row(i) = (delta * math::Vec3(o.keypoints.row(i).transpose())).transpose();
  ee_[arm] = target;
}

agent::ActionReport FakeEnvironment::execute(const agent::Action& action) {
  if (static_cast<int>(action.targets.size()) != num_arms())
    throw std::invalid_argument("FakeEnvironment::execute: " + std::to_string(action.targets.size()) + " targets for " +
                                std::to_string(num_arms()) + " arm(s)");
  if (action.gripper == agent::Gripper::open)
    for (int a = 0; a < num_arms(); ++a) release(a);
  const agent::Workspace w = workspace();
  agent::ActionReport r;
  const bool short_of = action.precise && stage_ == short_stage && stops_short > 0;
  for (int a = 0; a < num_arms() && !frozen; ++a) {
    math::Pose t = action.targets[a];
    const math::Vec3 c = t.position.cwiseMax(w.min).cwiseMin(w.max);
    r.clipped = r.clipped || c != t.position;
    t.position = c;
    const math::Vec3 way = t.position - ee_[a].position;
    if (short_of && way.norm() > short_by) t.position -= short_by * way.normalized();
    move_arm(a, t);
  }
  time_ += action_time;
  r.reached = !frozen && !short_of;
  if (frozen) r.message = "the arm does not move (frozen)";
  if (short_of) {
    --stops_short;
    r.reconfigurations = short_reconfigurations;
    r.message = "stopped short (scripted)";
  }
  Event e{Event::execute, stage_, -1, action, -1};
  events_.push_back(e);
  if (action.gripper == agent::Gripper::close)
    for (int a = 0; a < num_arms(); ++a) close_gripper(a);
  if (after_execute) after_execute(*this, e);
  return r;
}

void FakeEnvironment::open_gripper(int arm) {
  release(arm);
  events_.push_back({Event::open, stage_, arm, {}, -1});
}

void FakeEnvironment::close_gripper(int arm) {
  int best = -1;
  double nearest = grasp_radius;
  for (std::size_t k = 0; k < keypoint_object_.size(); ++k) {
    const Object& o = objects_[keypoint_object_[k]];
    const double d = (keypoint(static_cast<int>(k)) - ee_.at(arm).position).norm();
    if (o.held_by < 0 && d <= nearest) {
      nearest = d;
      best = keypoint_object_[k];
    }
  }
  if (best >= 0) objects_[best].held_by = arm;
  events_.push_back({Event::close, stage_, arm, {}, best});
}

void FakeEnvironment::sleep(double seconds) {
  time_ += seconds;
  events_.push_back({Event::sleep, stage_, -1, {}, -1});
}

bool FakeEnvironment::is_grasping(int object) const {
  return object >= 0 && object < static_cast<int>(objects_.size()) && objects_[object].held_by >= 0;
}

std::vector<perception::CameraFrame> FakeEnvironment::capture(const std::vector<std::string>&) { return {}; }

robot::IkResult ReachAnywhereIk::solve(const math::Pose& target, const Eigen::VectorXd& seed) const {
  robot::IkResult r;
  r.success = target.position.allFinite() && target.orientation.coeffs().allFinite();
  r.q = seed.size() == dof() ? seed : reset_;
  return r;
}

}  // namespace rekep::test
