// The tasks' targets (issues 22 and 23), each run by `rekep eval` over seeds 0-9 as a user runs it:
// - every task under tasks/ with its own program: at least 9 of 10 trials meet its criterion, 8 of 10 with one
//   disturbance a trial (--disturb, where the task defines disturbances); two-arm tasks 8 and 7;
// - programs a VLM might write instead of tasks/<task>/program.md (tests/data/programs/<task>/*.md: other
//   keypoints, other formulas for "upright"/"above"/"aligned", other stage splits; each file's head says how it
//   differs): at least 8 of 10.
// One ctest entry a task or program, found in the folders when the tests are listed. Label `long`: 10 or 20
// closed-loop trials each, minutes on the 2-core VM (figures in docs/benchmarks.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "sim/task.hpp"

namespace rekep::app {
namespace {

namespace fs = std::filesystem;
const auto read = vlm::testing::read_file;

struct TaskProgram {
  std::string task;  // folder name under tests/data/programs, a task under tasks/
  fs::path program;  // a .md answer file
};

void PrintTo(const TaskProgram& p, std::ostream* os) { *os << p.program; }

std::vector<TaskProgram> task_programs() {
  std::vector<TaskProgram> all;
  for (const fs::directory_entry& t : fs::directory_iterator(fs::path(REKEP_TEST_DATA) / "programs"))
    if (t.is_directory())
      for (const fs::directory_entry& p : fs::directory_iterator(t.path()))
        if (p.path().extension() == ".md") all.push_back({t.path().filename().string(), p.path()});
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.program < b.program; });
  return all;
}

class TaskPrograms : public vlm::testing::CliTest, public ::testing::WithParamInterface<TaskProgram> {};

TEST_P(TaskPrograms, MeetsTheTasksCriterionEightTimesInTen) {
  const TaskProgram& p = GetParam();
  const std::string out = (dir / "eval").string();
  ASSERT_EQ(rekep("eval --task " + p.task + " --trials 10 --jobs 2 --program " + p.program.string() + " --out " + out),
            0)
      << p.program << ": " << read(dir / "stderr");
  const nlohmann::json r = nlohmann::json::parse(read(fs::path(out) / "results.json"));
  EXPECT_GE(r["successes"].get<int>(), 8) << p.program << ":\n" << read(dir / "stdout");
}

INSTANTIATE_TEST_SUITE_P(Programs, TaskPrograms, ::testing::ValuesIn(task_programs()),
                         [](const ::testing::TestParamInfo<TaskProgram>& i) {
                           std::string name = i.param.task + "_" + i.param.program.stem().string();
                           for (char& c : name)  // a test name is letters, digits and '_'
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

std::vector<std::string> task_names() {
  std::vector<std::string> names;
  for (const fs::directory_entry& t : fs::directory_iterator(fs::path(REKEP_SOURCE_DIR) / "tasks"))
    if (fs::exists(t.path() / "task.yaml")) names.push_back(t.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

class TaskEvals : public vlm::testing::CliTest, public ::testing::WithParamInterface<std::string> {};

TEST_P(TaskEvals, MeetsItsTargetsPlainAndDisturbed) {
  const sim::Task task = sim::load_task(fs::path(REKEP_SOURCE_DIR) / "tasks" / GetParam());
  const bool two_arms = task.arms.size() == 2;
  for (bool disturb : {false, true}) {
    if (disturb && task.disturbances.empty()) continue;
    const std::string out = (dir / (disturb ? "disturbed" : "plain")).string();
    ASSERT_EQ(rekep("eval --task " + GetParam() + " --trials 10 --jobs 2 --out " + out + (disturb ? " --disturb" : "")),
              0)
        << read(dir / "stderr");
    const nlohmann::json r = nlohmann::json::parse(read(fs::path(out) / "results.json"));
    EXPECT_GE(r["successes"].get<int>(), (two_arms ? 8 : 9) - (disturb ? 1 : 0)) << read(dir / "stdout");
  }
}

INSTANTIATE_TEST_SUITE_P(Tasks, TaskEvals, ::testing::ValuesIn(task_names()),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });

TEST(TaskProgramsFolder, EverySingleArmTaskHasTwoOtherProgramsAndEveryTwoArmTaskOne) {
  std::map<std::string, int> per_task;
  for (const TaskProgram& p : task_programs()) ++per_task[p.task];
  EXPECT_FALSE(per_task.empty());
  for (const auto& [task, n] : per_task) {
    const fs::path dir = fs::path(REKEP_SOURCE_DIR) / "tasks" / task;
    ASSERT_TRUE(fs::exists(dir / "task.yaml")) << task << " is not a task";
    EXPECT_GE(n, sim::load_task(dir).arms.size() == 2 ? 1 : 2) << "tests/data/programs/" << task;
  }
}

}  // namespace
}  // namespace rekep::app
