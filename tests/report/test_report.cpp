// report.html from a small run folder written here: every section, the SVG plots and the run's values present.
#include "report/report.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "report/svg.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace rekep::report {
namespace {

class RunReport : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("rekep_report_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    json summary = {{"success", false}, {"completed", true}, {"task", "pen"},
                    {"instruction", "put the pen <upright> in the holder"},
                    {"failure", "task criterion not met: pen_upright (upright): tilt 17.3 deg > 10"},
                    {"stages_visited", {1, 2, 1, 2, 3}}, {"backtracks", 1}, {"iterations", 4}, {"wall_s", 12.5},
                    {"sim_s", 8.25}, {"planning_ms_p50", 41.5}, {"planning_ms_p95", 97.25},
                    {"criterion", {{{"name", "pen_upright"}, {"kind", "upright"}, {"passed", false},
                                    {"measured", {{"tilt_deg", 17.3}}}, {"message", "tilt 17.3 deg > 10"}}}},
                    {"video", {{"file", "video.mp4"}, {"codec", "avc1"}, {"note", "H.264 (avc1) in MP4"}}}};
    std::ofstream(dir / "summary.json") << summary.dump(2);
    std::ofstream log(dir / "log.jsonl");
    auto plan = [](int it, int stage, double t, double ms, double sg) {
      return json{{"event", "plan"}, {"iteration", it}, {"stage", stage}, {"time", t}, {"planning_ms", ms},
                  {"arms", {{{"subgoal_cost", sg}, {"path_cost", 0.5 * sg}}}}};
    };
    log << plan(0, 1, 0.0, 41.5, 3.0).dump() << "\n" << plan(1, 2, 1.0, 97.25, 2.0).dump() << "\n";
    log << json{{"event", "backtrack"}, {"stage", 2}, {"time", 1.5}, {"violation", 0.125}, {"to_stage", 1}}.dump()
        << "\n";
    log << plan(2, 1, 2.0, 30.0, 1.0).dump() << "\n";
    log << json{{"event", "stage_end"}, {"stage", 1}, {"time", 2.5}}.dump() << "\n";
    std::ofstream(dir / "program.txt") << "def stage1_subgoal_constraint1(end_effector, keypoints):\n    return 0\n";
    std::ofstream(dir / "overlay.png", std::ios::binary) << std::string("\x89PNG\r\n", 6);
  }
  void TearDown() override { fs::remove_all(dir); }

  static std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  static int count(const std::string& text, const std::string& what) {
    int n = 0;
    for (auto i = text.find(what); i != std::string::npos; i = text.find(what, i + 1)) ++n;
    return n;
  }

  fs::path dir;
};

TEST_F(RunReport, WritesEverySectionWithTheRunsValues) {
  const fs::path out = write_run_report(dir);
  ASSERT_EQ(out, dir / "report.html");
  const std::string html = slurp(out);
  for (const char* id : {"outcome", "numbers", "overlay", "program", "plots", "events", "video"})
    EXPECT_NE(html.find("<section id=\"" + std::string(id) + "\">"), std::string::npos) << id;
  // The outcome with the criterion's measured value, escaped text, and the failure.
  EXPECT_NE(html.find("put the pen &lt;upright&gt; in the holder"), std::string::npos);
  EXPECT_NE(html.find("tilt 17.3 deg &gt; 10"), std::string::npos);
  EXPECT_NE(html.find("tilt_deg = 17.3"), std::string::npos);
  EXPECT_NE(html.find("97.25"), std::string::npos);  // planning p95 and the plot's point
  EXPECT_NE(html.find("1 → 2 → 1 → 2 → 3"), std::string::npos);
  EXPECT_NE(html.find("def stage1_subgoal_constraint1"), std::string::npos);
  // Three inline SVG charts (costs, planning, stages), the backtrack marked, no external resource.
  EXPECT_EQ(count(html, "<svg "), 3);
  EXPECT_NE(html.find("backtrack → 1"), std::string::npos);
  EXPECT_NE(html.find("sub-goal: 3 at 0"), std::string::npos);
  EXPECT_EQ(html.find("http://cdn"), std::string::npos);
  EXPECT_EQ(count(html, "src=\"http"), 0);
  EXPECT_NE(html.find("src=\"data:image/png;base64,iVBORw0K\""), std::string::npos);
  EXPECT_NE(html.find("<source src=\"video.mp4\" type=\"video/mp4\">"), std::string::npos);
}

TEST_F(RunReport, SaysWhatIsMissing) {
  fs::remove(dir / "overlay.png");
  json s = json::parse(slurp(dir / "summary.json"));
  s.erase("video");
  std::ofstream(dir / "summary.json") << s.dump();
  const std::string html = run_html(read_run_folder(dir));
  EXPECT_NE(html.find("overlay.png is not in the run folder"), std::string::npos);
  EXPECT_NE(html.find("Not recorded"), std::string::npos);
  EXPECT_EQ(html.find("<video"), std::string::npos);
}

TEST_F(RunReport, ThrowsNamingTheBrokenFile) {
  std::ofstream(dir / "log.jsonl", std::ios::app) << "{not json\n";
  try {
    read_run_folder(dir);
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("log.jsonl:6: not JSON"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_run_folder(dir / "nowhere"), std::runtime_error);
}

TEST(Svg, EmptyChartSaysSo) {
  const std::string svg = svg_chart({"t", "x", "y", {{"s", {}, false}}, {}});
  EXPECT_NE(svg.find("no data in the log"), std::string::npos);
}

TEST(Base64, MatchesTheRfcExamples) {
  EXPECT_EQ(base64(""), "");
  EXPECT_EQ(base64("f"), "Zg==");
  EXPECT_EQ(base64("fo"), "Zm8=");
  EXPECT_EQ(base64("foo"), "Zm9v");
  EXPECT_EQ(base64("foobar"), "Zm9vYmFy");
}

}  // namespace
}  // namespace rekep::report

namespace rekep::report {
namespace {

TEST(EvalReport, LinksEachTrialAndGroupsFailuresByCause) {
  const fs::path dir = fs::temp_directory_path() / ("rekep_eval_report_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const json results = {
      {"task", "pen"}, {"successes", 1},
      {"trials",
       {{{"seed", 0}, {"success", true}, {"run", (dir / "trial_0").string()}, {"planning_ms_p50", 40.5}, {"wall_s", 9.0}},
        {{"seed", 1}, {"success", false}, {"run", (dir / "trial_1").string()},
         {"failure", "task criterion not met: pen_upright (upright): tilt 17.3 deg > 10"}},
        {{"seed", 2}, {"success", false}, {"run", (dir / "trial_2").string()},
         {"failure", "task criterion not met: pen_upright (upright): tilt 21 deg > 10"}},
        {{"seed", 3}, {"success", false}, {"run", (dir / "trial_3").string()}, {"error", "segfault"}}}}};
  std::ofstream(dir / "results.json") << results.dump();
  const fs::path out = write_report(dir);  // results.json: the eval page
  std::ifstream in(out);
  std::ostringstream s;
  s << in.rdbuf();
  const std::string html = s.str();
  fs::remove_all(dir);
  EXPECT_NE(html.find("1 of 4 succeeded"), std::string::npos);
  for (int seed = 0; seed < 4; ++seed)
    EXPECT_NE(html.find("href=\"trial_" + std::to_string(seed) + "/report.html\""), std::string::npos) << seed;
  EXPECT_NE(html.find("40.5"), std::string::npos);
  // Seeds 1 and 2 failed the same way with other numbers: one group of two.
  EXPECT_NE(html.find("pen_upright (upright): tilt # deg &gt; #</td><td>2</td><td>1, 2</td>"), std::string::npos);
  EXPECT_NE(html.find("wrote no summary"), std::string::npos);
}

TEST(EvalReport, FailureCauseKeepsNamesWithDigits) {
  EXPECT_EQ(failure_cause("stage2_path_constraint1: violation 0.25 > -1e-3 (3 times)"),
            "stage2_path_constraint1: violation # > # (# times)");
}

}  // namespace
}  // namespace rekep::report
