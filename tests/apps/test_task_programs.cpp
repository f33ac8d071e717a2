// Programs a VLM might write for a task instead of tasks/<task>/program.md (tests/data/programs/<task>/*.md: other
// keypoints, other formulas for "upright"/"above"/"aligned", other stage splits; each file's head says how it
// differs), each run by `rekep eval` over seeds 0-9 as a user runs it: at least 8 of 10 trials meet the task's
// criterion (issue 22, item 4). One ctest entry a program, found in the folder when the tests are listed. Label
// `long`: 10 closed-loop trials each, minutes on the 2-core VM (figures in docs/benchmarks.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "cli.hpp"

namespace rekep::app {
namespace {

namespace fs = std::filesystem;
const auto read = vlm::testing::read_file;

struct TaskProgram {
  std::string task;   // folder name under tests/data/programs, a task under tasks/
  fs::path program;   // a .md answer file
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
  ASSERT_EQ(rekep("eval --task " + p.task + " --trials 10 --jobs 2 --program " + p.program.string() + " --out " + out), 0)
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

TEST(TaskProgramsFolder, EveryTaskWithProgramsHasAtLeastTwo) {
  std::map<std::string, int> per_task;
  for (const TaskProgram& p : task_programs()) ++per_task[p.task];
  EXPECT_FALSE(per_task.empty());
  for (const auto& [task, n] : per_task) {
    EXPECT_GE(n, 2) << "tests/data/programs/" << task;
    EXPECT_TRUE(fs::exists(fs::path(REKEP_SOURCE_DIR) / "tasks" / task / "task.yaml")) << task << " is not a task";
  }
}

}  // namespace
}  // namespace rekep::app
