#include "perception/dinov2.hpp"

#include <filesystem>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>

namespace rekep::perception {

namespace {

std::string expected_shapes() {
  return "expected an ONNX export (opset <= 16) of DINOv2 ViT-S/14 with input 1x3xHxW (H, W multiples of 14) "
         "and output 1xTxD tokens (the last (H/14)*(W/14) are patch tokens) or 1xDx(H/14)x(W/14); "
         "docs/perception.md shows how to export it";
}

std::string shape_string(const cv::Mat& m) {
  std::ostringstream s;
  for (int i = 0; i < m.dims; ++i) s << (i ? "x" : "") << m.size[i];
  return s.str();
}

}  // namespace

struct Dinov2Features::Net {
  mutable cv::dnn::Net net;  // forward() is not const in OpenCV
};

Dinov2Features::Dinov2Features(const FeatureConfig& config) : config_(config), net_(std::make_unique<Net>()) {
  const std::string& path = config_.model;
  if (path.empty()) throw std::runtime_error("DINOv2 features: no model file given; " + expected_shapes());
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw std::runtime_error("DINOv2 features: model file '" + path + "' does not exist; " + expected_shapes());
  for (int s : {config_.input_width, config_.input_height})
    if (s < 0 || s % patch_size != 0)
      throw std::runtime_error("DINOv2 features: input_width/input_height must be 0 or multiples of 14, got " +
                               std::to_string(config_.input_width) + "x" + std::to_string(config_.input_height));
  try {
    net_->net = cv::dnn::readNetFromONNX(path);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("DINOv2 features: cannot load '" + path + "' as an ONNX network (" + e.what() + "); " +
                             expected_shapes());
  }
  if (net_->net.empty())
    throw std::runtime_error("DINOv2 features: '" + path + "' holds no network; " + expected_shapes());
  // OpenCV 4.6 fuses MatMul(q, kᵀ)·scale wrongly (docs/toolchain.md): run unfused.
  net_->net.enableFusion(false);
  net_->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net_->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
}

Dinov2Features::~Dinov2Features() = default;

FeatureMap Dinov2Features::extract(const CameraFrame& frame) const {
  if (frame.rgb.empty() || frame.rgb.type() != CV_8UC3)
    throw std::invalid_argument("DINOv2 features: camera frame '" + frame.camera + "' needs a CV_8UC3 rgb image");
  const int W = frame.rgb.cols, H = frame.rgb.rows;
  const int in_w = config_.input_width > 0 ? config_.input_width : W / patch_size * patch_size;
  const int in_h = config_.input_height > 0 ? config_.input_height : H / patch_size * patch_size;
  if (in_w < patch_size || in_h < patch_size)
    throw std::invalid_argument("DINOv2 features: image " + std::to_string(W) + "x" + std::to_string(H) +
                                " of camera '" + frame.camera + "' is smaller than one 14x14 patch");
  cv::Mat resized;
  if (in_w == W && in_h == H)
    resized = frame.rgb;
  else
    cv::resize(frame.rgb, resized, cv::Size(in_w, in_h), 0, 0, cv::INTER_LINEAR);
  cv::Mat image;
  resized.convertTo(image, CV_32FC3, 1.0 / 255.0);
  if (config_.normalization == ImageNormalization::imagenet) {
    cv::subtract(image, cv::Scalar(0.485, 0.456, 0.406), image);
    cv::divide(image, cv::Scalar(0.229, 0.224, 0.225), image);
  }
  const cv::Mat blob = cv::dnn::blobFromImage(image);  // 1 × 3 × H × W, channels in RGB order as given
  const int ph = in_h / patch_size, pw = in_w / patch_size, patches = ph * pw;
  const std::string fed = "1x3x" + std::to_string(in_h) + "x" + std::to_string(in_w);
  cv::Mat out;
  try {
    net_->net.setInput(blob);
    out = net_->net.forward();
  } catch (const cv::Exception& e) {
    throw std::runtime_error("DINOv2 features: model '" + config_.model + "' rejected input " + fed + " (" + e.what() +
                             "); " + expected_shapes() +
                             "; set features.input_width/input_height to the size it was exported with, and run "
                             "tools/dinov2_onnx_for_opencv.py on a PyTorch export (OpenCV 4.6 misreads its "
                             "(D,)-shaped LayerNorm constants)");
  }
  FeatureMap map;
  map.image_width = W;
  map.image_height = H;
  map.grid_width = pw;
  map.grid_height = ph;
  if (out.dims == 3 && out.size[0] == 1 && out.size[1] >= patches) {
    map.dim = out.size[2];
    const float* tokens = out.ptr<float>() + std::size_t(out.size[1] - patches) * map.dim;
    map.grid.assign(tokens, tokens + std::size_t(patches) * map.dim);
  } else if (out.dims == 4 && out.size[0] == 1 && out.size[2] == ph && out.size[3] == pw) {
    map.dim = out.size[1];
    map.grid.resize(std::size_t(patches) * map.dim);
    const float* planes = out.ptr<float>();
    for (int c = 0; c < map.dim; ++c)
      for (int p = 0; p < patches; ++p) map.grid[std::size_t(p) * map.dim + c] = planes[std::size_t(c) * patches + p];
  } else {
    throw std::runtime_error("DINOv2 features: model '" + config_.model + "' gave output " + shape_string(out) +
                             " for input " + fed + ", expected 1xTxD with T >= " + std::to_string(patches) +
                             " or 1xDx" + std::to_string(ph) + "x" + std::to_string(pw) + "; " + expected_shapes());
  }
  if (map.dim < 1) throw std::runtime_error("DINOv2 features: model '" + config_.model + "' gave 0 channels");
  return map;
}

}  // namespace rekep::perception
