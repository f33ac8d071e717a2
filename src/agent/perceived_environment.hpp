// Vision in the loop: an Environment whose observed keypoints come from the keypoint tracker (A.7) and/or whose
// ESDF comes from depth fusion (A.8 "Scene Collision Avoidance"), both computed from the wrapped environment's
// camera frames (Environment::capture, every camera it has). Arms, grasp state, collision points and actions
// pass through unchanged. A real robot implements the plain Environment (arms and RGB-D cameras with
// segmentation) and gets the paper's perception by wrapping it; in simulation the wrapped world's ground truth
// stays the default (config main.keypoint_source / main.esdf_source) and the reference for comparison.
//
// Segmentation the frames must carry for fusion: object ids (Observation::keypoint_object's) per pixel,
// perception::kRobotSegment on the robot; robot pixels and held objects' pixels are left out of the ESDF.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "agent/environment.hpp"
#include "config/config.hpp"
#include "perception/depth_fusion.hpp"
#include "perception/features.hpp"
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
  ActionReport execute(const Action& action) override { return inner_.execute(action); }
  void open_gripper(int arm) override { inner_.open_gripper(arm); }
  void close_gripper(int arm) override { inner_.close_gripper(arm); }
  void sleep(double seconds) override { inner_.sleep(seconds); }
  bool is_grasping(int object) const override { return inner_.is_grasping(object); }
  std::vector<perception::CameraFrame> capture(const std::vector<std::string>& cameras = {}) override {
    return inner_.capture(cameras);
  }

  bool tracking() const { return tracker_.has_value(); }
  bool fusing() const { return fusion_.has_value(); }

 private:
  struct Views {
    std::vector<perception::CameraFrame> frames;
    std::vector<perception::FeatureMap> features;
    std::vector<perception::TrackedView> tracked;
  };
  Views views(bool with_features) const;

  Environment& inner_;
  std::unique_ptr<perception::FeatureExtractor> extractor_;
  std::optional<perception::KeypointTracker> tracker_;
  std::optional<perception::DepthFusion> fusion_;
};

}  // namespace rekep::agent
