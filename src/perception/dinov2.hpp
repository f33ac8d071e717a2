// DINOv2 ViT-S/14 (plain or with registers) feature backend: an ONNX export the user made on their own machine
// (docs/perception.md), run with OpenCV's dnn module. rekep never downloads weights.
//
// Model contract: input 1 × 3 × H × W float (H, W multiples of 14, the size given by the config or derived
// from the image), output either 1 × T × D tokens with T ≥ (H/14)·(W/14) — the last (H/14)·(W/14) are the
// patch tokens in row-major patch order, anything before them (class token, registers) is dropped — or
// 1 × D × H/14 × W/14. The image is resized to H × W (cv::resize, bilinear, as the reference), scaled to
// [0, 1] and normalised with ImageNet mean/std (or not, `normalization: unit`, as the reference feeds it).
#pragma once

#include <memory>
#include <string>

#include "perception/features.hpp"

namespace rekep::perception {

class Dinov2Features : public FeatureExtractor {
 public:
  static constexpr int patch_size = 14;
  // Loads config.model. Throws std::runtime_error naming the path when it is missing or not a loadable ONNX
  // network, with the expected shapes.
  explicit Dinov2Features(const FeatureConfig& config);
  ~Dinov2Features() override;
  // Patch features (grid H/14 × W/14 × D) of the frame's RGB. Throws std::runtime_error naming the model path,
  // the input shape fed and the output shape got when the network rejects the input or gives a wrong shape.
  FeatureMap extract(const CameraFrame& frame) const override;
  std::string name() const override { return "dinov2"; }

 private:
  struct Net;
  FeatureConfig config_;
  std::unique_ptr<Net> net_;
};

}  // namespace rekep::perception
