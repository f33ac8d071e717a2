// Vision in the loop: an Environment whose observed keypoints come from the keypoint tracker (A.7) and/or whose
// ESDF comes from depth fusion (A.8 "Scene Collision Avoidance"), both computed from the wrapped environment's
// camera frames (Environment::capture, every camera it has). Arms, grasp state, collision points and actions
// pass through unchanged. A real robot implements the plain Environment (arms and RGB-D cameras with
// segmentation) and gets the paper's perception by wrapping it; in simulation the wrapped world's ground truth
// stays the default (config main.keypoint_source / main.esdf_source) and the reference for comparison.
//
// Tracker (config keypoint_tracker.method): `features` = the A.7 matcher over feature maps; `rigid` =
// perception::RigidTracker over depth and colour with the arms' own state (end-effector poses, what each
// gripper holds) as the prior; it runs on every observation and after every action and sleep (the camera
// stream between the loop's observations). It reads no segmentation. The rigid groups are the keypoints'
// owners at registration (Observation::keypoint_object: the proposal's masks).
// With a run log set, each tracker update appends {"event": "track", …} with the tracked keypoints' error
// against the wrapped environment's own keypoints (simulation: ground truth), measured and never fed back,
// and "keypoint_lost" / "keypoint_found" events when a keypoint's track state changes (docs/run-log.md).
//
// Segmentation the frames must carry for fusion: object ids (Observation::keypoint_object's) per pixel,
// perception::kRobotSegment on the robot; robot pixels and held objects' pixels are left out of the ESDF.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "agent/environment.hpp"
#include "agent/run_log.hpp"
#include "config/config.hpp"
#include "perception/depth_fusion.hpp"
#include "perception/features.hpp"
#include "perception/rigid_tracker.hpp"
#include "perception/tracker.hpp"

namespace rekep::agent {

class PerceivedEnvironment final : public Environment {
 public:
  // Keeps a reference to `inner`, which must outlive this. Uses config.main's sources and workspace, the
  // features, keypoint_tracker and fusion sections. Throws what make_feature_extractor throws (a bad model).
  PerceivedEnvironment(Environment& inner, const Config& config);

  int num_arms() const override { return inner_.num_arms(); }
  Workspace workspace() const override { return inner_.workspace(); }
  // Registers with the inner environment, then (tracker) records each keypoint's reference feature from the
  // current frames. A keypoint no camera sees gets no reference and is reported lost from then on.
  math::Points3 register_keypoints(const math::Points3& keypoints) override;
  Observation observe() override;
  ActionReport execute(const Action& action) override;
  void open_gripper(int arm) override { inner_.open_gripper(arm); }
  void close_gripper(int arm) override { inner_.close_gripper(arm); }
  void sleep(double seconds) override;
  bool is_grasping(int object) const override { return inner_.is_grasping(object); }
  std::vector<perception::CameraFrame> capture(const std::vector<std::string>& cameras = {}) override {
    return inner_.capture(cameras);
  }

  bool tracking() const { return tracker_.has_value() || rigid_.has_value(); }
  // Where tracker records go (nullptr = nowhere); must outlive this or be reset.
  void set_log(RunLog* log) { log_ = log; }
  // The tracked keypoints' error against the wrapped environment's keypoints over all updates so far:
  // {"updates", "mean_mm", "p95_mm", "max_mm", "per_keypoint": [{mean_mm, p95_mm, max_mm}], "lost_events"};
  // null when not tracking.
  nlohmann::json tracking_report() const;
  bool fusing() const { return fusion_.has_value(); }

 private:
  struct Views {
    std::vector<perception::CameraFrame> frames;
    std::vector<perception::FeatureMap> features;
    std::vector<perception::TrackedView> tracked;
  };
  Views views(bool with_features) const;
  static std::vector<perception::ArmPrior> arm_priors(const Observation& obs);
  // One rigid-tracker step on fresh frames; logs it. Returns the tracked keypoints.
  const perception::RigidTrackResult& track_rigid(const Observation& truth,
                                                  const std::vector<perception::CameraFrame>& frames);

  Environment& inner_;
  std::unique_ptr<perception::FeatureExtractor> extractor_;
  std::optional<perception::KeypointTracker> tracker_;
  std::optional<perception::RigidTracker> rigid_;
  std::optional<perception::DepthFusion> fusion_;
  RunLog* log_ = nullptr;
  std::vector<std::vector<double>> errors_mm_;  // per keypoint, every update's error (mm)
  std::vector<double> found_errors_mm_;         // every update's error of the keypoints the tracker found (mm)
  std::vector<bool> last_found_;
  int lost_events_ = 0;
};

}  // namespace rekep::agent
