// The stow_book task (tasks/stow_book) by `rekep eval` over seeds 0-9 as a user runs it, with its own program and
// with each program of tests/data/programs/stow_book (a VLM might write them instead). Label `long`: 30
// closed-loop trials, minutes on the 2-core VM (figures in docs/benchmarks.md, section Tasks).
// WORK IN PROGRESS (task.yaml's STATUS): it holds issue 22's targets, 9/10 for the task's program and 8/10 for each
// variant, not today's figures (8/10, and 5/10 and 2/10 for the variants on 2026-12-18), so both tests fail
// until the placing motion is fixed.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli.hpp"

namespace rekep::app {
namespace {

namespace fs = std::filesystem;
using StowBook = vlm::testing::CliTest;
const auto read = vlm::testing::read_file;

int successes(const std::string& out) {
  return nlohmann::json::parse(read(fs::path(out) / "results.json"))["successes"].get<int>();
}

TEST_F(StowBook, TheTasksProgramStowsTheBookNineTimesInTen) {
  const std::string out = (dir / "shipped").string();
  ASSERT_EQ(rekep("eval --task stow_book --trials 10 --jobs 2 --out " + out), 0) << read(dir / "stderr");
  EXPECT_GE(successes(out), 9) << read(dir / "stdout");
}

TEST_F(StowBook, EachVariantStowsTheBookEightTimesInTen) {
  const fs::path programs = fs::path(REKEP_TEST_DATA) / "programs" / "stow_book";
  int variants = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(programs)) {
    if (e.path().extension() != ".md") continue;
    ++variants;
    const std::string name = e.path().stem().string(), out = (dir / name).string();
    ASSERT_EQ(rekep("eval --task stow_book --trials 10 --jobs 2 --program " + e.path().string() + " --out " + out), 0)
        << name << ": " << read(dir / "stderr");
    EXPECT_GE(successes(out), 8) << name << ":\n" << read(dir / "stdout");
  }
  EXPECT_GE(variants, 2) << "no variant programs in " << programs;
}

}  // namespace
}  // namespace rekep::app
