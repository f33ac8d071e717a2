// Keypoint proposal (A.5; the reference's keypoint_proposal.py, §5 of reference-behaviour.md): masks → per-mask
// PCA of the features → k-means → one candidate pixel per cluster → 3-D → workspace filter → Mean Shift merge →
// left-to-right order → numbered overlay image for the VLM.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <vector>

#include "math/sampling.hpp"
#include "perception/camera.hpp"
#include "perception/config.hpp"
#include "perception/features.hpp"

namespace rekep::perception {

struct Mask {
  int id = -1;     // rigid-group id carried by its keypoints: the object id (segmentation) or the mask's index
  cv::Mat pixels;  // CV_8UC1, frame size, nonzero = inside
};

// One mask per distinct id of a CV_32SC1 segmentation image, ascending, skipping ids < 0 (background) and
// those in `excluded` (e.g. the robot).
std::vector<Mask> masks_from_segmentation(const cv::Mat& segmentation, const std::vector<int>& excluded = {});

struct Keypoint {
  Eigen::Vector3d position;  // m, world
  Eigen::Vector2i pixel;     // (u = column, v = row) in the proposal frame
  int group = -1;            // rigid group: the id of the mask it came from
};

struct Proposal {
  std::vector<Keypoint> keypoints;  // index = the number drawn on the overlay = the program's keypoint index
  cv::Mat overlay;                  // CV_8UC3 RGB, the frame with numbered marks
  int masks_used = 0;               // masks that passed the filters
  int candidates = 0;               // candidates before the workspace filter and the merge
  math::Points3 positions() const;  // K × 3
};

class KeypointProposer {
 public:
  explicit KeypointProposer(ProposerConfig config = {});
  // Proposes keypoints on `frame` (needs rgb and depth) from its features and masks; `workspace` = the
  // reference's bounds_min / bounds_max (m, world), candidates must lie strictly inside. Masks with no valid depth
  // or fewer pixels than num_candidates_per_mask are skipped. Throws std::invalid_argument on a malformed frame,
  // feature map or mask (naming which).
  Proposal propose(const CameraFrame& frame, const FeatureMap& features, const std::vector<Mask>& masks,
                   const Eigen::AlignedBox3d& workspace) const;
  const ProposerConfig& config() const { return config_; }

 private:
  ProposerConfig config_;
};

// The reference's marks: per keypoint i (in order) a white filled box 30 + 10·(digits − 1) wide and 30 high
// centred on its pixel, a black 2-px border, the index in red (Hershey simplex, scale 0.7, thickness 2).
cv::Mat draw_keypoint_overlay(const cv::Mat& rgb, const std::vector<Keypoint>& keypoints);

}  // namespace rekep::perception
