// Per-pixel image features (A.5): a backend turns a camera frame into a feature map that keypoint proposal and
// the keypoint tracker read per pixel.
//
// A map is stored as a coarse grid (DINOv2: one cell a 14 × 14 patch) and bilinearly upsampled to the image on
// access, exactly as torch.nn.functional.interpolate(mode="bilinear", align_corners=False) — the reference's
// upsampling — without materialising H × W × 384 floats. Per-pixel backends use a grid of the image's size,
// where the upsampling is the identity.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "perception/camera.hpp"
#include "perception/config.hpp"

namespace rekep::perception {

struct FeatureMap {
  int image_width = 0, image_height = 0;  // px, the frame the features describe
  int grid_width = 0, grid_height = 0;    // cells; features of cell (gx, gy) at grid[(gy · grid_width + gx) · dim]
  int dim = 0;                            // channels
  std::vector<float> grid;                // grid_height × grid_width × dim

  // The ≤ 4 grid cells that pixel (u, v) interpolates, weights ≥ 0 summing to 1 (unused taps have weight 0).
  struct Taps {
    int cell[4];
    float weight[4];
  };
  Taps taps(int u, int v) const;
  const float* cell(int index) const { return grid.data() + long(index) * dim; }
  int cells() const { return grid_width * grid_height; }
  // The upsampled feature of pixel (u, v): `dim` floats into out.
  void pixel(int u, int v, float* out) const;
  bool per_pixel() const { return grid_width == image_width && grid_height == image_height; }
};

class FeatureExtractor {
 public:
  virtual ~FeatureExtractor() = default;
  // Features of one frame (RGB; the built-in backend also reads depth). Throws std::invalid_argument on a
  // malformed frame, std::runtime_error when the backend fails (naming the model and the shapes).
  virtual FeatureMap extract(const CameraFrame& frame) const = 0;
  virtual std::string name() const = 0;
};

// Built-in backend, no model needed: per pixel [colour_weight · RGB/255, normal_weight · n, p / position_scale],
// n the unit surface normal from the depth image (world frame, facing the camera; 0 where depth is missing),
// p the back-projected world point (0 where depth is missing). 9 channels (6 with position_scale = 0).
// Deterministic; tells parts of uniformly coloured objects apart by shape and place (docs/perception.md).
class BuiltinFeatures : public FeatureExtractor {
 public:
  explicit BuiltinFeatures(const FeatureConfig& config = {});
  FeatureMap extract(const CameraFrame& frame) const override;
  std::string name() const override { return "builtin"; }

 private:
  FeatureConfig config_;
};

// The backend named by the config (`builtin`, or `dinov2` with `model`). Throws std::runtime_error for a
// missing or unusable model file.
std::unique_ptr<FeatureExtractor> make_feature_extractor(const FeatureConfig& config);
// Parses a command-line spec `builtin` or `dinov2:MODEL.onnx` into `config` (other fields kept).
// Throws std::invalid_argument naming the spec.
FeatureConfig parse_feature_spec(const std::string& spec, FeatureConfig config = {});

}  // namespace rekep::perception
