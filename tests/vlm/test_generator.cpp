// Constraint generation end to end against a loopback chat-completions server: prompt, image, validation by the
// real language checks, repair rounds and the cache folder in the reference's layout.
#include <gtest/gtest.h>
#include <openssl/evp.h>

#include <cstdlib>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>
#include <sstream>

#include "lang/program.hpp"
#include "vlm/cache.hpp"
#include "vlm/generator.hpp"
#include "vlm/prompt.hpp"
#include "vlm/validate.hpp"
// after Eigen: httplib.h brings <resolv.h>, whose `_res` macro breaks Eigen's headers
#include "fake_server.hpp"

namespace rekep::vlm {
namespace {

namespace fs = std::filesystem;
using testing::decode_base64;
using testing::FakeServer;

const char* const kInstruction = "reorient the white pen and drop it upright into the black pen holder";

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string pen_answer() { return read(fs::path(REKEP_TEST_DATA) / "vlm" / "pen_answer.md"); }

// The pen answer with keypoint 0 of stage 2's sub-goal replaced by keypoint 12 (only 7 are proposed).
std::string bad_pen_answer() {
  std::string a = pen_answer();
  const std::string from = "    axis = keypoints[1] - keypoints[0]\n    return np.linalg.norm(np.cross(axis";
  const auto at = a.find(from);
  EXPECT_NE(at, std::string::npos);
  a.replace(at, from.size(), "    axis = keypoints[1] - keypoints[12]\n    return np.linalg.norm(np.cross(axis");
  return a;
}

Query pen_query(int arms = 1) {
  Query q;
  q.instruction = kInstruction;
  q.overlay = cv::Mat(48, 64, CV_8UC3, cv::Scalar(250, 240, 230));
  cv::rectangle(q.overlay, {5, 5}, {20, 20}, cv::Scalar(255, 0, 0), cv::FILLED);  // red in RGB
  cv::putText(q.overlay, "3", {30, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(0, 0, 255), 2);
  q.keypoints.resize(7, 3);
  for (int i = 0; i < 7; ++i) q.keypoints.row(i) << -0.3 + 0.01 * i, -0.2 + 0.05 * i, 0.7 + 1e-3 * i / 3.0;
  q.num_arms = arms;
  return q;
}

struct Generator : ::testing::Test {
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() /
          ("rekep_vlm_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
           std::to_string(::getpid()));
    fs::remove_all(dir);
  }
  void TearDown() override { fs::remove_all(dir); }

  ConstraintGenerator generator(const FakeServer& s, GeneratorConfig cfg = {}, int arms = 1) {
    ClientOptions o;
    o.base_url = s.base_url();
    o.api_key = "sk-test";
    o.model = cfg.model;
    o.deadline = 10;
    o.wait = [](double) {};
    return ConstraintGenerator(cfg, ChatClient(o), lang_validator(7, arms));
  }
};

std::string text_of(const nlohmann::json& message) {
  const auto& c = message["content"];
  return c.is_string() ? c.get<std::string>() : c[0]["text"].get<std::string>();
}

TEST_F(Generator, GoodAnswerWritesTheReferenceFolder) {
  FakeServer server([](int, const httplib::Request&, httplib::Response& res) {
    testing::stream_events(res, testing::completion_events(pen_answer(), 40));
  });
  const Query q = pen_query();
  const Generation g = generator(server).generate(q, dir);
  ASSERT_TRUE(g.valid) << (g.rounds.empty() || g.rounds[0].errors.empty() ? "" : g.rounds[0].errors[0]);
  EXPECT_EQ(g.answer, pen_answer());
  ASSERT_EQ(g.rounds.size(), 1u);
  ASSERT_EQ(server.seen().size(), 1u);

  // What the server got: the prompt with the prefixed instruction, and the image we saved, byte for byte.
  const nlohmann::json body = server.seen()[0].body;
  EXPECT_EQ(body["model"], "gpt-4o");
  const std::string prompt = text_of(body["messages"][0]);
  EXPECT_EQ(prompt, read(dir / "prompt.txt"));
  EXPECT_NE(prompt.find(std::string("\"(single-arm) ") + kInstruction + "\""), std::string::npos);
  EXPECT_NE(prompt.find("grasp_keypoints"), std::string::npos);  // the reference style by default
  const std::string url = body["messages"][0]["content"][1]["image_url"]["url"];
  const std::string png = read(dir / "query_img.png");
  EXPECT_EQ(decode_base64(url.substr(std::string("data:image/png;base64,").size())),
            std::vector<std::uint8_t>(png.begin(), png.end()));
  cv::Mat back = cv::imread((dir / "query_img.png").string(), cv::IMREAD_COLOR);  // BGR
  cv::cvtColor(back, back, cv::COLOR_BGR2RGB);
  EXPECT_EQ(cv::norm(back, q.overlay, cv::NORM_INF), 0.0);  // RGB written as RGB, losslessly

  EXPECT_EQ(read(dir / "output_raw.txt"), pen_answer());
  EXPECT_EQ(read(dir / "round0_output_raw.txt"), pen_answer());
  const nlohmann::json meta = nlohmann::json::parse(read(dir / "metadata.json"));
  EXPECT_EQ(meta["num_keypoints"], 7);
  EXPECT_EQ(meta["num_stages"], 3);
  EXPECT_EQ(meta["grasp_keypoints"], nlohmann::json({1, -1, -1}));
  EXPECT_EQ(meta["release_keypoints"], nlohmann::json({-1, -1, 1}));
  ASSERT_EQ(meta["init_keypoint_positions"].size(), 7u);
  for (int i = 0; i < 7; ++i)
    for (int d = 0; d < 3; ++d) EXPECT_EQ(meta["init_keypoint_positions"][i][d].get<double>(), q.keypoints(i, d));

  // The reference's grouping, exactly: each function's lines, a blank line after each.
  EXPECT_EQ(read(dir / "stage1_subgoal_constraints.txt"),
            "def stage1_subgoal_constraint1(end_effector, keypoints):\n"
            "    \"\"\"The gripper is at the pen's grasp point, keypoint 1.\"\"\"\n"
            "    return np.linalg.norm(end_effector - keypoints[1])\n\n");
  EXPECT_EQ(read(dir / "stage2_path_constraints.txt"),
            "def stage2_path_constraint1(end_effector, keypoints):\n"
            "    \"\"\"The pen stays in the gripper.\"\"\"\n"
            "    return get_grasping_cost_by_keypoint_idx(1)\n\n");
  const std::string s3 = read(dir / "stage3_subgoal_constraints.txt");
  EXPECT_NE(s3.find("def stage3_subgoal_constraint1"), std::string::npos);
  EXPECT_NE(s3.find("\n\ndef stage3_subgoal_constraint2"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "stage1_path_constraints.txt"));

  // The folder loads back through the language as the same program.
  const lang::Program from_answer = lang::parse_answer(pen_answer(), 7);
  const lang::Program from_folder = lang::load_folder(dir.string(), 7);
  EXPECT_EQ(from_folder.num_stages, 3);
  ASSERT_EQ(from_folder.all().size(), from_answer.all().size());
  for (std::size_t i = 0; i < from_answer.all().size(); ++i)
    EXPECT_EQ(from_folder.all()[i]->name, from_answer.all()[i]->name);
  EXPECT_EQ(from_folder.at(0).grasp_keypoint, 1);
  EXPECT_EQ(from_folder.at(2).release_keypoint, 1);

  const nlohmann::json log = nlohmann::json::parse(read(dir / "query.json"));
  EXPECT_EQ(log["valid"], true);
  EXPECT_EQ(log["instruction"], kInstruction);
  EXPECT_EQ(log["rounds"].size(), 1u);
}

TEST_F(Generator, InvalidAnswerIsRepaired) {
  FakeServer server([](int n, const httplib::Request&, httplib::Response& res) {
    testing::stream_events(res, testing::completion_events(n == 0 ? bad_pen_answer() : pen_answer(), 64));
  });
  const Generation g = generator(server).generate(pen_query(), dir);
  ASSERT_TRUE(g.valid);
  ASSERT_EQ(g.rounds.size(), 2u);
  ASSERT_FALSE(g.rounds[0].errors.empty());
  const std::string& error = g.rounds[0].errors[0];
  EXPECT_NE(error.find("stage2_subgoal_constraint1"), std::string::npos) << error;
  EXPECT_NE(error.find("12"), std::string::npos) << error;
  EXPECT_TRUE(g.rounds[1].errors.empty());

  // The follow-up: the whole conversation, the repair message quoting the error with its line.
  ASSERT_EQ(server.seen().size(), 2u);
  const nlohmann::json msgs = server.seen()[1].body["messages"];
  ASSERT_EQ(msgs.size(), 3u);
  EXPECT_EQ(msgs[0]["content"][1]["type"], "image_url");
  EXPECT_EQ(msgs[1]["role"], "assistant");
  EXPECT_EQ(msgs[1]["content"], bad_pen_answer());
  EXPECT_EQ(msgs[2]["role"], "user");
  const std::string repair = msgs[2]["content"];
  EXPECT_NE(repair.find(error), std::string::npos) << repair;
  const std::regex line_of_error(R"(answer:\d+:\d+: error: in stage2_subgoal_constraint1)");
  EXPECT_TRUE(std::regex_search(repair, line_of_error)) << repair;

  // Every round recorded.
  EXPECT_EQ(read(dir / "round0_output_raw.txt"), bad_pen_answer());
  EXPECT_EQ(read(dir / "round1_request.txt"), repair);
  EXPECT_EQ(read(dir / "round1_output_raw.txt"), pen_answer());
  EXPECT_EQ(read(dir / "output_raw.txt"), pen_answer());
  const nlohmann::json log = nlohmann::json::parse(read(dir / "query.json"));
  ASSERT_EQ(log["rounds"].size(), 2u);
  EXPECT_EQ(log["rounds"][0]["errors"][0], error);
  EXPECT_TRUE(log["rounds"][1]["errors"].empty());
  EXPECT_TRUE(fs::exists(dir / "metadata.json"));
  EXPECT_NO_THROW(lang::load_folder(dir.string(), 7));
}

TEST_F(Generator, StillInvalidAfterTheRepairRounds) {
  FakeServer server([](int, const httplib::Request&, httplib::Response& res) {
    res.set_content(testing::completion_json("I cannot see any keypoints in the image."), "application/json");
  });
  GeneratorConfig cfg;
  cfg.repair_rounds = 1;
  cfg.stream = false;
  const Generation g = generator(server, cfg).generate(pen_query(), dir);
  EXPECT_FALSE(g.valid);
  EXPECT_EQ(g.rounds.size(), 2u);
  EXPECT_EQ(server.seen().size(), 2u);
  EXPECT_FALSE(fs::exists(dir / "metadata.json"));  // not a program folder
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find("_constraints.txt"), std::string::npos) << e.path();
  EXPECT_EQ(nlohmann::json::parse(read(dir / "query.json"))["valid"], false);
}

TEST_F(Generator, ReusedFolderLosesTheOldProgram) {
  FakeServer server([](int n, const httplib::Request&, httplib::Response& res) {
    res.set_content(testing::completion_json(n == 0 ? pen_answer() : "no code"), "application/json");
  });
  GeneratorConfig cfg;
  cfg.repair_rounds = 0;
  EXPECT_TRUE(generator(server, cfg).generate(pen_query(), dir).valid);
  EXPECT_TRUE(fs::exists(dir / "stage1_subgoal_constraints.txt"));
  EXPECT_FALSE(generator(server, cfg).generate(pen_query(), dir).valid);
  EXPECT_FALSE(fs::exists(dir / "stage1_subgoal_constraints.txt"));
  EXPECT_FALSE(fs::exists(dir / "metadata.json"));
}

TEST_F(Generator, BimanualRobotGetsTheBimanualPromptAndRejectsSingleArmAnswers) {
  FakeServer server([](int, const httplib::Request&, httplib::Response& res) {
    res.set_content(testing::completion_json(pen_answer()), "application/json");
  });
  GeneratorConfig cfg;
  cfg.repair_rounds = 0;
  const Generation g = generator(server, cfg, 2).generate(pen_query(2), dir);
  EXPECT_NE(g.prompt.find(std::string("(bimanual) ") + kInstruction), std::string::npos);
  EXPECT_NE(g.prompt.find("def left_stage1_subgoal_constraint1"), std::string::npos);
  EXPECT_NE(g.prompt.find("[left, right]"), std::string::npos);
  EXPECT_FALSE(g.valid);
  ASSERT_EQ(g.rounds.at(0).errors.size(), 1u);
  EXPECT_NE(g.rounds[0].errors[0].find("single-arm"), std::string::npos) << g.rounds[0].errors[0];
}

TEST_F(Generator, BimanualProgramRoundTripsThroughTheFolder) {
  const std::string answer =
      "```python\n"
      "num_stages = 2\n\n"
      "def left_stage1_subgoal_constraint1(end_effector, keypoints):\n"
      "    return np.linalg.norm(end_effector - keypoints[0])\n\n"
      "def right_stage1_subgoal_constraint1(end_effector, keypoints):\n"
      "    return np.linalg.norm(end_effector - keypoints[1])\n\n"
      "def left_stage2_subgoal_constraint1(end_effector, keypoints):\n"
      "    return np.linalg.norm(keypoints[0] - keypoints[2])\n\n"
      "def left_stage2_path_constraint1(end_effector, keypoints):\n"
      "    return get_grasping_cost_by_keypoint_idx(0)\n\n"
      "grasp_keypoints = [[0, 1], [-1, -1]]\n"
      "release_keypoints = [[-1, -1], [0, 1]]\n"
      "```\n";
  FakeServer server([&](int, const httplib::Request&, httplib::Response& res) {
    res.set_content(testing::completion_json(answer), "application/json");
  });
  const Generation g = generator(server, {}, 2).generate(pen_query(2), dir);
  ASSERT_TRUE(g.valid) << (g.rounds[0].errors.empty() ? "" : g.rounds[0].errors[0]);
  EXPECT_TRUE(fs::exists(dir / "left_stage1_subgoal_constraints.txt"));
  EXPECT_TRUE(fs::exists(dir / "right_stage1_subgoal_constraints.txt"));
  EXPECT_TRUE(fs::exists(dir / "left_stage2_path_constraints.txt"));
  const nlohmann::json meta = nlohmann::json::parse(read(dir / "metadata.json"));
  EXPECT_EQ(meta["grasp_keypoints"], nlohmann::json({{0, 1}, {-1, -1}}));
  const lang::Program p = lang::load_folder(dir.string(), 7);
  EXPECT_EQ(p.num_arms, 2);
  EXPECT_EQ(p.num_stages, 2);
  EXPECT_EQ(p.at(0, 1).grasp_keypoint, 1);
  EXPECT_EQ(p.at(1, 1).release_keypoint, 1);
  EXPECT_EQ(p.at(1, 0).path.size(), 1u);
}

TEST_F(Generator, ServerFailureIsRecordedAndThrown) {
  FakeServer server([](int, const httplib::Request&, httplib::Response& res) {
    res.status = 401;
    res.set_content(testing::error_json("Incorrect API key provided.", "invalid_api_key"), "application/json");
  });
  try {
    generator(server).generate(pen_query(), dir);
    FAIL() << "no error";
  } catch (const VlmError& e) {
    EXPECT_EQ(e.kind(), ErrorKind::auth);
  }
  const nlohmann::json log = nlohmann::json::parse(read(dir / "query.json"));
  EXPECT_NE(log["error"].get<std::string>().find("401"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "query_img.png"));
}

TEST_F(Generator, BadQueriesAreRejectedBeforeAnyRequest) {
  FakeServer server([](int, const httplib::Request&, httplib::Response& res) {
    res.set_content(testing::completion_json(pen_answer()), "application/json");
  });
  Query q = pen_query();
  q.instruction = "  ";
  EXPECT_THROW(generator(server).generate(q, dir), std::invalid_argument);
  q = pen_query();
  q.overlay = cv::Mat(4, 4, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(generator(server).generate(q, dir), std::invalid_argument);
  q = pen_query();
  q.num_arms = 3;
  EXPECT_THROW(generator(server).generate(q, dir), std::invalid_argument);
  EXPECT_TRUE(server.seen().empty());
}

TEST(ClientOptions, KeyAndBaseUrlFromTheEnvironment) {
  const char* old_key = std::getenv("OPENAI_API_KEY");
  const char* old_url = std::getenv("OPENAI_BASE_URL");
  const std::string saved_key = old_key ? old_key : "", saved_url = old_url ? old_url : "";
  GeneratorConfig cfg;
  cfg.model = "llava";
  ::unsetenv("OPENAI_API_KEY");
  try {
    client_options(cfg);
    FAIL() << "no error";
  } catch (const VlmError& e) {
    EXPECT_EQ(e.kind(), ErrorKind::auth);
    EXPECT_NE(std::string(e.what()).find("OPENAI_API_KEY is unset"), std::string::npos) << e.what();
  }
  ::setenv("OPENAI_API_KEY", "sk-x", 1);
  ::unsetenv("OPENAI_BASE_URL");
  EXPECT_EQ(client_options(cfg).base_url, "https://api.openai.com/v1");
  ::setenv("OPENAI_BASE_URL", "http://localhost:11434/v1", 1);
  const ClientOptions o = client_options(cfg);
  EXPECT_EQ(o.base_url, "http://localhost:11434/v1");
  EXPECT_EQ(o.api_key, "sk-x");
  EXPECT_EQ(o.model, "llava");
  EXPECT_EQ(o.max_tokens, 2048);
  EXPECT_EQ(o.temperature, 0.0);
  if (old_key)
    ::setenv("OPENAI_API_KEY", saved_key.c_str(), 1);
  else
    ::unsetenv("OPENAI_API_KEY");
  if (old_url)
    ::setenv("OPENAI_BASE_URL", saved_url.c_str(), 1);
  else
    ::unsetenv("OPENAI_BASE_URL");
}

TEST(Prompt, TemplatesFillTheInstructionWithTheArmPrefix) {
  for (PromptStyle style : {PromptStyle::reference, PromptStyle::paper}) {
    for (int arms : {1, 2}) {
      const std::string t = builtin_template(style, arms);
      ASSERT_NE(t.find("{instruction}"), std::string::npos);
      const std::string p = build_prompt(t, "fold the towel", arms);
      EXPECT_EQ(p.find("{instruction}"), std::string::npos);
      EXPECT_NE(p.find(arms == 1 ? "\"(single-arm) fold the towel\"" : "\"(bimanual) fold the towel\""),
                std::string::npos);
    }
  }
  // The paper's A.6 text holds both output structures; the reference's variant asks for the grasp lists.
  const std::string paper = builtin_template(PromptStyle::paper, 1);
  EXPECT_NE(paper.find("def left_stage1_subgoal_constraint1"), std::string::npos);
  EXPECT_NE(paper.find("The instruction starts with a parenthesis"), std::string::npos);
  EXPECT_EQ(paper.find("grasp_keypoints"), std::string::npos);
  const std::string ref = builtin_template(PromptStyle::reference, 1);
  EXPECT_NE(ref.find("get_grasping_cost_by_keypoint_idx"), std::string::npos);
  EXPECT_NE(ref.find("release_keypoints = ["), std::string::npos);
  EXPECT_EQ(ref.find("left_stage"), std::string::npos);
  EXPECT_EQ(build_prompt("{instruction} and {instruction}", "x", 1), "(single-arm) x and (single-arm) x");
  EXPECT_THROW(build_prompt("no placeholder", "x", 1), std::invalid_argument);
  EXPECT_THROW(build_prompt("{instruction}", "", 1), std::invalid_argument);
  EXPECT_THROW(builtin_template(PromptStyle::reference, 0), std::invalid_argument);
}

TEST(Prompt, UserTemplateFiles) {
  const fs::path f = fs::temp_directory_path() / ("rekep_vlm_prompt_" + std::to_string(::getpid()) + ".txt");
  GeneratorConfig cfg;
  cfg.prompt_template = f.string();
  try {
    load_template(cfg, 1);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(f.string()), std::string::npos) << e.what();
  }
  write_text(f, "My prompt. Task: {instruction}\n");
  EXPECT_EQ(load_template(cfg, 2), "My prompt. Task: {instruction}\n");
  write_text(f, "My prompt without a place for the task\n");
  try {
    load_template(cfg, 1);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("{instruction}"), std::string::npos) << e.what();
  }
  fs::remove(f);
}

TEST(AnswerMetadata, ReadLikeTheReference) {
  const AnswerMetadata m = parse_answer_metadata(pen_answer());
  EXPECT_EQ(m.num_stages, 3);
  EXPECT_EQ(m.grasp_keypoints, nlohmann::json({1, -1, -1}));
  EXPECT_EQ(m.release_keypoints, nlohmann::json({-1, -1, 1}));
  const AnswerMetadata b = parse_answer_metadata(
      "num_stages = 2  # two\ngrasp_keypoints = [\n  [1, -1],\n  [-1, 4]]\nrelease_keypoints = [[-1, -1], [1, 4]]\n");
  EXPECT_EQ(b.grasp_keypoints, nlohmann::json({{1, -1}, {-1, 4}}));
  EXPECT_EQ(b.release_keypoints, nlohmann::json({{-1, -1}, {1, 4}}));
  auto error_of = [](const std::string& text) {
    try {
      parse_answer_metadata(text);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("grasp_keypoints = [1]\nrelease_keypoints = [1]\n").find("num_stages = N not found"),
            std::string::npos);
  EXPECT_NE(error_of("num_stages = two\n").find("'two'"), std::string::npos);
  EXPECT_NE(error_of("num_stages = 2\ngrasp_keypoints = [1, -1]\n").find("release_keypoints = [...] not found"),
            std::string::npos);
  const std::string short_list = error_of("num_stages = 3\ngrasp_keypoints = [1, -1]\nrelease_keypoints = [1]\n");
  EXPECT_NE(short_list.find("grasp_keypoints (line 2) has 2 entries but num_stages = 3"), std::string::npos)
      << short_list;
  EXPECT_NE(error_of("num_stages = 1\ngrasp_keypoints = [one]\nrelease_keypoints = [1]\n").find("'[one]'"),
            std::string::npos);
}

TEST(ConstraintGroups, TheReferenceRule) {
  const std::string answer =
      "```python\n"
      "def left_stage1_subgoal_constraint1(end_effector, keypoints):\n"
      "    return 1\n"
      "def left_stage1_subgoal_constraint2(end_effector, keypoints):\n"
      "    x = 2\n"
      "    return x\n"
      "    return x + 1\n"  // a later return extends the same function, as in the reference
      "\n"
      "def right_stage2_path_constraint1(end_effector, keypoints):\r\n"
      "    return 0\r\n"
      "```\n";
  const auto groups = constraint_groups(answer);
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups.at("left_stage1_subgoal"),
            "def left_stage1_subgoal_constraint1(end_effector, keypoints):\n    return 1\n\n"
            "def left_stage1_subgoal_constraint2(end_effector, keypoints):\n    x = 2\n    return x\n"
            "    return x + 1\n\n");
  EXPECT_EQ(groups.at("right_stage2_path"),
            "def right_stage2_path_constraint1(end_effector, keypoints):\n    return 0\n\n");
}

TEST(CacheFolderName, TimestampAndInstruction) {
  const std::string n = cache_folder_name("Put the Pen/in holder");
  EXPECT_TRUE(std::regex_match(n, std::regex(R"(\d{4}-\d\d-\d\d_\d\d-\d\d-\d\d_put_the_pen_in_holder)"))) << n;
}

}  // namespace
}  // namespace rekep::vlm
