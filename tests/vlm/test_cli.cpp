// `rekep query --image ... --keypoints ...` as a user runs it: the real binary against a loopback server.
#include <gtest/gtest.h>
#include <openssl/evp.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "perception/proposal.hpp"
#include "vlm/cache.hpp"
#include "vlm/client.hpp"
// after Eigen: httplib.h brings <resolv.h>, whose `_res` macro breaks Eigen's headers
#include "fake_server.hpp"
#include "cli.hpp"

namespace rekep::vlm {
namespace {

namespace fs = std::filesystem;
using testing::FakeServer;

const auto read = testing::read_file;

struct Cli : testing::CliTest {
  void SetUp() override {
    CliTest::SetUp();
    cv::Mat rgb(120, 160, CV_8UC3, cv::Scalar(200, 210, 220));
    cv::circle(rgb, {50, 60}, 20, cv::Scalar(250, 250, 250), cv::FILLED);
    image = rgb;
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    cv::imwrite((dir / "frame.png").string(), bgr);
    nlohmann::json kp = {{"init_keypoint_positions", nlohmann::json::array()}, {"pixels", nlohmann::json::array()}};
    for (int i = 0; i < 7; ++i) {
      kp["init_keypoint_positions"].push_back({-0.3 + 0.01 * i, 0.1 * i, 0.7});
      kp["pixels"].push_back({15 + 20 * i, 40 + 5 * i});
      perception::Keypoint k;
      k.position = Eigen::Vector3d(-0.3 + 0.01 * i, 0.1 * i, 0.7);
      k.pixel = Eigen::Vector2i(15 + 20 * i, 40 + 5 * i);
      marks.push_back(k);
    }
    write_text(dir / "kp.json", kp.dump());
  }
  std::string query_args() const {
    return "query --image " + (dir / "frame.png").string() + " --keypoints " + (dir / "kp.json").string() +
           " --instruction 'put the pen in the holder' --quiet --out " + (dir / "q").string();
  }

  cv::Mat image;
  std::vector<perception::Keypoint> marks;
};

std::string pen_answer() { return read(fs::path(REKEP_TEST_DATA) / "vlm" / "pen_answer.md"); }

TEST_F(Cli, QueryFromAnImageDrawsTheMarksAndWritesTheFolder) {
  FakeServer server([](int, const httplib::Request&, httplib::Response& res) {
    testing::stream_events(res, testing::completion_events(pen_answer(), 30));
  });
  ::setenv("OPENAI_API_KEY", "sk-cli", 1);
  ::setenv("OPENAI_BASE_URL", server.base_url().c_str(), 1);
  ASSERT_EQ(rekep(query_args()), 0) << read(dir / "stderr");
  EXPECT_NE(read(dir / "stdout").find("def stage3_subgoal_constraint2"), std::string::npos);
  ASSERT_EQ(server.seen().size(), 1u);
  // The image sent is the frame with perception's numbered marks, byte for byte as we would encode it.
  const std::string url = server.seen()[0].body["messages"][0]["content"][1]["image_url"]["url"];
  const std::vector<std::uint8_t> expected = encode_png(perception::draw_keypoint_overlay(image, marks));
  EXPECT_EQ(url, "data:image/png;base64," + base64_encode(expected));
  const nlohmann::json meta = nlohmann::json::parse(read(dir / "q" / "metadata.json"));
  EXPECT_EQ(meta["num_keypoints"], 7);
  EXPECT_EQ(meta["init_keypoint_positions"][6][1].get<double>(), 0.1 * 6);
  EXPECT_TRUE(fs::exists(dir / "q" / "stage2_path_constraints.txt"));
}

TEST_F(Cli, QueryFromTheTaskRendersProposesAndQueries) {
  // Valid for any number of proposed keypoints: it uses keypoint 0 only.
  const std::string answer =
      "```python\nnum_stages = 1\n\ndef stage1_subgoal_constraint1(end_effector, keypoints):\n"
      "    return np.linalg.norm(end_effector - keypoints[0])\n\ngrasp_keypoints = [0]\nrelease_keypoints = "
      "[-1]\n```\n";
  FakeServer server([&](int, const httplib::Request&, httplib::Response& res) {
    res.set_content(testing::completion_json(answer), "application/json");
  });
  ::setenv("OPENAI_API_KEY", "sk-cli", 1);
  ::setenv("OPENAI_BASE_URL", server.base_url().c_str(), 1);
  ASSERT_EQ(rekep("query --task pen --quiet --out " + (dir / "q").string()), 0) << read(dir / "stderr");
  ASSERT_EQ(server.seen().size(), 1u);
  const std::string prompt = server.seen()[0].body["messages"][0]["content"][0]["text"];
  EXPECT_NE(prompt.find("(single-arm) reorient the white pen"), std::string::npos);
  // The rendered VLM camera with the marks: what was sent is what was saved, and it is an image.
  const std::string url = server.seen()[0].body["messages"][0]["content"][1]["image_url"]["url"];
  const std::string png = read(dir / "q" / "query_img.png");
  EXPECT_EQ(url, "data:image/png;base64," + base64_encode(std::vector<std::uint8_t>(png.begin(), png.end())));
  const cv::Mat sent = cv::imread((dir / "q" / "query_img.png").string(), cv::IMREAD_COLOR);
  EXPECT_GT(sent.cols, 100);
  const nlohmann::json meta = nlohmann::json::parse(read(dir / "q" / "metadata.json"));
  EXPECT_GE(meta["num_keypoints"].get<int>(), 2);  // pen and holder each give at least one
  EXPECT_EQ(meta["init_keypoint_positions"].size(), meta["num_keypoints"].get<std::size_t>());
}

TEST_F(Cli, InvalidAfterRepairsFails) {
  FakeServer server([](int, const httplib::Request&, httplib::Response& res) {
    res.set_content(testing::completion_json("num_stages = 1\n"), "application/json");
  });
  ::setenv("OPENAI_API_KEY", "sk-cli", 1);
  ::setenv("OPENAI_BASE_URL", server.base_url().c_str(), 1);
  EXPECT_EQ(rekep(query_args()), 1);
  EXPECT_NE(read(dir / "stderr").find("still invalid after 2 repair round(s)"), std::string::npos)
      << read(dir / "stderr");
  EXPECT_EQ(server.seen().size(), 3u);  // the query and the default 2 repairs
}

TEST_F(Cli, CheckPrintsTheProgramEvaluatesItAndNamesErrors) {
  // `rekep check` (no server involved): a valid answer, its values on given inputs, a bad answer.
  const fs::path answer = fs::path(REKEP_TEST_DATA) / "vlm" / "pen_answer.md";
  ASSERT_EQ(rekep("check " + answer.string()), 0) << read(dir / "stderr");
  EXPECT_NE(read(dir / "stdout").find("3 stages, single-arm"), std::string::npos) << read(dir / "stdout");
  const Eigen::Vector3d ee(0.1, -0.2, 0.5), kp1(0.0, 0.0, 0.1);
  nlohmann::json in =
      nlohmann::json::array({{{"end_effector", {ee.x(), ee.y(), ee.z()}}, {"keypoints", nlohmann::json::array()}}});
  for (int i = 0; i < 7; ++i)
    in[0]["keypoints"].push_back(i == 1 ? std::vector<double>{kp1.x(), kp1.y(), kp1.z()}
                                        : std::vector<double>{0.05 * i, 0.0, 0.7});
  write_text(dir / "in.json", in.dump());
  for (const std::string grasped : {"none", "all"}) {
    ASSERT_EQ(rekep("check " + answer.string() + " --inputs " + (dir / "in.json").string() + " --grasped " + grasped),
              0)
        << read(dir / "stderr");
    const nlohmann::json out = nlohmann::json::parse(read(dir / "stdout"));
    // stage 1: the gripper at keypoint 1, |ee − kp1|; stage 2's path constraint: 1 unless the pen is grasped.
    EXPECT_NEAR(out[0]["stage1_subgoal_constraint1"].get<double>(), (ee - kp1).norm(), 1e-12);
    EXPECT_EQ(out[0]["stage2_path_constraint1"].get<double>(), grasped == "all" ? 0.0 : 1.0);
  }
  const fs::path bad = fs::path(REKEP_TEST_DATA) / "lang" / "corpus" / "bad" / "absurd_exponent.py";
  EXPECT_EQ(rekep("check " + bad.string()), 1);
  EXPECT_NE(read(dir / "stderr").find("absurd_exponent.py:5:13: error: in stage1_subgoal_constraint1"),
            std::string::npos)
      << read(dir / "stderr");
}

TEST_F(Cli, NoKeyIsAClearError) {
  ::unsetenv("OPENAI_API_KEY");
  EXPECT_EQ(rekep(query_args()), 1);
  EXPECT_NE(read(dir / "stderr").find("OPENAI_API_KEY is unset"), std::string::npos) << read(dir / "stderr");
}

TEST_F(Cli, BadKeypointFileNamesIt) {
  ::setenv("OPENAI_API_KEY", "sk-cli", 1);
  write_text(dir / "kp.json", "[[0, 0, 0], [1, 2]]");
  EXPECT_EQ(rekep(query_args()), 1);
  EXPECT_NE(read(dir / "stderr").find("kp.json: keypoint 1: expected [x, y, z]"), std::string::npos)
      << read(dir / "stderr");
}

}  // namespace
}  // namespace rekep::vlm
