// Keypoint proposal: PCA through the grid against a dense eigen-decomposition, the clustering helpers on
// point sets with known answers, and the whole proposal on a synthetic table-top scene with known objects.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

#include "perception/clustering.hpp"
#include "perception/proposal.hpp"
#include "scenes.hpp"

namespace rekep::perception {
namespace {

// A coarse random grid with a clear spectrum: three strong directions plus small noise.
FeatureMap spectral_grid(int gw, int gh, int iw, int ih, int dim) {
  FeatureMap m;
  m.grid_width = gw;
  m.grid_height = gh;
  m.image_width = iw;
  m.image_height = ih;
  m.dim = dim;
  std::mt19937 rng(3);
  std::normal_distribution<float> n;
  Eigen::MatrixXf basis = Eigen::MatrixXf::NullaryExpr(3, dim, [&] { return n(rng); });
  m.grid.resize(std::size_t(gw) * gh * dim);
  for (int c = 0; c < gw * gh; ++c) {
    const Eigen::RowVectorXf f =
        4.0f * n(rng) * basis.row(0) + 2.0f * n(rng) * basis.row(1) + 1.0f * n(rng) * basis.row(2) +
        0.05f * Eigen::RowVectorXf::NullaryExpr(dim, [&] { return n(rng); }) + 0.5f * basis.row(0);
    std::copy(f.data(), f.data() + dim, m.grid.data() + std::size_t(c) * dim);
  }
  return m;
}

// dim 40 > 32: subspace iteration through the grid; dim 200 > 63 cells: exact in cell space.
void expect_pca_matches_dense(bool center, int dim) {
  const FeatureMap m = spectral_grid(9, 7, 120, 90, dim);
  std::vector<int> pixels;
  for (int v = 10; v < 80; ++v)
    for (int u = 5 + v % 3; u < 100; u += 2) pixels.push_back(v * 120 + u);
  // Dense reference: materialise every pixel's feature and take the top eigenvectors of XᵀX.
  Eigen::MatrixXd X(Eigen::Index(pixels.size()), m.dim);
  std::vector<float> f(std::size_t(m.dim));
  for (std::size_t p = 0; p < pixels.size(); ++p) {
    m.pixel(pixels[p] % 120, pixels[p] / 120, f.data());
    for (int c = 0; c < m.dim; ++c) X(Eigen::Index(p), c) = f[std::size_t(c)];
  }
  if (center) X.rowwise() -= X.colwise().mean();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(X.transpose() * X);
  const Eigen::MatrixXd ref = X * es.eigenvectors().rightCols(3).rowwise().reverse();
  const RowsD got = pca_project(m, pixels, 3, center, 11);
  ASSERT_EQ(got.rows(), X.rows());
  for (int c = 0; c < 3; ++c) {
    const double sign = got.col(c).dot(ref.col(c)) >= 0 ? 1.0 : -1.0;
    const double err = (sign * got.col(c) - ref.col(c)).cwiseAbs().maxCoeff();
    EXPECT_LT(err, 1e-5 * ref.col(c).cwiseAbs().maxCoeff()) << "component " << c << " centred " << center;
  }
}

TEST(Pca, ProjectionThroughTheGridEqualsDenseEigenDecomposition) { expect_pca_matches_dense(false, 40); }
TEST(Pca, CentredProjectionEqualsDenseEigenDecomposition) { expect_pca_matches_dense(true, 40); }
TEST(Pca, CellSpaceProjectionEqualsDenseEigenDecomposition) {
  expect_pca_matches_dense(false, 200);
  expect_pca_matches_dense(true, 200);
}

TEST(CosineKmeans, RecoversDirectionalClusters) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 0.05);
  const Eigen::Vector3d dirs[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0.6, -0.8}};
  RowsD pts(300, 3);
  std::vector<int> truth(300);
  for (int i = 0; i < 300; ++i) {
    truth[std::size_t(i)] = i % 3;
    const double scale = 0.5 + (i % 7);  // cosine ignores length
    pts.row(i) = (scale * (dirs[i % 3] + Eigen::Vector3d(n(rng), n(rng), n(rng)))).transpose();
  }
  RowsD centres;
  const std::vector<int> label = cosine_kmeans(pts, 3, 100, 1, centres);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(centres.row(c).norm(), 1.0, 1e-12);
  // Same partition up to renaming.
  for (int i = 0; i < 300; ++i)
    for (int j = 0; j < 300; j += 17)
      ASSERT_EQ(label[std::size_t(i)] == label[std::size_t(j)], truth[std::size_t(i)] == truth[std::size_t(j)]);
}

TEST(MeanShift, MergesPointsWithinTheBandwidth) {
  // Two tight groups 20 cm apart and an isolated point: three modes at the group means, biggest first.
  std::vector<Eigen::Vector3d> pts = {{0, 0, 0}, {0.01, 0, 0}, {0, 0.02, 0}, {0.2, 0, 0}, {0.21, 0.01, 0}, {0, 0, 0.5}};
  const std::vector<Eigen::Vector3d> modes = mean_shift(pts, 0.06);
  ASSERT_EQ(modes.size(), 3u);
  EXPECT_LT((modes[0] - Eigen::Vector3d(0.01 / 3, 0.02 / 3, 0)).norm(), 1e-9);
  EXPECT_LT((modes[1] - Eigen::Vector3d(0.205, 0.005, 0)).norm(), 1e-9);
  EXPECT_LT((modes[2] - Eigen::Vector3d(0, 0, 0.5)).norm(), 1e-9);
  EXPECT_TRUE(mean_shift({}, 0.06).empty());
  EXPECT_THROW(mean_shift(pts, 0.0), std::invalid_argument);
}

TEST(Masks, OnePerIdSkippingBackgroundAndExcluded) {
  cv::Mat seg(4, 5, CV_32SC1, cv::Scalar(-1));
  seg.at<int>(0, 0) = 3;
  seg.at<int>(1, 1) = 7;
  seg.at<int>(2, 2) = 7;
  seg.at<int>(3, 3) = 9;
  const std::vector<Mask> masks = masks_from_segmentation(seg, {9});
  ASSERT_EQ(masks.size(), 2u);
  EXPECT_EQ(masks[0].id, 3);
  EXPECT_EQ(masks[1].id, 7);
  EXPECT_EQ(cv::countNonZero(masks[1].pixels), 2);
}

struct ProposalFixture : ::testing::Test {
  SyntheticScene scene = test::tabletop(false);
  Intrinsics k = Intrinsics::from_fovy(640, 480, 0.9);
  RenderedView view = scene.render("vlm", k, test::front_camera());
  Eigen::AlignedBox3d workspace{Eigen::Vector3d(-0.45, -0.75, 0.698), Eigen::Vector3d(0.10, 0.60, 1.2)};
  FeatureMap features = BuiltinFeatures().extract(view.frame);
};

TEST_F(ProposalFixture, MarksEveryObjectOnItsSurfaceInsideTheWorkspace) {
  const std::vector<Mask> masks = masks_from_segmentation(view.frame.segmentation);
  const Proposal p = KeypointProposer().propose(view.frame, features, masks, workspace);
  ASSERT_FALSE(p.keypoints.empty());
  std::map<int, int> per_object;
  for (std::size_t i = 0; i < p.keypoints.size(); ++i) {
    const Keypoint& kp = p.keypoints[i];
    ++per_object[kp.group];
    // On the surface of the object of its group (the scene's exact SDF ≈ 0), at its pixel, in the workspace.
    double d = -1e3;
    for (const Primitive& s : scene.primitives)
      if (s.object == kp.group) d = std::max(d, s.signed_distance(kp.position));
    EXPECT_NEAR(d, 0.0, 2e-3) << "keypoint " << i;
    EXPECT_EQ(view.frame.segmentation.at<int>(kp.pixel.y(), kp.pixel.x()), kp.group);
    EXPECT_TRUE(workspace.contains(kp.position));
    if (i > 0) {
      EXPECT_LE(p.keypoints[i - 1].pixel.x(), kp.pixel.x()) << "order left to right";
    }
  }
  for (int object : {test::kPen, test::kHolder, test::kBlock}) EXPECT_GE(per_object[object], 1) << object;
  // The pen (16 cm long) carries marks near both ends.
  const Eigen::Vector3d ends[2] = {{-0.3, -0.23, 0.712}, {-0.3, -0.07, 0.712}};
  for (const Eigen::Vector3d& end : ends) {
    double nearest = 1e9;
    for (const Keypoint& kp : p.keypoints)
      if (kp.group == test::kPen) nearest = std::min(nearest, (kp.position - end).norm());
    EXPECT_LT(nearest, 0.045) << "pen end " << end.transpose();
  }
  EXPECT_GE(p.candidates, int(p.keypoints.size()));
  // Merged: no two keypoints of one mask closer than half the bandwidth.
  for (std::size_t i = 0; i < p.keypoints.size(); ++i)
    for (std::size_t j = i + 1; j < p.keypoints.size(); ++j)
      EXPECT_GT((p.keypoints[i].position - p.keypoints[j].position).norm(), 0.03);
}

TEST_F(ProposalFixture, IsDeterministicAndHonoursVariants) {
  const std::vector<Mask> masks = masks_from_segmentation(view.frame.segmentation);
  const Proposal a = KeypointProposer().propose(view.frame, features, masks, workspace);
  const Proposal b = KeypointProposer().propose(view.frame, features, masks, workspace);
  ASSERT_EQ(a.keypoints.size(), b.keypoints.size());
  for (std::size_t i = 0; i < a.keypoints.size(); ++i) EXPECT_EQ(a.keypoints[i].pixel, b.keypoints[i].pixel);
  ProposerConfig paper;
  paper.metric = ClusterMetric::cosine_pca;
  paper.min_dist_bt_keypoints = 0.08;
  paper.pca_center = true;
  paper.mask_center_in_bounds = true;
  const Proposal c = KeypointProposer(paper).propose(view.frame, features, masks, workspace);
  EXPECT_FALSE(c.keypoints.empty());
  for (const Keypoint& kp : c.keypoints) {
    EXPECT_EQ(view.frame.segmentation.at<int>(kp.pixel.y(), kp.pixel.x()), kp.group);
    EXPECT_TRUE(workspace.contains(kp.position));
  }
  // Masks whose 3-D centre leaves the workspace are dropped whole under the paper's filter.
  Eigen::AlignedBox3d small = workspace;
  small.max().x() = -0.2;  // the block (x ≈ −0.12) lies outside
  for (const Keypoint& kp : KeypointProposer(paper).propose(view.frame, features, masks, small).keypoints)
    EXPECT_NE(kp.group, test::kBlock);
}

TEST_F(ProposalFixture, SkipsLargeMasksAndKeepsTheTableOutWhenTooBig) {
  ProposerConfig cfg;
  cfg.max_mask_ratio = 0.05;  // the table covers far more of the image
  const std::vector<Mask> masks = masks_from_segmentation(view.frame.segmentation);
  const Proposal p = KeypointProposer(cfg).propose(view.frame, features, masks, workspace);
  for (const Keypoint& kp : p.keypoints) EXPECT_NE(kp.group, test::kTable);
}

TEST_F(ProposalFixture, OverlayDrawsNumberedBoxesAtTheKeypoints) {
  std::vector<Keypoint> kps = {{Eigen::Vector3d::Zero(), {100, 200}, 0}};
  for (int i = 1; i <= 10; ++i) kps.push_back({Eigen::Vector3d::Zero(), {60 + 50 * i, 60}, 0});
  const cv::Mat img = draw_keypoint_overlay(view.frame.rgb, kps);
  ASSERT_EQ(img.size(), view.frame.rgb.size());
  EXPECT_EQ(img.at<cv::Vec3b>(200 - 13, 100 - 13), cv::Vec3b(255, 255, 255));                // inside the 30 × 30 box
  EXPECT_EQ(img.at<cv::Vec3b>(200 - 15, 100), cv::Vec3b(0, 0, 0));                           // its top border
  EXPECT_EQ(img.at<cv::Vec3b>(200, 100 + 40), view.frame.rgb.at<cv::Vec3b>(200, 100 + 40));  // untouched
  // Keypoint 10 has two digits: a 40-px box; the index is drawn in red.
  EXPECT_EQ(img.at<cv::Vec3b>(60 - 13, 560 + 18), cv::Vec3b(255, 255, 255));
  int red = 0;
  for (int v = 185; v < 215; ++v)
    for (int u = 85; u < 115; ++u)
      if (img.at<cv::Vec3b>(v, u) == cv::Vec3b(255, 0, 0)) ++red;
  EXPECT_GT(red, 20);
}

TEST_F(ProposalFixture, MalformedInputsNameTheProblem) {
  const std::vector<Mask> masks = masks_from_segmentation(view.frame.segmentation);
  FeatureMap wrong = features;
  wrong.image_width = 10;
  EXPECT_THROW(KeypointProposer().propose(view.frame, wrong, masks, workspace), std::invalid_argument);
  std::vector<Mask> bad = {{5, cv::Mat(3, 3, CV_8UC1, cv::Scalar(1))}};
  try {
    KeypointProposer().propose(view.frame, features, bad, workspace);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mask 0 (id 5)"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rekep::perception
