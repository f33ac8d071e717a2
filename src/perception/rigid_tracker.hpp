// Rigid-object keypoint tracker from RGB-D frames and the robot's own state, no learned model, no segmentation.
//
// A rigid group = the keypoints that came from one mask at proposal (Observation::keypoint_object). Per group:
//   register: the support plane's height (mode of the depth points' world z), then the group's model = the
//             foreground points (above the plane, not in a hand box) region-grown from its keypoints (voxels of
//             model_voxel, mean colour); pose T = identity (model and keypoints in the registration frame);
//   frame:    scene cloud = every pixel_stride-th pixel of every frame back-projected, above the plane, outside
//             the hands' boxes and away from held objects; then per group
//             - held by an arm (the robot's grasp state): the end-effector's motion is the pose, T = ee · ee₀⁻¹ · T₀
//               (ee₀, T₀ at the last update before the grasp);
//             - free: colour-weighted point-to-point ICP from the last pose with a shrinking gate (a robust rigid
//               fit: correspondences past the gate are outliers); the fit is accepted when the inlier fraction
//               of the model points a camera can see (projected in front of the measured depth) is at least
//               min_fitness, and taken only if the last pose fits worse (stay_distance); too few visible =
//               occluded (hold the last pose); a poor fit = lost → re-acquire:
//               each connected foreground cluster of a plausible size is tried with yaw hypotheses about world z
//               (model rotation kept or reset to the registration one), ICP refined, the best fit accepted.
//   keypoint i = T_group · its registration position.
// Frames: world (m); colours RGB in [0, 1].
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "math/sampling.hpp"
#include "perception/camera.hpp"
#include "perception/config.hpp"

namespace rekep::perception {

// What the tracker knows of one arm: its own state.
struct ArmPrior {
  Eigen::Isometry3d ee = Eigen::Isometry3d::Identity();  // end-effector frame in world (+x approach, +y closing)
  int held_group = -1;                                   // group id its gripper holds, -1 = none
};

enum class TrackStatus { tracked, held, occluded, lost, reacquired };
const char* to_string(TrackStatus s);

struct GroupTrack {
  int group = -1;  // the group id (keypoint_object)
  TrackStatus status = TrackStatus::tracked;
  double fitness = 0;  // inlier fraction of the visible model points, [0, 1]
  int visible = 0;     // model points a camera sees
  int model_points = 0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // world from the registration frame
};

struct RigidTrackResult {
  math::Points3 positions;         // K × 3, m, world (the last good estimate for lost keypoints)
  std::vector<bool> found;         // K: tracked, held or re-acquired in this frame
  std::vector<double> confidence;  // K: its group's fitness (0 for keypoints without a model)
  std::vector<GroupTrack> groups;  // one per distinct group id ≥ 0, ascending
};

class RigidTracker {
 public:
  // `region`: world box (m) objects may be in (the workspace, padded); points outside are ignored.
  // Throws std::invalid_argument on a bad config or an empty region.
  RigidTracker(RigidTrackerConfig config, const Eigen::AlignedBox3d& region);
  // `keypoints` K × 3 (world), `groups` K rigid-group ids (-1 = none: the keypoint is held where it is, never
  // found). Throws std::invalid_argument on non-finite keypoints, size mismatch, no frames, malformed frames, or
  // when no depth point lies in the region (no support plane). Returns how many groups got a model.
  int initialize(const math::Points3& keypoints, const std::vector<int>& groups,
                 const std::vector<const CameraFrame*>& frames, const std::vector<ArmPrior>& arms);
  // Tracks one time step from the frames and the arms' state.
  const RigidTrackResult& update(const std::vector<const CameraFrame*>& frames, const std::vector<ArmPrior>& arms);
  const RigidTrackResult& result() const { return result_; }
  int size() const { return int(initial_.rows()); }
  double support_height() const { return support_z_; }  // m, world z of the estimated support plane

 private:
  struct Model {
    int group = -1;
    std::vector<Eigen::Vector3f> points, colours;  // registration frame
    Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
    float radius = 0;  // m, largest distance of a point from the centroid
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    int held_by = -1;  // arm index while held
    Eigen::Isometry3d ee_from_object = Eigen::Isometry3d::Identity();
  };
  struct Fit {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    double fitness = 0;
    int visible = 0;
    double residual = 0;  // m, mean (colour-weighted) distance of the inliers to their scene points
  };
  void scene_cloud(const std::vector<const CameraFrame*>& frames);
  void set_arms(const std::vector<ArmPrior>& arms);  // the hand boxes of this update
  bool in_hand(const Eigen::Vector3f& p) const;      // p (world) inside some arm's hand box
  int nearest(const Eigen::Vector3f& p, const Eigen::Vector3f& colour, float gate, float& distance) const;
  Fit icp(const Model& m, Eigen::Isometry3d pose, const std::vector<const CameraFrame*>& frames);
  Fit evaluate(const Model& m, const Eigen::Isometry3d& pose, const std::vector<const CameraFrame*>& frames);
  bool reacquire(const Model& m, const std::vector<const CameraFrame*>& frames, Fit& best);

  RigidTrackerConfig config_;
  Eigen::AlignedBox3d region_;
  double support_z_ = 0;
  math::Points3 initial_;            // K × 3, registration frame
  std::vector<int> keypoint_model_;  // K: index into models_, -1 = none
  std::vector<Model> models_;
  // Scene cloud in a dense grid of grid_cell over the region: points sorted by cell, cell_start_ offsets.
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<Eigen::Vector3f> scene_, scene_colour_, sorted_, sorted_colour_;
  std::vector<int> scene_cell_, cell_start_;
  std::vector<Eigen::Isometry3f> ee_from_world_;      // per arm, this update
  std::vector<Eigen::Isometry3d> last_ee_;            // per arm, the end-effector at the previous update
  std::vector<Eigen::Isometry3f> camera_from_world_;  // per frame, scratch
  std::vector<unsigned char> visible_;                // per model point, scratch
  RigidTrackResult result_;
};

}  // namespace rekep::perception
