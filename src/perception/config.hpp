// Settings of perception: image features, keypoint proposal (A.5), keypoint tracker (A.7) and depth fusion
// (A.8 "Scene Collision Avoidance"). Defaults are the reference's values (configs/config.yaml and the constants
// of keypoint_proposal.py); the paper's variants are options (docs/perception.md).
#pragma once

#include <string>

#include "config/fields.hpp"

namespace rekep::perception {

// Which per-pixel feature backend serves proposal and tracking.
enum class FeatureBackend { builtin, dinov2 };
// Input normalisation of the DINOv2 backend: ImageNet mean/std (what DINOv2 was trained with) or only
// scaling to [0, 1] (what the reference's keypoint_proposal.py feeds it).
enum class ImageNormalization { imagenet, unit };

struct FeatureConfig {
  FeatureBackend backend = FeatureBackend::builtin;
  std::string model;  // DINOv2 ONNX file (backend dinov2); never downloaded by rekep
  ImageNormalization normalization = ImageNormalization::imagenet;
  int input_width = 0;   // px fed to the model, multiple of 14; 0 = floor(image width / 14) · 14
  int input_height = 0;  // px, likewise
  // Built-in backend: weights of its three channel groups (docs/perception.md).
  double colour_weight = 1.0;    // × RGB in [0, 1]
  double normal_weight = 0.5;    // × unit surface normal (world frame)
  double position_scale = 0.10;  // m; world position / position_scale; 0 = no position channels

  template <class V>
  void visit(V& v) {
    v("backend", backend, "per-pixel feature backend",
      config::Choices<FeatureBackend>{{FeatureBackend::builtin, "builtin"}, {FeatureBackend::dinov2, "dinov2"}});
    v("model", model, "DINOv2 ViT-S/14 ONNX file for backend dinov2 (docs/perception.md: how to export it)");
    v("normalization", normalization, "DINOv2 input normalisation",
      config::Choices<ImageNormalization>{{ImageNormalization::imagenet, "imagenet"},
                                          {ImageNormalization::unit, "unit"}});
    v("input_width", input_width, "px model input width (multiple of 14); 0 = from the image", config::non_negative);
    v("input_height", input_height, "px model input height (multiple of 14); 0 = from the image", config::non_negative);
    v("colour_weight", colour_weight, "built-in features: weight of RGB", config::non_negative);
    v("normal_weight", normal_weight, "built-in features: weight of the surface normal", config::non_negative);
    v("position_scale", position_scale, "m, built-in features: position divisor (0 = no position)",
      config::non_negative);
  }
  template <class C>
  void check(C& c) const {  // DINOv2's 14-pixel patches
    c.require(input_width % 14 == 0, "input_width", input_width, "must be 0 or a multiple of 14");
    c.require(input_height % 14 == 0, "input_height", input_height, "must be 0 or a multiple of 14");
  }
};

// k-means of the per-mask PCA features: Euclidean on 3 PCA dims + min–max normalised xyz (reference) or
// cosine on the 3 PCA dims (paper A.5).
enum class ClusterMetric { euclidean_pca_xyz, cosine_pca };

struct ProposerConfig {
  int num_candidates_per_mask = 5;      // k of k-means
  double min_dist_bt_keypoints = 0.06;  // m, Mean Shift bandwidth (paper: 0.08)
  double max_mask_ratio = 0.5;          // masks covering more of the image are skipped
  ClusterMetric metric = ClusterMetric::euclidean_pca_xyz;
  bool pca_center = false;             // centre features before PCA (reference: torch.pca_lowrank(center=False))
  bool mask_center_in_bounds = false;  // paper: skip masks whose 3-D centre lies outside the workspace
  int kmeans_iterations = 100;         // Lloyd iterations at most
  int seed = 0;                        // k-means++ and PCA start

  template <class V>
  void visit(V& v) {
    v("num_candidates_per_mask", num_candidates_per_mask, "k of the per-mask k-means", config::at_least(1));
    v("min_dist_bt_keypoints", min_dist_bt_keypoints, "m, Mean Shift bandwidth merging candidates (paper 0.08)",
      config::positive);
    v("max_mask_ratio", max_mask_ratio, "masks covering more of the image than this fraction are skipped",
      config::above(0).up_to(1));
    v("metric", metric, "k-means metric",
      config::Choices<ClusterMetric>{{ClusterMetric::euclidean_pca_xyz, "euclidean_pca_xyz"},
                                     {ClusterMetric::cosine_pca, "cosine_pca"}});
    v("pca_center", pca_center, "centre features before PCA (paper); reference does not");
    v("mask_center_in_bounds", mask_center_in_bounds, "skip masks whose 3-D centre is outside the workspace (paper)");
    v("kmeans_iterations", kmeans_iterations, "k-means iterations at most", config::at_least(1));
    v("seed", seed, "random seed of k-means++ and the PCA start", config::non_negative);
  }
};

// The rigid-object tracker (perception/rigid_tracker.hpp): depth ICP per rigid group, the end-effector's motion
// for held objects, lost / re-acquired states.
struct RigidTrackerConfig {
  int pixel_stride = 2;              // px, every n-th pixel (each direction) of every frame enters the scene cloud
  double support_margin = 0.006;     // m, points this far above the support plane are object points
  double model_voxel = 0.005;        // m, model point spacing
  double model_radius = 0.12;        // m, region growing reaches this far from the group's keypoints at most
  double seed_radius = 0.03;         // m, region growing starts from the points this close to a keypoint
  double grid_cell = 0.01;           // m, neighbour grid of the scene cloud
  double fit_distance = 0.008;       // m, a model point with a scene point this close (colour-weighted) is an inlier
  double icp_gate = 0.03;            // m, first ICP iteration's correspondence gate (shrinks to fit_distance)
  int icp_iterations = 12;           // ICP iterations at most
  double colour_weight = 0.02;       // m per unit of RGB distance (RGB in [0, 1]) in a correspondence's distance
  double min_fitness = 0.6;          // inlier fraction of the visible model points for a pose to be accepted
  double stay_distance = 0.0005;     // m, a free object keeps its last pose while that pose's mean inlier distance
                                     // is within this of the new fit's (fitness within 0.01); 0 = always move
  double stay_hand_distance = 0.10;  // m, … unless an end-effector is this close to the object's model (+ its radius)
  double min_visible = 0.15;         // fraction of the model a camera must see; fewer = occluded
  double occlusion_band = 0.015;     // m, a model point this far behind the measured depth is hidden (occluded)
  int reacquire_yaws = 12;           // yaw hypotheses about world z per candidate cluster when re-acquiring
  double hand_length = 0.26;         // m, hand box: from this far behind the fingertips (−x, end-effector frame)
  double hand_front = 0.02;          // m, … to this far in front of them (+x)
  double hand_half_width = 0.12;     // m, half extent along the closing direction (y)
  double hand_half_thickness = 0.06;  // m, half extent along z

  template <class V>
  void visit(V& v) {
    v("pixel_stride", pixel_stride, "px, every n-th pixel of each frame enters the scene cloud", config::at_least(1));
    v("support_margin", support_margin, "m, height above the support plane where object points start",
      config::non_negative);
    v("model_voxel", model_voxel, "m, object model point spacing", config::positive);
    v("model_radius", model_radius, "m, region growing reach from the group's keypoints", config::positive);
    v("seed_radius", seed_radius, "m, region growing starts from points this close to a keypoint", config::positive);
    v("grid_cell", grid_cell, "m, cell of the scene cloud's neighbour grid", config::positive);
    v("fit_distance", fit_distance, "m, inlier distance of a model point (colour-weighted)", config::positive);
    v("icp_gate", icp_gate, "m, first ICP correspondence gate (shrinks to fit_distance)", config::positive);
    v("icp_iterations", icp_iterations, "ICP iterations at most", config::at_least(1));
    v("colour_weight", colour_weight, "m per unit RGB distance in a correspondence's distance", config::non_negative);
    v("min_fitness", min_fitness, "inlier fraction of the visible model for a pose to be accepted",
      config::unit_interval);
    v("stay_distance", stay_distance, "m, keep the last pose while it fits within this of the new fit",
      config::non_negative);
    v("stay_hand_distance", stay_hand_distance, "m, no keeping the last pose with an end-effector this near",
      config::non_negative);
    v("min_visible", min_visible, "fraction of the model that must be visible (fewer = occluded)",
      config::unit_interval);
    v("occlusion_band", occlusion_band, "m, behind the measured depth by more than this = occluded", config::positive);
    v("reacquire_yaws", reacquire_yaws, "yaw hypotheses per candidate cluster when re-acquiring", config::at_least(1));
    v("hand_length", hand_length, "m, hand box reach behind the fingertips (end-effector -x)", config::non_negative);
    v("hand_front", hand_front, "m, hand box reach in front of the fingertips (+x)", config::non_negative);
    v("hand_half_width", hand_half_width, "m, hand box half extent along the closing direction", config::non_negative);
    v("hand_half_thickness", hand_half_thickness, "m, hand box half extent along end-effector z", config::non_negative);
  }
};

// Which tracker main.keypoint_source: tracker runs: the A.7 feature matcher, or the rigid-object tracker.
enum class TrackerMethod { features, rigid };

struct TrackerConfig {
  double reference_radius = 0.02;  // m, pixels within this distance of a keypoint form its reference feature
  int top_k = 100;                 // best matches kept per keypoint
  double min_similarity = 0.6;     // cosine cutoff of a match
  double outlier_m = 2.0;          // matches farther than m median deviations from the median are rejected
  int filter_window = 10;          // uniform (moving-average) filter over this many frames
  TrackerMethod method = TrackerMethod::features;
  RigidTrackerConfig rigid;  // method rigid

  template <class V>
  void visit(V& v) {
    v("method", method, "tracker: the A.7 feature matcher or the rigid-object depth tracker",
      config::Choices<TrackerMethod>{{TrackerMethod::features, "features"}, {TrackerMethod::rigid, "rigid"}});
    v("rigid", rigid, "rigid-object tracker (method rigid)");
    v("reference_radius", reference_radius, "m, radius of the reference-feature neighbourhood", config::positive);
    v("top_k", top_k, "best matches per keypoint", config::at_least(1));
    v("min_similarity", min_similarity, "cosine similarity cutoff of a match", config::between(-1, 1));
    v("outlier_m", outlier_m, "median-deviation factor of the outlier rejection", config::positive);
    v("filter_window", filter_window, "frames of the uniform filter", config::at_least(1));
  }
};

struct FusionConfig {
  double surface_band = 0.005;  // m, a voxel centre this close in front of a measured surface is not carved free
  double max_depth = 0.0;       // m, returns farther than this are ignored; 0 = no limit
  bool carve = true;            // occupy the space hidden behind surfaces unless some camera sees it free
  // A voxel some camera saw free stays free while the robot or what it holds hides it from view (and no surface
  // is measured in it), instead of being carved: the arm over a container hides its inside from the camera that
  // saw it empty, and the other cameras see only its walls.
  bool remember_free = true;
  // m, the fused grid reaches this far past the workspace on every side, so that surfaces just outside it (the
  // table top under a workspace that starts above it) are obstacles the distances inside account for.
  double grid_padding = 0.05;

  template <class V>
  void visit(V& v) {
    v("surface_band", surface_band, "m, tolerance in front of a measured surface before space counts as free",
      config::non_negative);
    v("max_depth", max_depth, "m, ignore depth beyond this (0 = no limit)", config::non_negative);
    v("carve", carve, "fill space behind surfaces that no camera sees free (else surfaces only)");
    v("remember_free", remember_free, "space seen free stays free while the robot hides it (no surface in it)");
    v("grid_padding", grid_padding, "m, fused grid margin beyond the workspace (surfaces just outside count)",
      config::non_negative);
  }
};

}  // namespace rekep::perception
