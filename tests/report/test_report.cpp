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
    json summary = {{"success", false},
                    {"completed", true},
                    {"task", "pen"},
                    {"instruction", "put the pen <upright> in the holder"},
                    {"failure", "task criterion not met: pen_upright (upright): tilt 17.3 deg > 10"},
                    {"stages_visited", {1, 2, 1, 2, 3}},
                    {"backtracks", 1},
                    {"iterations", 4},
                    {"wall_s", 12.5},
                    {"sim_s", 8.25},
                    {"planning_ms_p50", 41.5},
                    {"planning_ms_p95", 97.25},
                    {"criterion",
                     {{{"name", "pen_upright"},
                       {"kind", "upright"},
                       {"passed", false},
                       {"measured", {{"tilt_deg", 17.3}, {"height", 0.05}}},
                       {"limits", {{"tilt_deg", {{"max", 10}}}, {"height", {{"min", 0.02}, {"max", 0.12}}}}},
                       {"message", "tilt 17.3 deg > 10"}}}},
                    {"video", {{"file", "video.mp4"}, {"codec", "avc1"}, {"note", "H.264 (avc1) in MP4"}}}};
    std::ofstream(dir / "summary.json") << summary.dump(2);
    std::ofstream log(dir / "log.jsonl");
    // Stage 1's sub-goal constraint falls from 0.25 to 0.0625 over two visits; stage 2's path constraint is
    // 0.125 when it backtracks.
    auto values = [](int stage, double v) {
      return stage == 1 ? json{{"subgoal", {{"stage1_subgoal_constraint1", v}}}, {"path", json::object()}}
                        : json{{"subgoal", {{"stage2_subgoal_constraint1", v}}},
                               {"path", {{"stage2_path_constraint1", 0.125}}}};
    };
    auto plan = [&](int it, int stage, double t, double ms, double sg, double value) {
      return json{{"event", "plan"},
                  {"iteration", it},
                  {"stage", stage},
                  {"time", t},
                  {"planning_ms", ms},
                  {"arms", {{{"subgoal_cost", sg}, {"path_cost", 0.5 * sg}}}},
                  {"constraints", values(stage, value)}};
    };
    log << plan(0, 1, 0.0, 41.5, 3.0, 0.25).dump() << "\n";
    log << json{{"event", "stage_end"}, {"stage", 1}, {"time", 0.5}, {"constraints", values(1, 0.1)}}.dump() << "\n";
    log << plan(1, 2, 1.0, 97.25, 2.0, 0.5).dump() << "\n";
    log << json{{"event", "backtrack"},
                {"iteration", 2},
                {"stage", 2},
                {"time", 1.5},
                {"violation", 0.125},
                {"to_stage", 1},
                {"constraints", values(2, 0.375)}}
               .dump()
        << "\n";
    log << plan(3, 1, 2.0, 30.0, 1.0, 0.125).dump() << "\n";
    log << json{{"event", "stage_end"}, {"stage", 1}, {"time", 2.5}, {"constraints", values(1, 0.0625)}}.dump() << "\n";
    fs::create_directories(dir / "frames");
    std::ofstream index(dir / "frames/frames.jsonl");
    index << json{{"file", "frames/1.jpg"}, {"stage", 1}, {"time", 0.0}, {"at", "stage 1"}}.dump() << "\n"
          << json{{"file", "frames/2.jpg"}, {"stage", 2}, {"time", 0.75}, {"at", "stage 2"}}.dump() << "\n"
          << json{{"file", "../outside.jpg"}, {"stage", 1}, {"time", 1.5}, {"at", "stage 1"}}.dump() << "\n";
    std::ofstream(dir / "frames/1.jpg", std::ios::binary) << "foo";
    std::ofstream(dir / "frames/2.jpg", std::ios::binary) << "foobar";
    std::ofstream(dir.parent_path() / "outside.jpg", std::ios::binary) << "secret";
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
  for (const char* id : {"outcome", "video", "frames", "numbers", "overlay", "program", "plots", "events"})
    EXPECT_NE(html.find("<section id=\"" + std::string(id) + "\">"), std::string::npos) << id;
  // The outcome with the criterion's measured value, escaped text, and the failure.
  EXPECT_NE(html.find("put the pen &lt;upright&gt; in the holder"), std::string::npos);
  EXPECT_NE(html.find("tilt 17.3 deg &gt; 10"), std::string::npos);
  // Each measured value with its limit, out of it in red.
  EXPECT_NE(html.find("<span class=\"out\">tilt_deg = 17.3 (max 10)</span>"), std::string::npos);
  EXPECT_NE(html.find("<span class=\"in\">height = 0.05 (0.02 to 0.12)</span>"), std::string::npos);
  EXPECT_NE(html.find("97.25"), std::string::npos);  // planning p95 and the plot's point
  EXPECT_NE(html.find("1 → 2 → 1 → 2 → 3"), std::string::npos);
  EXPECT_NE(html.find("def stage1_subgoal_constraint1"), std::string::npos);
  // Five inline SVG charts (sub-goal and path constraint values, costs, planning, stages), the backtrack marked,
  // no external resource.
  EXPECT_EQ(count(html, "<svg "), 5);
  EXPECT_NE(html.find("backtrack → 1"), std::string::npos);
  EXPECT_NE(html.find("sub-goal: 3 at 0"), std::string::npos);
  EXPECT_EQ(html.find("http://cdn"), std::string::npos);
  EXPECT_EQ(count(html, "src=\"http"), 0);
  EXPECT_NE(html.find("src=\"data:image/png;base64,iVBORw0K\""), std::string::npos);
  EXPECT_NE(html.find("<source src=\"video.mp4\" type=\"video/mp4\">"), std::string::npos);
}

TEST_F(RunReport, ConstraintValuesAtEachVisitsStartAndEndAndOverTime) {
  const std::string html = run_html(read_run_folder(dir));
  // Three visits: stage 1 to its end, stage 2 until the backtrack, stage 1 again to its end.
  EXPECT_NE(html.find("stage 1, 0 s to 0.5 s: stage ended</th></tr><tr><td>sub-goal</td><td>"
                      "stage1_subgoal_constraint1</td><td>0.25</td><td>0.1</td></tr>"),
            std::string::npos);
  EXPECT_NE(html.find("stage 2, 1 s to 1.5 s: backtracked to stage 1</th></tr><tr><td>sub-goal</td><td>"
                      "stage2_subgoal_constraint1</td><td>0.5</td><td>0.375</td></tr><tr><td>path</td><td>"
                      "stage2_path_constraint1</td><td>0.125</td><td>0.125</td></tr>"),
            std::string::npos);
  EXPECT_NE(html.find("stage 1, 2 s to 2.5 s: stage ended</th></tr><tr><td>sub-goal</td><td>"
                      "stage1_subgoal_constraint1</td><td>0.125</td><td>0.0625</td></tr>"),
            std::string::npos);
  // Plotted at each line's time; stage 1's series has a gap over stage 2 (two pieces of line).
  EXPECT_NE(html.find("stage1_subgoal_constraint1: 0.0625 at 2.5"), std::string::npos);
  EXPECT_NE(html.find("stage2_path_constraint1: 0.125 at 1.5"), std::string::npos);
}

TEST_F(RunReport, StillsAreInlinedWithTheirStageAndOnlyFromTheFolder) {
  const RunFolder run = read_run_folder(dir);
  ASSERT_EQ(run.stills.size(), 3u);
  EXPECT_EQ(run.stills[1].jpeg, "foobar");
  EXPECT_EQ(run.stills[2].jpeg, "");  // ../outside.jpg is not read
  const std::string html = frames_section(run);
  EXPECT_NE(html.find("src=\"data:image/jpeg;base64,Zm9v\""), std::string::npos);
  EXPECT_NE(html.find("src=\"data:image/jpeg;base64,Zm9vYmFy\""), std::string::npos);
  EXPECT_NE(html.find("<figcaption>stage 2 begins, 0.75 s</figcaption>"), std::string::npos);
  EXPECT_NE(html.find("../outside.jpg is missing"), std::string::npos);
  EXPECT_NE(html.find("<figcaption>back to stage 1, 1.5 s</figcaption>"), std::string::npos);
  EXPECT_EQ(html.find("c2VjcmV0"), std::string::npos);  // base64 of "secret"
  fs::remove(dir.parent_path() / "outside.jpg");
}

TEST_F(RunReport, SaysWhatIsMissing) {
  fs::remove(dir / "overlay.png");
  fs::remove(dir / "frames/frames.jsonl");
  json s = json::parse(slurp(dir / "summary.json"));
  s.erase("video");
  std::ofstream(dir / "summary.json") << s.dump();
  const std::string html = run_html(read_run_folder(dir));
  EXPECT_NE(html.find("overlay.png is not in the run folder"), std::string::npos);
  EXPECT_NE(html.find("Not recorded"), std::string::npos);
  EXPECT_EQ(html.find("<video"), std::string::npos);
  EXPECT_NE(html.find("frames/frames.jsonl is not in the run folder"), std::string::npos);
}

TEST_F(RunReport, ThrowsNamingTheBrokenFile) {
  // read_run_folder's error when it throws, "" when it does not.
  auto error_of = [this]() -> std::string {
    try {
      read_run_folder(dir);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  };
  std::ofstream(dir / "log.jsonl", std::ios::app) << "{not json\n";
  EXPECT_NE(error_of().find("log.jsonl:7: not JSON"), std::string::npos) << error_of();
  EXPECT_THROW(read_run_folder(dir / "nowhere"), std::runtime_error);
  std::ofstream(dir / "log.jsonl") << "{}\n";
  std::ofstream(dir / "frames/frames.jsonl", std::ios::app) << "[1,\n";
  EXPECT_NE(error_of().find("frames.jsonl:4: not JSON"), std::string::npos) << error_of();
}

TEST(Svg, EmptyChartSaysSo) {
  const std::string svg = svg_chart({"t", "x", "y", {{"s", {}, false}}, {}});
  EXPECT_NE(svg.find("no data in the log"), std::string::npos);
  EXPECT_NE(svg_histogram({"t", "x", {NAN}, 10}).find("no values"), std::string::npos);
}

TEST(Svg, NonFiniteValueBreaksTheLine) {
  const std::string svg = svg_chart({"t", "x", "y", {{"s", {{0, 1}, {1, 2}, {2, NAN}, {3, 1}}, false}}, {}});
  const auto d = svg.find("<path d=\"");
  ASSERT_NE(d, std::string::npos);
  const std::string path = svg.substr(d, svg.find('"', d + 9) - d);
  EXPECT_EQ(std::count(path.begin(), path.end(), 'M'), 2) << path;
  EXPECT_EQ(std::count(path.begin(), path.end(), 'L'), 1) << path;
}

TEST(Svg, HistogramCountsEachBin) {
  // [0, 2] in two bins of width 1: 0 in the first; 1, 1.5 and the greatest value 2 in the second.
  const std::string svg = svg_histogram({"t", "ms", {0, 1, 1.5, 2, NAN}, 2});
  EXPECT_NE(svg.find("<title>0 to 1: 1</title>"), std::string::npos) << svg;
  EXPECT_NE(svg.find("<title>1 to 2: 3</title>"), std::string::npos) << svg;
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
      {"task", "pen"},
      {"successes", 1},
      {"trials",
       {{{"seed", 0},
         {"success", true},
         {"run", (dir / "trial_0").string()},
         {"planning_ms_p50", 40.5},
         {"wall_s", 9.0}},
        {{"seed", 1},
         {"success", false},
         {"run", (dir / "trial_1").string()},
         {"failure", "task criterion not met: pen_upright (upright): tilt 17.3 deg > 10"}},
        {{"seed", 2},
         {"success", false},
         {"run", (dir / "trial_2").string()},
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

// An eval folder moved from where it ran: results.json names the trials where they were; the page finds
// them beside it, links them and reads their logs for the planning-time histogram.
TEST(EvalReport, HistogramOfEveryIterationsPlanningTimeFromTheTrialsLogs) {
  const fs::path dir = fs::temp_directory_path() / ("rekep_eval_hist_" + std::to_string(::getpid()));
  fs::create_directories(dir / "trial_0");
  std::ofstream(dir / "trial_0/summary.json") << "{}";
  std::ofstream log(dir / "trial_0/log.jsonl");
  for (double ms : {10.0, 20.0, 40.0}) log << json{{"event", "plan"}, {"planning_ms", ms}}.dump() << "\n";
  log << json{{"event", "stage_end"}, {"planning_ms", 99.0}}.dump() << "\n"
      << "{not json\n";
  log.close();
  const json results = {{"task", "pen"},
                        {"successes", 1},
                        {"trials",
                         {{{"seed", 0}, {"success", true}, {"run", "/gone/eval/trial_0"}},
                          {{"seed", 1}, {"success", true}, {"run", "/gone/eval/trial_1"}}}}};
  const std::string html = eval_html(results, dir);
  fs::remove_all(dir);
  EXPECT_NE(html.find("href=\"trial_0/report.html\""), std::string::npos);
  EXPECT_NE(html.find("gone/eval/trial_1/report.html\""), std::string::npos);  // not beside: as recorded
  EXPECT_NE(html.find("3 iterations of 1 trials (1 trials' log.jsonl not found)"), std::string::npos);
  // 10 .. 40 ms in 30 bins of 1 ms: 10 in the first, 20 in the eleventh, 40 in the last.
  EXPECT_NE(html.find("<title>10 to 11: 1</title>"), std::string::npos);
  EXPECT_NE(html.find("<title>20 to 21: 1</title>"), std::string::npos);
  EXPECT_NE(html.find("<title>39 to 40: 1</title>"), std::string::npos);
  EXPECT_NE(html.find("<title>11 to 12: 0</title>"), std::string::npos);
}

TEST(SuiteReport, ARowATaskLinkingEachSettingsReportAndFailuresOfAllTasks) {
  const fs::path dir = fs::temp_directory_path() / ("rekep_suite_report_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto trial = [](int seed, bool ok, double p95, const std::string& failure) {
    json t = {{"seed", seed},
              {"success", ok},
              {"run", "x/trial_" + std::to_string(seed)},
              {"planning_ms_p95", p95},
              {"wall_s", 10.0 + seed}};
    if (!ok) t["failure"] = failure;
    return t;
  };
  const json suite = {{"results",
                       {{{"task", "pen"},
                         {"disturb", false},
                         {"successes", 2},
                         {"trials", {trial(0, true, 50, ""), trial(1, true, 70, "")}}},
                        {{"task", "pen"},
                         {"disturb", true},
                         {"successes", 1},
                         {"trials", {trial(0, true, 60, ""), trial(1, false, 90, "gave up after 40 iterations")}}},
                        {{"task", "tape_box"},
                         {"disturb", false},
                         {"successes", 0},
                         {"trials", json::array({trial(0, false, 30, "gave up after 41 iterations")})}}}}};
  std::ofstream(dir / "suite.json") << suite.dump();
  const fs::path out = write_report(dir);  // suite.json: the suite page
  std::ifstream in(out);
  const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  fs::remove_all(dir);
  EXPECT_NE(html.find("3 of 5 succeeded"), std::string::npos);
  // pen: plain 2/2, disturbed 1/2, the medians as the command line's table (math::median: 70 of 50, 60, 70, 90
  // and 11 of the walls 10, 10, 11, 11).
  EXPECT_NE(
      html.find("<tr><td>pen</td><td class=\"pass\"><a href=\"pen/plain/report.html\">2/2</a></td>"
                "<td class=\"fail\"><a href=\"pen/disturbed/report.html\">1/2</a></td><td>70</td><td>11</td></tr>"),
      std::string::npos)
      << html;
  EXPECT_NE(html.find("<tr><td>tape_box</td><td class=\"fail\"><a href=\"tape_box/plain/report.html\">0/1</a></td>"
                      "<td>-</td>"),
            std::string::npos);
  // Both give-ups in one group, named by task and setting.
  EXPECT_NE(html.find("gave up after # iterations</td><td>2</td><td>pen disturbed 1, tape_box plain 0</td>"),
            std::string::npos);
  EXPECT_NE(html.find("0 iterations of 0 trials (5 trials' log.jsonl not found)"), std::string::npos);
}

TEST(EvalReport, FailureCauseKeepsNamesWithDigits) {
  EXPECT_EQ(failure_cause("stage2_path_constraint1: violation 0.25 > -1e-3 (3 times)"),
            "stage2_path_constraint1: violation # > # (# times)");
}

}  // namespace
}  // namespace rekep::report
