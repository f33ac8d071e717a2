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
  std::string model;                 // DINOv2 ONNX file (backend dinov2); never downloaded by rekep
  ImageNormalization normalization = ImageNormalization::imagenet;
  int input_width = 0;               // px fed to the model, multiple of 14; 0 = floor(image width / 14) · 14
  int input_height = 0;              // px, likewise
  // Built-in backend: weights of its three channel groups (docs/perception.md).
  double colour_weight = 1.0;        // × RGB in [0, 1]
  double normal_weight = 0.5;        // × unit surface normal (world frame)
  double position_scale = 0.10;      // m; world position / position_scale; 0 = no position channels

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
  int num_candidates_per_mask = 5;     // k of k-means
  double min_dist_bt_keypoints = 0.06; // m, Mean Shift bandwidth (paper: 0.08)
  double max_mask_ratio = 0.5;         // masks covering more of the image are skipped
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

struct TrackerConfig {
  double reference_radius = 0.02;  // m, pixels within this distance of a keypoint form its reference feature
  int top_k = 100;                 // best matches kept per keypoint
  double min_similarity = 0.6;     // cosine cutoff of a match
  double outlier_m = 2.0;          // matches farther than m median deviations from the median are rejected
  int filter_window = 10;          // uniform (moving-average) filter over this many frames

  template <class V>
  void visit(V& v) {
    v("reference_radius", reference_radius, "m, radius of the reference-feature neighbourhood", config::positive);
    v("top_k", top_k, "best matches per keypoint", config::at_least(1));
    v("min_similarity", min_similarity, "cosine similarity cutoff of a match", config::between(-1, 1));
    v("outlier_m", outlier_m, "median-deviation factor of the outlier rejection", config::positive);
    v("filter_window", filter_window, "frames of the uniform filter", config::at_least(1));
  }
};

struct FusionConfig {
  double surface_band = 0.005;   // m, a voxel centre this close in front of a measured surface is not carved free
  double max_depth = 0.0;        // m, returns farther than this are ignored; 0 = no limit
  bool carve = true;             // occupy the space hidden behind surfaces unless some camera sees it free
  // m, the fused grid reaches this far past the workspace on every side, so that surfaces just outside it (the
  // table top under a workspace that starts above it) are obstacles the distances inside account for.
  double grid_padding = 0.05;

  template <class V>
  void visit(V& v) {
    v("surface_band", surface_band, "m, tolerance in front of a measured surface before space counts as free",
      config::non_negative);
    v("max_depth", max_depth, "m, ignore depth beyond this (0 = no limit)", config::non_negative);
    v("carve", carve, "fill space behind surfaces that no camera sees free (else surfaces only)");
    v("grid_padding", grid_padding, "m, fused grid margin beyond the workspace (surfaces just outside count)",
      config::non_negative);
  }
};

}  // namespace rekep::perception
