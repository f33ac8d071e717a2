#include "perception/features.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "perception/dinov2.hpp"

namespace rekep::perception {

namespace {

// torch's area_pixel_compute_source_index for align_corners=False: output index `dst` of `out` samples reads
// the input at src = (dst + 0.5) · in/out − 0.5, clamped at 0; i1 is the next cell unless at the border.
void source_taps(int dst, int out, int in, int& i0, int& i1, float& lambda1) {
  const float scale = float(in) / float(out);
  float src = (float(dst) + 0.5f) * scale - 0.5f;
  if (src < 0.0f) src = 0.0f;
  i0 = std::min(int(src), in - 1);
  i1 = i0 + (i0 < in - 1 ? 1 : 0);
  lambda1 = src - float(i0);
}

}  // namespace

FeatureMap::Taps FeatureMap::taps(int u, int v) const {
  int x0, x1, y0, y1;
  float lx, ly;
  source_taps(u, image_width, grid_width, x0, x1, lx);
  source_taps(v, image_height, grid_height, y0, y1, ly);
  Taps t;
  t.cell[0] = y0 * grid_width + x0;
  t.cell[1] = y0 * grid_width + x1;
  t.cell[2] = y1 * grid_width + x0;
  t.cell[3] = y1 * grid_width + x1;
  t.weight[0] = (1.0f - ly) * (1.0f - lx);
  t.weight[1] = (1.0f - ly) * lx;
  t.weight[2] = ly * (1.0f - lx);
  t.weight[3] = ly * lx;
  return t;
}

void FeatureMap::pixel(int u, int v, float* out) const {
  const Taps t = taps(u, v);
  std::fill(out, out + dim, 0.0f);
  for (int i = 0; i < 4; ++i) {
    if (t.weight[i] == 0.0f) continue;
    const float* f = cell(t.cell[i]);
    for (int c = 0; c < dim; ++c) out[c] += t.weight[i] * f[c];
  }
}

BuiltinFeatures::BuiltinFeatures(const FeatureConfig& config) : config_(config) {
  if (!(config_.position_scale >= 0.0) || !(config_.colour_weight >= 0.0) || !(config_.normal_weight >= 0.0))
    throw std::invalid_argument("features: colour_weight, normal_weight and position_scale must be ≥ 0");
}

FeatureMap BuiltinFeatures::extract(const CameraFrame& frame) const {
  frame.validate();
  const int W = frame.intrinsics.width, H = frame.intrinsics.height;
  const bool position = config_.position_scale > 0.0;
  FeatureMap map;
  map.image_width = map.grid_width = W;
  map.image_height = map.grid_height = H;
  map.dim = position ? 9 : 6;
  map.grid.assign(std::size_t(W) * H * map.dim, 0.0f);

  // Camera-frame points of every pixel (z = 0 where there is no return).
  std::vector<Eigen::Vector3f> pts(std::size_t(W) * H);
  const float fx = float(frame.intrinsics.fx), fy = float(frame.intrinsics.fy), cx = float(frame.intrinsics.cx),
              cy = float(frame.intrinsics.cy);
  for (int v = 0; v < H; ++v) {
    const float* depth = frame.depth.ptr<float>(v);
    Eigen::Vector3f* row = pts.data() + std::size_t(v) * W;
    for (int u = 0; u < W; ++u) {
      const float z = depth[u] > 0.0f && depth[u] < 1e30f ? depth[u] : 0.0f;
      row[u] = Eigen::Vector3f((float(u) - cx) / fx * z, (float(v) - cy) / fy * z, z);
    }
  }
  // Tangent along one axis: of the two one-sided differences to neighbours with a return, the one with the
  // smaller depth change (more likely on the same surface); zero when neither has one.
  auto tangent = [](const Eigen::Vector3f& p, const Eigen::Vector3f* before, const Eigen::Vector3f* after) {
    const bool b = before && before->z() > 0.0f, a = after && after->z() > 0.0f;
    if (a && (!b || std::abs(after->z() - p.z()) <= std::abs(p.z() - before->z()))) return Eigen::Vector3f(*after - p);
    if (b) return Eigen::Vector3f(p - *before);
    return Eigen::Vector3f(Eigen::Vector3f::Zero());
  };
  const Eigen::Matrix3f R = frame.world_from_camera.linear().cast<float>();
  const Eigen::Vector3f t = frame.world_from_camera.translation().cast<float>();
  const float cw = float(config_.colour_weight / 255.0), nw = float(config_.normal_weight);
  const float pinv = position ? float(1.0 / config_.position_scale) : 0.0f;
  for (int v = 0; v < H; ++v) {
    const cv::Vec3b* rgb = frame.rgb.ptr<cv::Vec3b>(v);
    const Eigen::Vector3f* row = pts.data() + std::size_t(v) * W;
    for (int u = 0; u < W; ++u) {
      float* f = map.grid.data() + (std::size_t(v) * W + u) * map.dim;
      for (int c = 0; c < 3; ++c) f[c] = cw * float(rgb[u][c]);
      const Eigen::Vector3f& p = row[u];
      if (p.z() <= 0.0f) continue;
      const Eigen::Vector3f du = tangent(p, u > 0 ? row + u - 1 : nullptr, u + 1 < W ? row + u + 1 : nullptr);
      const Eigen::Vector3f dv = tangent(p, v > 0 ? row + u - W : nullptr, v + 1 < H ? row + u + W : nullptr);
      Eigen::Vector3f n = du.cross(dv);
      if (const float len = n.norm(); len > 0.0f) {
        n /= len;
        if (n.dot(p) > 0.0f) n = -n;  // face the camera
        n = R * n;
        for (int c = 0; c < 3; ++c) f[3 + c] = nw * n[c];
      }
      if (position) {
        const Eigen::Vector3f w = R * p + t;
        for (int c = 0; c < 3; ++c) f[6 + c] = pinv * w[c];
      }
    }
  }
  return map;
}

std::unique_ptr<FeatureExtractor> make_feature_extractor(const FeatureConfig& config) {
  if (config.backend == FeatureBackend::dinov2) return std::make_unique<Dinov2Features>(config);
  return std::make_unique<BuiltinFeatures>(config);
}

FeatureConfig parse_feature_spec(const std::string& spec, FeatureConfig config) {
  if (spec == "builtin") {
    config.backend = FeatureBackend::builtin;
  } else if (spec.rfind("dinov2:", 0) == 0 && spec.size() > 7) {
    config.backend = FeatureBackend::dinov2;
    config.model = spec.substr(7);
  } else {
    throw std::invalid_argument("features: expected 'builtin' or 'dinov2:MODEL.onnx', got '" + spec + "'");
  }
  return config;
}

}  // namespace rekep::perception
