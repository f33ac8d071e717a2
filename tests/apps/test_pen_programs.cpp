// Programs a VLM might write for the pen task instead of tasks/pen/program.md (tests/data/programs/pen/: another
// grasp end, other "upright" formulas, two stages, other drop heights), each run by `rekep eval` over seeds 0-9
// as a user runs it: at least 8 of 10 trials put the pen upright in the holder (issue 22, item 4). Label `long`:
// 30 closed-loop trials, minutes on the 2-core VM (figures in docs/benchmarks.md).
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli.hpp"

namespace rekep::app {
namespace {

namespace fs = std::filesystem;
using PenPrograms = vlm::testing::CliTest;
const auto read = vlm::testing::read_file;

TEST_F(PenPrograms, EachVariantPutsThePenInTheHolderEightTimesInTen) {
  const fs::path programs = fs::path(REKEP_TEST_DATA) / "programs" / "pen";
  int variants = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(programs)) {
    if (e.path().extension() != ".md") continue;
    ++variants;
    const std::string name = e.path().stem().string(), out = (dir / name).string();
    ASSERT_EQ(rekep("eval --task pen --trials 10 --jobs 2 --program " + e.path().string() + " --out " + out), 0)
        << name << ": " << read(dir / "stderr");
    const nlohmann::json r = nlohmann::json::parse(read(fs::path(out) / "results.json"));
    EXPECT_GE(r["successes"].get<int>(), 8) << name << ":\n" << read(dir / "stdout");
  }
  EXPECT_GE(variants, 2) << "no variant programs in " << programs;
}

}  // namespace
}  // namespace rekep::app
