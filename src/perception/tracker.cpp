#include "perception/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rekep::perception {

namespace {

// Median as numpy computes it (mean of the two middle values for an even count). Reorders `x`.
float median(std::vector<float>& x) {
  const std::size_t n = x.size(), h = n / 2;
  std::nth_element(x.begin(), x.begin() + long(h), x.end());
  const float upper = x[h];
  if (n % 2 == 1) return upper;
  return 0.5f * (upper + *std::max_element(x.begin(), x.begin() + long(h)));
}

using GridF = Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;

}  // namespace

KeypointTracker::KeypointTracker(TrackerConfig config) : config_(config) {
  if (!(config_.reference_radius > 0) || config_.top_k < 1 || config_.filter_window < 1 || !(config_.outlier_m > 0))
    throw std::invalid_argument(
        "keypoint_tracker: reference_radius and outlier_m must be > 0, top_k and filter_window ≥ 1");
}

void KeypointTracker::validate(const std::vector<TrackedView>& views) const {
  if (views.empty()) throw std::invalid_argument("keypoint tracker: no camera views given");
  for (std::size_t i = 0; i < views.size(); ++i) {
    const TrackedView& v = views[i];
    if (!v.frame || !v.features)
      throw std::invalid_argument("keypoint tracker: view " + std::to_string(i) + " is null");
    const FeatureMap& f = *v.features;
    const Intrinsics& k = v.frame->intrinsics;
    if (f.image_width != k.width || f.image_height != k.height || v.frame->depth.rows != k.height ||
        v.frame->depth.cols != k.width || v.frame->depth.type() != CV_32FC1 ||
        f.grid.size() != std::size_t(f.cells()) * f.dim || f.dim < 1)
      throw std::invalid_argument("keypoint tracker: view " + std::to_string(i) + " (camera '" + v.frame->camera +
                                  "'): depth, intrinsics and feature map sizes disagree");
    if (reference_.cols() > 0 && f.dim != reference_.cols())
      throw std::invalid_argument("keypoint tracker: view " + std::to_string(i) + " has " + std::to_string(f.dim) +
                                  " feature channels, the references " + std::to_string(reference_.cols()));
  }
}

int KeypointTracker::initialize(const math::Points3& keypoints, const std::vector<TrackedView>& views) {
  reference_.resize(0, 0);
  validate(views);
  if (!keypoints.allFinite()) throw std::invalid_argument("keypoint tracker: keypoints must be finite");
  const Eigen::Index K = keypoints.rows();
  const int D = views[0].features->dim;
  for (const TrackedView& v : views)
    if (v.features->dim != D) throw std::invalid_argument("keypoint tracker: views differ in feature channels");
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(K, D);
  std::vector<int> count(std::size_t(K), 0);
  std::vector<float> f(static_cast<std::size_t>(D));
  const double r2 = config_.reference_radius * config_.reference_radius;
  for (const TrackedView& view : views) {
    const CameraFrame& fr = *view.frame;
    for (int v = 0; v < fr.intrinsics.height; ++v)
      for (int u = 0; u < fr.intrinsics.width; ++u) {
        const float z = fr.depth_at(u, v);
        if (z <= 0.0f) continue;
        const Eigen::Vector3d p = fr.back_project(u, v, z);
        bool have = false;
        for (Eigen::Index k = 0; k < K; ++k) {
          if ((keypoints.row(k).transpose() - p).squaredNorm() > r2) continue;
          if (!have) view.features->pixel(u, v, f.data());
          have = true;
          for (int c = 0; c < D; ++c) sum(k, c) += f[std::size_t(c)];
          ++count[std::size_t(k)];
        }
      }
  }
  reference_ = Eigen::MatrixXf::Zero(K, D);
  has_reference_.assign(std::size_t(K), false);
  int with = 0;
  for (Eigen::Index k = 0; k < K; ++k) {
    const double len = sum.row(k).norm();
    if (count[std::size_t(k)] == 0 || len == 0.0) continue;
    reference_.row(k) = (sum.row(k) / len).cast<float>();
    has_reference_[std::size_t(k)] = true;
    ++with;
  }
  candidates_.assign(std::size_t(K), {});
  const int window = config_.filter_window;
  history_.assign(std::size_t(K), std::vector<Eigen::Vector3d>(std::size_t(window)));
  history_size_.assign(std::size_t(K), 1);
  for (Eigen::Index k = 0; k < K; ++k) history_[std::size_t(k)][0] = keypoints.row(k).transpose();
  history_next_.assign(std::size_t(K), 1 % window);
  result_.positions = keypoints;
  result_.found = has_reference_;
  result_.matches.assign(std::size_t(K), 0);
  return with;
}

const TrackResult& KeypointTracker::update(const std::vector<TrackedView>& views) {
  validate(views);
  const Eigen::Index K = reference_.rows();
  for (auto& c : candidates_) c.clear();
  const float cutoff = float(config_.min_similarity);
  for (const TrackedView& view : views) {
    const FeatureMap& fm = *view.features;
    const CameraFrame& fr = *view.frame;
    const int D = fm.dim, gw = fm.grid_width, cells = fm.cells();
    const GridF F(fm.grid.data(), cells, D);
    cell_dot_.noalias() = F * reference_.transpose();  // cells × K
    // Per-cell Gram entries: ‖g‖², and (bilinear maps only) g·right, g·down, g·down-right, right·down.
    const bool interpolated = !fm.per_pixel();
    cell_gram_.resize(cells, interpolated ? 5 : 1);
    for (int c = 0; c < cells; ++c) {
      const int gx = c % gw, gy = c / gw;
      cell_gram_(c, 0) = F.row(c).squaredNorm();
      if (!interpolated) continue;
      const bool right = gx + 1 < gw, down = gy + 1 < fm.grid_height;
      cell_gram_(c, 1) = right ? F.row(c).dot(F.row(c + 1)) : 0.0f;
      cell_gram_(c, 2) = down ? F.row(c).dot(F.row(c + gw)) : 0.0f;
      cell_gram_(c, 3) = right && down ? F.row(c).dot(F.row(c + gw + 1)) : 0.0f;
      cell_gram_(c, 4) = right && down ? F.row(c + 1).dot(F.row(c + gw)) : 0.0f;
    }
    // a·b for two cells at most one apart in each direction.
    auto dot = [&](int a, int b) -> float {
      if (a == b) return cell_gram_(a, 0);
      if (a > b) std::swap(a, b);
      const int dy = b / gw - a / gw, dx = b % gw - a % gw;
      if (dy == 0) return cell_gram_(a, 1);
      if (dx == 0) return cell_gram_(a, 2);
      if (dx == 1) return cell_gram_(a, 3);
      return cell_gram_(a - 1, 4);  // b is down-left of a: (a − 1)'s right·down
    };
    const Eigen::Matrix3d R = fr.world_from_camera.linear();
    const Eigen::Vector3d t = fr.world_from_camera.translation();
    const Intrinsics& in = fr.intrinsics;
    scratch_.resize(std::size_t(K));
    for (int v = 0; v < in.height; ++v) {
      const float* depth = fr.depth.ptr<float>(v);
      for (int u = 0; u < in.width; ++u) {
        const float z = depth[u];
        if (!(z > 0.0f && z < 1e30f)) continue;
        const FeatureMap::Taps tp = fm.taps(u, v);
        float norm2 = 0.0f;
        for (int i = 0; i < 4; ++i) {
          if (tp.weight[i] == 0.0f) continue;
          for (int j = 0; j < 4; ++j)
            if (tp.weight[j] != 0.0f) norm2 += tp.weight[i] * tp.weight[j] * dot(tp.cell[i], tp.cell[j]);
        }
        if (!(norm2 > 0.0f)) continue;
        const float inv = 1.0f / std::sqrt(norm2);
        bool any = false;
        for (Eigen::Index k = 0; k < K; ++k) {
          float num = 0.0f;
          for (int i = 0; i < 4; ++i)
            if (tp.weight[i] != 0.0f) num += tp.weight[i] * cell_dot_(tp.cell[i], k);
          scratch_[std::size_t(k)] = num * inv;
          any = any || (has_reference_[std::size_t(k)] && num * inv >= cutoff);
        }
        if (!any) continue;
        const Eigen::Vector3d p = R * (double(z) * in.pixel_ray(u, v)) + t;
        for (Eigen::Index k = 0; k < K; ++k)
          if (has_reference_[std::size_t(k)] && scratch_[std::size_t(k)] >= cutoff)
            candidates_[std::size_t(k)].push_back({scratch_[std::size_t(k)], float(p.x()), float(p.y()), float(p.z())});
      }
    }
  }
  for (Eigen::Index k = 0; k < K; ++k) {
    std::vector<Match>& c = candidates_[std::size_t(k)];
    const std::size_t top = std::size_t(config_.top_k);
    if (c.size() > top) {
      std::nth_element(c.begin(), c.begin() + long(top) - 1, c.end(),
                       [](const Match& a, const Match& b) { return a.similarity > b.similarity; });
      c.resize(top);
    }
    result_.found[std::size_t(k)] = !c.empty();
    result_.matches[std::size_t(k)] = 0;
    if (c.empty()) continue;
    // Median deviation outlier rejection around the coordinate-wise median.
    Eigen::Vector3f med;
    for (int a = 0; a < 3; ++a) {
      scratch_.clear();
      for (const Match& m : c) scratch_.push_back(a == 0 ? m.x : a == 1 ? m.y : m.z);
      med[a] = median(scratch_);
    }
    distance_.clear();
    for (const Match& m : c) distance_.push_back((Eigen::Vector3f(m.x, m.y, m.z) - med).norm());
    scratch_.assign(distance_.begin(), distance_.end());  // the median reorders its input
    const float mdev = median(scratch_);
    const std::vector<float>& dist = distance_;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    int inliers = 0;
    for (std::size_t i = 0; i < c.size(); ++i)
      if (mdev == 0.0f || dist[i] / mdev < float(config_.outlier_m)) {
        mean += Eigen::Vector3d(c[i].x, c[i].y, c[i].z);
        ++inliers;
      }
    mean /= inliers;
    result_.matches[std::size_t(k)] = inliers;
    // Uniform filter over the last filter_window raw estimates.
    auto& h = history_[std::size_t(k)];
    h[std::size_t(history_next_[std::size_t(k)])] = mean;
    history_next_[std::size_t(k)] = (history_next_[std::size_t(k)] + 1) % config_.filter_window;
    history_size_[std::size_t(k)] = std::min(history_size_[std::size_t(k)] + 1, config_.filter_window);
    Eigen::Vector3d avg = Eigen::Vector3d::Zero();
    for (int i = 0; i < history_size_[std::size_t(k)]; ++i) avg += h[std::size_t(i)];
    result_.positions.row(k) = (avg / history_size_[std::size_t(k)]).transpose();
  }
  return result_;
}

}  // namespace rekep::perception
