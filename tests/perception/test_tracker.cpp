// Keypoint tracker (A.7) on synthetic sequences with known motion: an object moved and rotated across frames,
// seen by two cameras, partly hidden by an "arm". Features are given: a smooth descriptor of each surface
// point in its object's frame (what an ideal backbone would produce), plus noise.
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <random>

#include "perception/tracker.hpp"
#include "scenes.hpp"

namespace rekep::perception {
namespace {

constexpr int kObject = 5, kDim = 32;

struct Descriptor {
  Eigen::Matrix<double, kDim, 3> omega;               // rad/m
  std::vector<Eigen::Matrix<double, kDim, 1>> phase;  // per primitive
  explicit Descriptor(int primitives) {
    std::mt19937 rng(17);
    std::normal_distribution<double> n;
    std::uniform_real_distribution<double> ph(0, 2 * M_PI);
    for (int i = 0; i < kDim; ++i) {
      Eigen::Vector3d w(n(rng), n(rng), n(rng));
      omega.row(i) = (w.normalized() * (25.0 + 25.0 * (i % 5) / 4.0)).transpose();
    }
    for (int p = 0; p < primitives; ++p) {
      Eigen::Matrix<double, kDim, 1> f;
      for (int i = 0; i < kDim; ++i) f[i] = ph(rng);
      phase.push_back(f);
    }
  }
  // Per-pixel features of a rendered view, with Gaussian noise of `sigma` per channel.
  FeatureMap features(const RenderedView& view, double sigma, unsigned seed) const {
    const int W = view.frame.intrinsics.width, H = view.frame.intrinsics.height;
    FeatureMap m;
    m.image_width = m.grid_width = W;
    m.image_height = m.grid_height = H;
    m.dim = kDim;
    m.grid.assign(std::size_t(W) * H * kDim, 0.0f);
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, sigma);
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const int prim = view.primitive.at<int>(v, u);
        if (prim < 0) continue;
        const cv::Vec3f l = view.local_points.at<cv::Vec3f>(v, u);
        const Eigen::Matrix<double, kDim, 1> f =
            (omega * Eigen::Vector3d(l[0], l[1], l[2]) + phase[std::size_t(prim)]).array().sin().matrix();
        for (int c = 0; c < kDim; ++c) m.grid[(std::size_t(v) * W + u) * kDim + c] = float(f[c] + n(rng));
      }
    return m;
  }
};

// The same features on a grid coarser by `factor` (cell = mean of its pixels), as a patch backbone gives them.
FeatureMap coarsen(const FeatureMap& f, int factor) {
  FeatureMap m;
  m.image_width = f.image_width;
  m.image_height = f.image_height;
  m.grid_width = f.image_width / factor;
  m.grid_height = f.image_height / factor;
  m.dim = f.dim;
  m.grid.assign(std::size_t(m.cells()) * m.dim, 0.0f);
  for (int v = 0; v < m.grid_height * factor; ++v)
    for (int u = 0; u < m.grid_width * factor; ++u)
      for (int c = 0; c < f.dim; ++c)
        m.grid[(std::size_t(v / factor) * m.grid_width + u / factor) * m.dim + c] +=
            f.cell(v * f.image_width + u)[c] / float(factor * factor);
  return m;
}

// The coarse map's bilinear upsampling, materialised per pixel: an independent path to the same features.
FeatureMap materialise(const FeatureMap& f) {
  FeatureMap m = f;
  m.grid_width = f.image_width;
  m.grid_height = f.image_height;
  m.grid.assign(std::size_t(m.cells()) * m.dim, 0.0f);
  for (int v = 0; v < f.image_height; ++v)
    for (int u = 0; u < f.image_width; ++u) f.pixel(u, v, m.grid.data() + (std::size_t(v) * f.image_width + u) * f.dim);
  return m;
}

struct Sequence {
  static constexpr int frames = 32, moving = 18;
  SyntheticScene scene = test::tabletop(false);
  Descriptor descriptor{8};
  Intrinsics k = Intrinsics::from_fovy(320, 240, 0.8);
  Eigen::Isometry3d cams[2] = {test::front_camera(), test::side_camera()};
  Eigen::Isometry3d start = Eigen::Isometry3d(Eigen::Translation3d(-0.2, 0.0, 0.741));
  std::vector<Eigen::Vector3d> local = {{0, 0, 0.03}, {0.04, 0.03, 0.03}, {0.05, 0.0, 0.0}};

  Sequence() {
    scene.primitives.erase(scene.primitives.begin() + 3);  // no block: the tracked object takes its place
    Primitive obj = test::make(Primitive::Shape::box, kObject, start.translation(), {0.05, 0.04, 0.03}, {220, 200, 40});
    scene.primitives.push_back(obj);
    scene.primitives.push_back(
        test::make(Primitive::Shape::box, test::kArm, {0.2, 0.0, 0.95}, {0.03, 0.03, 0.10}, {90, 90, 90}));
  }
  // Object pose at frame t: moves 10 cm in x, 5 cm in y and turns 40° about z over `moving` frames, then holds.
  Eigen::Isometry3d pose(int t) const {
    const double s = std::min(1.0, double(t) / moving);
    return Eigen::Translation3d(start.translation() + s * Eigen::Vector3d(-0.10, 0.05, 0.0)) *
           Eigen::AngleAxisd(s * 40.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ());
  }
  math::Points3 truth(int t) const {
    math::Points3 p(Eigen::Index(local.size()), 3);
    for (std::size_t i = 0; i < local.size(); ++i) p.row(Eigen::Index(i)) = (pose(t) * local[i]).transpose();
    return p;
  }
  // Frame t of camera c; the arm passes between the front camera and the object in frames 6–18.
  RenderedView render(int t, int c) {
    SyntheticScene s = scene;
    s.primitives[s.primitives.size() - 2].world_from_local = pose(t);
    const double a = std::clamp((t - 6) / 12.0, 0.0, 1.0);
    s.primitives.back().world_from_local = Eigen::Isometry3d(Eigen::Translation3d(0.02, -0.15 + 0.30 * a, 0.90));
    return s.render(c == 0 ? "front" : "side", k, cams[c], t / 30.0);
  }
};

struct Errors {
  std::vector<double> all, settled;  // per keypoint and frame after the first; settled: window frames after motion
  int lost = 0;
  static double mean(const std::vector<double>& e) {
    double s = 0;
    for (double x : e) s += x;
    return e.empty() ? 0 : s / double(e.size());
  }
  static double p95(std::vector<double> e) {
    std::sort(e.begin(), e.end());
    return e.empty() ? 0 : e[std::size_t(std::ceil(0.95 * double(e.size())) - 1)];
  }
};

// One pass over the sequence feeding four trackers the same frames: per-pixel features unfiltered and with the
// default window; 8 × 8-pixel patch-grid features (as a ViT backbone gives them) and their upsampling
// materialised per pixel (an independent path to the same per-pixel cosines).
struct SequenceRun {
  Errors raw, filtered, grid, grid_dense;
};

SequenceRun run_sequence(Sequence& seq) {
  TrackerConfig unfiltered;
  unfiltered.filter_window = 1;
  KeypointTracker trackers[4] = {KeypointTracker(unfiltered), KeypointTracker(TrackerConfig{}),
                                 KeypointTracker(unfiltered), KeypointTracker(unfiltered)};
  SequenceRun run;
  Errors* errors[4] = {&run.raw, &run.filtered, &run.grid, &run.grid_dense};
  for (int t = 0; t < Sequence::frames; ++t) {
    RenderedView views[2] = {seq.render(t, 0), seq.render(t, 1)};
    FeatureMap feats[4][2];
    for (int c = 0; c < 2; ++c) {
      feats[0][c] = seq.descriptor.features(views[c], 0.05, unsigned(t * 2 + c));
      feats[2][c] = coarsen(feats[0][c], 8);
      feats[3][c] = materialise(feats[2][c]);
    }
    const math::Points3 gt = seq.truth(t);
    for (int k = 0; k < 4; ++k) {
      const FeatureMap* f = feats[k == 1 ? 0 : k];
      const std::vector<TrackedView> tv = {{&views[0].frame, &f[0]}, {&views[1].frame, &f[1]}};
      if (t == 0) {
        EXPECT_EQ(trackers[k].initialize(gt, tv), 3);
        continue;
      }
      const TrackResult& r = trackers[k].update(tv);
      for (int i = 0; i < 3; ++i) {
        if (!r.found[std::size_t(i)]) ++errors[k]->lost;
        const double e = (r.positions.row(i) - gt.row(i)).norm();
        errors[k]->all.push_back(e);
        if (t >= Sequence::moving + TrackerConfig{}.filter_window) errors[k]->settled.push_back(e);
      }
    }
  }
  return run;
}

TEST(KeypointTracker, FollowsAMovedAndRotatedObjectThroughPartialOcclusion) {
  Sequence seq;
  const SequenceRun r = run_sequence(seq);
  std::cout << "[tracker] 2 cameras 320x240, object moved 11 cm and turned 40 deg, arm across camera 0:\n"
            << "  per-pixel features, window 1:  mean " << 1e3 * Errors::mean(r.raw.all) << " mm, p95 "
            << 1e3 * Errors::p95(r.raw.all) << " mm\n"
            << "  window 10, settled frames:     mean " << 1e3 * Errors::mean(r.filtered.settled) << " mm, p95 "
            << 1e3 * Errors::p95(r.filtered.settled) << " mm (all frames, lag included: mean "
            << 1e3 * Errors::mean(r.filtered.all) << " mm)\n"
            << "  8x8 patch grid, window 1:      mean " << 1e3 * Errors::mean(r.grid.all) << " mm, p95 "
            << 1e3 * Errors::p95(r.grid.all) << " mm\n";
  EXPECT_EQ(r.raw.lost + r.filtered.lost + r.grid.lost, 0);
  EXPECT_LT(Errors::mean(r.raw.all), 0.006);
  EXPECT_LT(Errors::p95(r.raw.all), 0.012);
  EXPECT_LT(Errors::mean(r.filtered.settled), 0.006);
  // The moving average lags a moving object: filtered error over the motion exceeds the unfiltered one.
  EXPECT_GT(Errors::mean(r.filtered.all), Errors::mean(r.raw.all));
  EXPECT_LT(Errors::mean(r.grid.all), 0.015);
  // Cosines through the grid's Gram equal those of the materialised upsampling.
  ASSERT_EQ(r.grid.all.size(), r.grid_dense.all.size());
  for (std::size_t i = 0; i < r.grid.all.size(); ++i) EXPECT_NEAR(r.grid.all[i], r.grid_dense.all[i], 2e-4) << i;
}

TEST(KeypointTracker, LostKeypointKeepsItsLastPositionAndSaysSo) {
  Sequence seq;
  KeypointTracker tracker;
  RenderedView v0[2] = {seq.render(0, 0), seq.render(0, 1)};
  FeatureMap f0[2] = {seq.descriptor.features(v0[0], 0.0, 1), seq.descriptor.features(v0[1], 0.0, 2)};
  ASSERT_EQ(tracker.initialize(seq.truth(0), {{&v0[0].frame, &f0[0]}, {&v0[1].frame, &f0[1]}}), 3);
  const math::Points3 before = tracker.update({{&v0[0].frame, &f0[0]}, {&v0[1].frame, &f0[1]}}).positions;
  // Both cameras look at the empty sky: no pixel has a return, nothing can match.
  const Eigen::Isometry3d up = look_at({0, 0, 2}, {0, 0, 3}, Eigen::Vector3d::UnitX());
  RenderedView sky = seq.scene.render("sky", seq.k, up);
  FeatureMap fs = seq.descriptor.features(sky, 0.0, 3);
  const TrackResult& r = tracker.update({{&sky.frame, &fs}, {&sky.frame, &fs}});
  for (int i = 0; i < 3; ++i) {
    EXPECT_FALSE(r.found[std::size_t(i)]) << i;
    EXPECT_EQ(r.matches[std::size_t(i)], 0);
    EXPECT_EQ(r.positions.row(i), before.row(i));
  }
}

TEST(KeypointTracker, KeypointWithoutNearbyPixelsHasNoReference) {
  Sequence seq;
  RenderedView v = seq.render(0, 0);
  FeatureMap f = seq.descriptor.features(v, 0.0, 1);
  math::Points3 kps = seq.truth(0);
  kps.row(1) << 5.0, 5.0, 5.0;  // far from every surface
  KeypointTracker tracker;
  EXPECT_EQ(tracker.initialize(kps, {{&v.frame, &f}}), 2);
  EXPECT_FALSE(tracker.update({{&v.frame, &f}}).found[1]);
  EXPECT_EQ(tracker.result().positions.row(1), kps.row(1));
}

TEST(KeypointTracker, MalformedViewsAreRejected) {
  Sequence seq;
  RenderedView v = seq.render(0, 0);
  FeatureMap f = seq.descriptor.features(v, 0.0, 1);
  KeypointTracker tracker;
  EXPECT_THROW(tracker.initialize(seq.truth(0), {}), std::invalid_argument);
  FeatureMap small = f;
  small.image_width = 100;
  EXPECT_THROW(tracker.initialize(seq.truth(0), {{&v.frame, &small}}), std::invalid_argument);
  tracker.initialize(seq.truth(0), {{&v.frame, &f}});
  FeatureMap other = BuiltinFeatures().extract(v.frame);  // 9 channels, references have 32
  EXPECT_THROW(tracker.update({{&v.frame, &other}}), std::invalid_argument);
  TrackerConfig no_top_k;
  no_top_k.top_k = 0;
  EXPECT_THROW(KeypointTracker{no_top_k}, std::invalid_argument);
}

}  // namespace
}  // namespace rekep::perception
