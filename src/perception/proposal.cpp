#include "perception/proposal.hpp"

#include <algorithm>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <stdexcept>
#include <string>

#include "perception/clustering.hpp"

namespace rekep::perception {

std::vector<Mask> masks_from_segmentation(const cv::Mat& segmentation, const std::vector<int>& excluded) {
  if (segmentation.empty() || segmentation.type() != CV_32SC1)
    throw std::invalid_argument("masks_from_segmentation: need a non-empty CV_32SC1 segmentation image");
  std::set<int> ids;
  for (int v = 0; v < segmentation.rows; ++v) {
    const int* row = segmentation.ptr<int>(v);
    for (int u = 0; u < segmentation.cols; ++u) ids.insert(row[u]);
  }
  std::vector<Mask> masks;
  for (int id : ids) {
    if (id < 0 || std::find(excluded.begin(), excluded.end(), id) != excluded.end()) continue;
    Mask m;
    m.id = id;
    m.pixels = segmentation == id;
    masks.push_back(std::move(m));
  }
  return masks;
}

math::Points3 Proposal::positions() const {
  math::Points3 p(Eigen::Index(keypoints.size()), 3);
  for (std::size_t i = 0; i < keypoints.size(); ++i) p.row(Eigen::Index(i)) = keypoints[i].position.transpose();
  return p;
}

KeypointProposer::KeypointProposer(ProposerConfig config) : config_(config) {
  if (config_.num_candidates_per_mask < 1)
    throw std::invalid_argument("keypoint_proposer.num_candidates_per_mask must be ≥ 1, got " +
                                std::to_string(config_.num_candidates_per_mask));
  if (!(config_.min_dist_bt_keypoints > 0))
    throw std::invalid_argument("keypoint_proposer.min_dist_bt_keypoints must be > 0 m");
  if (!(config_.max_mask_ratio > 0 && config_.max_mask_ratio <= 1))
    throw std::invalid_argument("keypoint_proposer.max_mask_ratio must be in (0, 1]");
}

namespace {

bool strictly_inside(const Eigen::AlignedBox3d& box, const Eigen::Vector3d& p) {
  return (p.array() > box.min().array()).all() && (p.array() < box.max().array()).all();
}

// Each column mapped to [0, 1] by its min and max (a constant column becomes 0).
void min_max_normalise(RowsD& x) {
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    const double lo = x.col(c).minCoeff(), range = x.col(c).maxCoeff() - lo;
    if (range > 0)
      x.col(c) = ((x.col(c).array() - lo) / range).matrix();
    else
      x.col(c).setZero();
  }
}

}  // namespace

Proposal KeypointProposer::propose(const CameraFrame& frame, const FeatureMap& features, const std::vector<Mask>& masks,
                                   const Eigen::AlignedBox3d& workspace) const {
  frame.validate();
  const int W = frame.intrinsics.width, H = frame.intrinsics.height, k = config_.num_candidates_per_mask;
  if (features.image_width != W || features.image_height != H || features.dim < 1 ||
      features.grid.size() != std::size_t(features.cells()) * features.dim)
    throw std::invalid_argument("keypoint proposal: feature map (" + std::to_string(features.image_width) + "x" +
                                std::to_string(features.image_height) + ", dim " + std::to_string(features.dim) +
                                ") does not describe camera frame '" + frame.camera + "' (" + std::to_string(W) + "x" +
                                std::to_string(H) + ")");
  Proposal out;
  std::vector<Keypoint> candidates;
  for (std::size_t m = 0; m < masks.size(); ++m) {
    const cv::Mat& mp = masks[m].pixels;
    if (mp.rows != H || mp.cols != W || mp.type() != CV_8UC1)
      throw std::invalid_argument("keypoint proposal: mask " + std::to_string(m) + " (id " +
                                  std::to_string(masks[m].id) + ") must be a " + std::to_string(H) + "x" +
                                  std::to_string(W) + " CV_8UC1 image");
    if (double(cv::countNonZero(mp)) / (double(W) * H) > config_.max_mask_ratio) continue;
    std::vector<int> pixels;
    std::vector<Eigen::Vector3d> points;
    for (int v = 0; v < H; ++v) {
      const uchar* row = mp.ptr<uchar>(v);
      for (int u = 0; u < W; ++u)
        if (row[u] != 0)
          if (const float z = frame.depth_at(u, v); z > 0.0f) {
            pixels.push_back(v * W + u);
            points.push_back(frame.back_project(u, v, z));
          }
    }
    if (int(pixels.size()) < k) continue;
    if (config_.mask_center_in_bounds) {
      Eigen::Vector3d centre = Eigen::Vector3d::Zero();
      for (const Eigen::Vector3d& p : points) centre += p;
      if (!strictly_inside(workspace, centre / double(points.size()))) continue;
    }
    ++out.masks_used;
    const Eigen::Index n = Eigen::Index(pixels.size());
    RowsD pca = pca_project(features, pixels, std::min(3, features.dim), config_.pca_center,
                            unsigned(config_.seed) + unsigned(m), 100);
    std::vector<int> label;
    RowsD centres;
    if (config_.metric == ClusterMetric::cosine_pca) {
      label = cosine_kmeans(pca, k, config_.kmeans_iterations, unsigned(config_.seed), centres);
      for (Eigen::Index i = 0; i < n; ++i)
        if (const double len = pca.row(i).norm(); len > 0) pca.row(i) /= len;
    } else {
      min_max_normalise(pca);
      RowsD xyz(n, 3);
      for (Eigen::Index i = 0; i < n; ++i) xyz.row(i) = points[std::size_t(i)].transpose();
      min_max_normalise(xyz);
      cv::Mat data(int(n), int(pca.cols() + 3), CV_32F);
      for (int i = 0; i < int(n); ++i) {
        float* r = data.ptr<float>(i);
        for (Eigen::Index c = 0; c < pca.cols(); ++c) r[c] = float(pca(i, c));
        for (int c = 0; c < 3; ++c) r[pca.cols() + c] = float(xyz(i, c));
      }
      cv::Mat labels, cv_centres;
      cv::theRNG() = cv::RNG(std::uint64_t(config_.seed) + 1);
      cv::kmeans(data, k, labels,
                 cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, config_.kmeans_iterations, 1e-4), 1,
                 cv::KMEANS_PP_CENTERS, cv_centres);
      label.assign(labels.begin<int>(), labels.end<int>());
      centres.resize(k, pca.cols());
      for (int c = 0; c < k; ++c)
        for (Eigen::Index d = 0; d < pca.cols(); ++d) centres(c, d) = cv_centres.at<float>(c, int(d));
    }
    // Per cluster, the member whose (PCA) feature is nearest the cluster centre's PCA part.
    for (int c = 0; c < k; ++c) {
      Eigen::Index best = -1;
      double best_d = INFINITY;
      for (Eigen::Index i = 0; i < n; ++i) {
        if (label[std::size_t(i)] != c) continue;
        const double d = (pca.row(i) - centres.row(c)).squaredNorm();
        if (d < best_d) {
          best_d = d;
          best = i;
        }
      }
      if (best < 0) continue;
      const int px = pixels[std::size_t(best)];
      candidates.push_back({points[std::size_t(best)], Eigen::Vector2i(px % W, px / W), masks[m].id});
    }
  }
  out.candidates = int(candidates.size());
  std::erase_if(candidates, [&](const Keypoint& c) { return !strictly_inside(workspace, c.position); });
  // Merge candidates closer than the bandwidth: keep the candidate nearest each Mean Shift mode.
  std::vector<Eigen::Vector3d> where;
  for (const Keypoint& c : candidates) where.push_back(c.position);
  std::vector<bool> taken(candidates.size(), false);
  for (const Eigen::Vector3d& mode : mean_shift(where, config_.min_dist_bt_keypoints)) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < where.size(); ++i)
      if ((where[i] - mode).squaredNorm() < (where[best] - mode).squaredNorm()) best = i;
    if (!taken[best]) {
      taken[best] = true;
      out.keypoints.push_back(candidates[best]);
    }
  }
  // The reference's np.lexsort((row, col)): by column, then row.
  std::stable_sort(out.keypoints.begin(), out.keypoints.end(), [](const Keypoint& a, const Keypoint& b) {
    return a.pixel.x() != b.pixel.x() ? a.pixel.x() < b.pixel.x() : a.pixel.y() < b.pixel.y();
  });
  out.overlay = draw_keypoint_overlay(frame.rgb, out.keypoints);
  return out;
}

cv::Mat draw_keypoint_overlay(const cv::Mat& rgb, const std::vector<Keypoint>& keypoints) {
  cv::Mat img = rgb.clone();
  for (std::size_t i = 0; i < keypoints.size(); ++i) {
    const std::string text = std::to_string(i);
    const int len = int(text.size()), bw = 30 + 10 * (len - 1), bh = 30;
    const int u = keypoints[i].pixel.x(), v = keypoints[i].pixel.y();
    const cv::Point a(u - bw / 2, v - bh / 2), b(u + bw / 2, v + bh / 2);
    cv::rectangle(img, a, b, cv::Scalar(255, 255, 255), cv::FILLED);
    cv::rectangle(img, a, b, cv::Scalar(0, 0, 0), 2);
    cv::putText(img, text, cv::Point(u - 7 * len, v + 7), cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(255, 0, 0), 2);
  }
  return img;
}

}  // namespace rekep::perception
