// Keypoint tracker (A.7): fixed reference features, per-frame cosine matching over all cameras.
//   start:  reference feature of keypoint i = mean feature of every pixel (all cameras) whose 3-D point lies
//           within reference_radius of it;
//   frame:  cosine similarity of every pixel to each reference; the top_k best with similarity ≥
//           min_similarity; reject matches farther than outlier_m median deviations from their coordinate-wise
//           median; the mean of the rest is the raw estimate; output = mean of the last filter_window raw
//           estimates (uniform filter). A keypoint with no match keeps its last position and is not `found`.
// Pixel features are the feature map's bilinear upsampling, evaluated exactly through the grid (cell dot
// products and a per-cell Gram), so a 384-channel DINOv2 map costs about as much as a 9-channel one.
#pragma once

#include <vector>

#include "math/sampling.hpp"
#include "perception/camera.hpp"
#include "perception/config.hpp"
#include "perception/features.hpp"

namespace rekep::perception {

struct TrackedView {
  const CameraFrame* frame = nullptr;    // depth and extrinsics used; pixels without depth are ignored
  const FeatureMap* features = nullptr;  // of that frame
};

struct TrackResult {
  math::Points3 positions;   // K × 3, m, world: filtered estimates (the last one for lost keypoints)
  std::vector<bool> found;   // K: matched in this frame
  std::vector<int> matches;  // K: inliers used
};

class KeypointTracker {
 public:
  explicit KeypointTracker(TrackerConfig config = {});
  // Records the reference features of `keypoints` (K × 3, world) from the views. A keypoint with no pixel
  // within reference_radius has no reference and is never found. Throws std::invalid_argument on malformed
  // views (null, size mismatch, differing feature dims) or non-finite keypoints. Returns how many got a reference.
  int initialize(const math::Points3& keypoints, const std::vector<TrackedView>& views);
  // Tracks one time step. Allocation-free after the first calls with the same view sizes.
  const TrackResult& update(const std::vector<TrackedView>& views);
  const TrackResult& result() const { return result_; }
  int size() const { return int(reference_.rows()); }

 private:
  struct Match {
    float similarity;
    float x, y, z;
  };
  void validate(const std::vector<TrackedView>& views) const;
  TrackerConfig config_;
  Eigen::MatrixXf reference_;  // K × D, unit rows (zero row = no reference)
  std::vector<bool> has_reference_;
  std::vector<std::vector<Match>> candidates_;         // per keypoint, reused
  std::vector<std::vector<Eigen::Vector3d>> history_;  // per keypoint ring of raw estimates
  std::vector<int> history_next_, history_size_;
  Eigen::MatrixXf cell_dot_;   // cells × K, reused
  Eigen::MatrixXf cell_gram_;  // cells × 6, reused
  std::vector<float> scratch_, distance_;
  TrackResult result_;
};

}  // namespace rekep::perception
