// Feature backends: bilinear upsampling against OpenCV's resize, the built-in backend's channels against the
// scene geometry, the DINOv2 ONNX backend against a numpy forward pass of a tiny ViT-shaped model.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgproc.hpp>
#include <random>

#include "perception/dinov2.hpp"
#include "perception/features.hpp"
#include "scenes.hpp"

namespace rekep::perception {
namespace {

const std::string kData = std::string(REKEP_TEST_DATA) + "/perception/";

FeatureMap random_grid(int gw, int gh, int iw, int ih, int dim, unsigned seed) {
  FeatureMap m;
  m.grid_width = gw;
  m.grid_height = gh;
  m.image_width = iw;
  m.image_height = ih;
  m.dim = dim;
  std::mt19937 rng(seed);
  std::normal_distribution<float> n;
  m.grid.resize(std::size_t(gw) * gh * dim);
  for (float& x : m.grid) x = n(rng);
  return m;
}

TEST(FeatureMap, UpsamplingMatchesOpenCvBilinearResize) {
  // cv::resize INTER_LINEAR on float maps samples at src = (dst + 0.5)·in/out − 0.5 clamped, as torch's
  // interpolate(bilinear, align_corners=False): an independent implementation of the same upsampling.
  const FeatureMap m = random_grid(5, 4, 67, 45, 3, 1);
  std::vector<float> f(3);
  for (int c = 0; c < 3; ++c) {
    cv::Mat plane(4, 5, CV_32F);
    for (int g = 0; g < 20; ++g) plane.at<float>(g / 5, g % 5) = m.grid[std::size_t(g) * 3 + c];
    cv::Mat up;
    cv::resize(plane, up, cv::Size(67, 45), 0, 0, cv::INTER_LINEAR);
    for (int v = 0; v < 45; ++v)
      for (int u = 0; u < 67; ++u) {
        m.pixel(u, v, f.data());
        ASSERT_NEAR(f[std::size_t(c)], up.at<float>(v, u), 2e-4) << "pixel " << u << "," << v << " channel " << c;
      }
  }
}

TEST(FeatureMap, PerPixelGridIsTheIdentity) {
  const FeatureMap m = random_grid(7, 5, 7, 5, 2, 2);
  EXPECT_TRUE(m.per_pixel());
  std::vector<float> f(2);
  for (int v = 0; v < 5; ++v)
    for (int u = 0; u < 7; ++u) {
      m.pixel(u, v, f.data());
      EXPECT_EQ(f[0], m.grid[(std::size_t(v) * 7 + u) * 2]);
    }
}

TEST(BuiltinFeatures, ChannelsAreColourNormalAndPosition) {
  const SyntheticScene scene = test::tabletop(false);
  const Intrinsics k = Intrinsics::from_fovy(160, 120, 1.0);
  const RenderedView view = scene.render("front", k, test::front_camera());
  FeatureConfig cfg;
  cfg.colour_weight = 2.0;
  cfg.normal_weight = 0.5;
  cfg.position_scale = 0.1;
  const FeatureMap f = BuiltinFeatures(cfg).extract(view.frame);
  ASSERT_EQ(f.dim, 9);
  int checked = 0;
  for (int v = 1; v < 119; ++v)
    for (int u = 1; u < 159; ++u) {
      if (view.frame.segmentation.at<int>(v, u) != test::kTable) continue;
      // interior of the table top: all 8 neighbours on the table
      bool interior = true;
      for (int dv = -2; dv <= 2; ++dv)
        for (int du = -2; du <= 2; ++du) {
          const int uu = std::clamp(u + du, 0, 159), vv = std::clamp(v + dv, 0, 119);
          interior = interior && view.frame.segmentation.at<int>(vv, uu) == test::kTable;
        }
      if (!interior) continue;
      std::vector<float> x(9);
      f.pixel(u, v, x.data());
      const cv::Vec3b rgb = view.frame.rgb.at<cv::Vec3b>(v, u);
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(x[std::size_t(c)], 2.0 * rgb[c] / 255.0, 1e-5);
      ASSERT_NEAR(x[3], 0.0, 1e-3);
      ASSERT_NEAR(x[4], 0.0, 1e-3);
      ASSERT_NEAR(x[5], 0.5, 1e-3);  // table top normal +z, weight 0.5
      const Eigen::Vector3d p = view.frame.back_project(u, v, view.frame.depth_at(u, v));
      ASSERT_NEAR(p.z(), 0.70, 1e-5);
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(x[std::size_t(6 + c)], p[c] / 0.1, 1e-4);
      ++checked;
    }
  EXPECT_GT(checked, 1000);
}

TEST(BuiltinFeatures, RejectsMalformedFrames) {
  CameraFrame f;
  f.camera = "broken";
  f.intrinsics = Intrinsics::from_fovy(8, 6, 1.0);
  f.rgb = cv::Mat(6, 8, CV_8UC3);
  f.depth = cv::Mat(5, 8, CV_32FC1);
  try {
    BuiltinFeatures().extract(f);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'broken'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("depth"), std::string::npos) << e.what();
  }
}

TEST(FeatureSpec, ParsesBackends) {
  EXPECT_EQ(parse_feature_spec("builtin").backend, FeatureBackend::builtin);
  const FeatureConfig d = parse_feature_spec("dinov2:/models/vits14.onnx");
  EXPECT_EQ(d.backend, FeatureBackend::dinov2);
  EXPECT_EQ(d.model, "/models/vits14.onnx");
  EXPECT_THROW(parse_feature_spec("dino"), std::invalid_argument);
  EXPECT_THROW(parse_feature_spec("dinov2:"), std::invalid_argument);
}

// The test image of make_tiny_vit.py.
CameraFrame tiny_vit_image(int w, int h) {
  CameraFrame f;
  f.camera = "tiny";
  f.intrinsics = Intrinsics::from_fovy(w, h, 1.0);
  f.rgb = cv::Mat(h, w, CV_8UC3);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u)
      for (int c = 0; c < 3; ++c) f.rgb.at<cv::Vec3b>(v, u)[c] = uchar((u * 37 + v * 11 + c * 85 + (u * v) % 7) % 256);
  f.depth = cv::Mat(h, w, CV_32FC1, cv::Scalar(1.0f));
  return f;
}

TEST(Dinov2Features, MatchesNumpyForwardPassOfTinyVit) {
  FeatureConfig cfg = parse_feature_spec("dinov2:" + kData + "tiny_vit.onnx");
  const auto extractor = make_feature_extractor(cfg);
  EXPECT_EQ(extractor->name(), "dinov2");
  const FeatureMap m = extractor->extract(tiny_vit_image(42, 28));
  std::ifstream in(kData + "tiny_vit_expected.txt");
  ASSERT_TRUE(in) << "missing fixture";
  std::string comment;
  std::getline(in, comment);
  int ph, pw, d;
  in >> ph >> pw >> d;
  ASSERT_EQ(m.grid_height, ph);
  ASSERT_EQ(m.grid_width, pw);
  ASSERT_EQ(m.dim, d);
  EXPECT_EQ(m.image_width, 42);
  EXPECT_EQ(m.image_height, 28);
  for (std::size_t i = 0; i < std::size_t(ph * pw * d); ++i) {
    double expected;
    in >> expected;
    ASSERT_NEAR(m.grid[i], expected, 1e-4) << "token value " << i;
  }
}

TEST(Dinov2Features, PlainPyTorchLayoutIsAClearErrorPointingAtTheFix) {
  // tiny_vit_raw.onnx keeps LayerNorm constants of shape (D,), as torch.onnx exports them.
  const Dinov2Features f(parse_feature_spec("dinov2:" + kData + "tiny_vit_raw.onnx"));
  try {
    f.extract(tiny_vit_image(42, 28));
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("tools/dinov2_onnx_for_opencv.py"), std::string::npos) << e.what();
  }
}

TEST(Dinov2Features, MissingModelNamesPathAndShapes) {
  FeatureConfig cfg = parse_feature_spec("dinov2:/nonexistent/dinov2_vits14.onnx");
  try {
    Dinov2Features f(cfg);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("/nonexistent/dinov2_vits14.onnx"), std::string::npos) << what;
    EXPECT_NE(what.find("1x3xHxW"), std::string::npos) << what;
  }
}

TEST(Dinov2Features, NonOnnxFileIsAClearError) {
  FeatureConfig cfg = parse_feature_spec("dinov2:" + kData + "make_tiny_vit.py");
  try {
    Dinov2Features f(cfg);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("make_tiny_vit.py"), std::string::npos) << e.what();
  }
}

TEST(Dinov2Features, WrongInputSizeIsAClearError) {
  // The tiny model is exported for 28 × 42 input; a 56 × 84 image gives 4 × 6 patches it cannot reshape.
  const Dinov2Features f(parse_feature_spec("dinov2:" + kData + "tiny_vit.onnx"));
  try {
    f.extract(tiny_vit_image(84, 56));
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("tiny_vit.onnx"), std::string::npos) << what;
    EXPECT_NE(what.find("1x3x56x84"), std::string::npos) << what;
  }
  // Told the export size, it resizes any image to it and upsamples back.
  FeatureConfig cfg = parse_feature_spec("dinov2:" + kData + "tiny_vit.onnx");
  cfg.input_width = 42;
  cfg.input_height = 28;
  const FeatureMap m = Dinov2Features(cfg).extract(tiny_vit_image(84, 56));
  EXPECT_EQ(m.grid_width, 3);
  EXPECT_EQ(m.image_width, 84);
}

}  // namespace
}  // namespace rekep::perception
