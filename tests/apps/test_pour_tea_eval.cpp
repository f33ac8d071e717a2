// The pour_tea task (tasks/pour_tea) by `rekep eval` over seeds 0-9 as a user runs it: the task's program pours
// most of the tea into the cup in at least 9 of 10 trials, at least 8 of 10 with one disturbance a trial, and each
// program a VLM might write instead (tests/data/programs/pour_tea/) at least 8 of 10 (issue 22, items 3 and 4).
// Label `long`: 40 closed-loop trials with 40 free spheres each, many minutes on the 2-core VM (figures in
// docs/benchmarks.md, section Tasks).
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli.hpp"

namespace rekep::app {
namespace {

namespace fs = std::filesystem;
using PourTeaEval = vlm::testing::CliTest;
const auto read = vlm::testing::read_file;

int successes(const fs::path& out) {
  return nlohmann::json::parse(read(out / "results.json"))["successes"].get<int>();
}

TEST_F(PourTeaEval, TheTasksProgramPoursNineTimesInTen) {
  const fs::path out = dir / "plain";
  ASSERT_EQ(rekep("eval --task pour_tea --trials 10 --jobs 2 --out " + out.string()), 0) << read(dir / "stderr");
  EXPECT_GE(successes(out), 9) << read(dir / "stdout");
}

TEST_F(PourTeaEval, TheTasksProgramPoursEightTimesInTenDisturbed) {
  const fs::path out = dir / "disturbed";
  ASSERT_EQ(rekep("eval --task pour_tea --trials 10 --jobs 2 --disturb --out " + out.string()), 0) << read(dir / "stderr");
  EXPECT_GE(successes(out), 8) << read(dir / "stdout");
}

TEST_F(PourTeaEval, EachVariantProgramPoursEightTimesInTen) {
  const fs::path programs = fs::path(REKEP_TEST_DATA) / "programs" / "pour_tea";
  int variants = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(programs)) {
    if (e.path().extension() != ".md") continue;
    ++variants;
    const std::string name = e.path().stem().string(), out = (dir / name).string();
    ASSERT_EQ(rekep("eval --task pour_tea --trials 10 --jobs 2 --program " + e.path().string() + " --out " + out), 0)
        << name << ": " << read(dir / "stderr");
    EXPECT_GE(successes(out), 8) << name << ":\n" << read(dir / "stdout");
  }
  EXPECT_GE(variants, 2) << "no variant programs in " << programs;
}

}  // namespace
}  // namespace rekep::app
