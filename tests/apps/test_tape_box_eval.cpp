// The tape-box task (tasks/tape_box, paper A.4.1) by `rekep eval` over seeds 0-9 as a user runs it, with the task's
// own program: at least 9 of 10 trials lay the tape along the seam, at least 8 of 10 with one human-like
// disturbance a trial (--disturb). Label `long`: 20 closed-loop trials, minutes on the 2-core VM (figures in
// docs/benchmarks.md). The variant programs of tests/data/programs/tape_box are run by the programs test.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli.hpp"

namespace rekep::app {
namespace {

namespace fs = std::filesystem;
using TapeBoxEval = vlm::testing::CliTest;
const auto read = vlm::testing::read_file;

int successes(const fs::path& out) {
  return nlohmann::json::parse(read(out / "results.json"))["successes"].get<int>();
}

TEST_F(TapeBoxEval, LaysTheTapeAlongTheSeamNineTimesInTen) {
  const fs::path out = dir / "plain";
  ASSERT_EQ(rekep("eval --task tape_box --trials 10 --jobs 2 --out " + out.string()), 0) << read(dir / "stderr");
  EXPECT_GE(successes(out), 9) << read(dir / "stdout");
}

TEST_F(TapeBoxEval, LaysTheTapeAlongTheSeamEightTimesInTenWhenDisturbed) {
  const fs::path out = dir / "disturbed";
  ASSERT_EQ(rekep("eval --task tape_box --trials 10 --jobs 2 --disturb --out " + out.string()), 0) << read(dir / "stderr");
  EXPECT_GE(successes(out), 8) << read(dir / "stdout");
}

}  // namespace
}  // namespace rekep::app
