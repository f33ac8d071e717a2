// The release descent in a whole run (main.release_descent): the two-stage variant program lets go of the pen
// 16 cm above the holder's rim; the loop lowers it into the holder first, so it ends upright. Without the
// descent this seed ends with the pen leaning 19° from vertical (docs/benchmarks.md). One trial: seconds.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli.hpp"

namespace rekep::app {
namespace {

namespace fs = std::filesystem;
using ReleaseCli = vlm::testing::CliTest;
const auto read = vlm::testing::read_file;

TEST_F(ReleaseCli, TwoStageProgramLowersThePenIntoTheHolderBeforeLettingGo) {
  const std::string program = std::string(REKEP_TEST_DATA) + "/programs/pen/two_stages.md",
                    out = (dir / "run").string();
  ASSERT_EQ(rekep("run --task pen --seed 0 --no-video --quiet --program " + program + " --out " + out), 0)
      << read(dir / "stderr");
  const nlohmann::json s = nlohmann::json::parse(read(fs::path(out) / "summary.json"));
  EXPECT_TRUE(s["success"].get<bool>()) << s.dump();
  int descents = 0;
  std::istringstream log(read(fs::path(out) / "log.jsonl"));
  for (std::string line; std::getline(log, line);) {
    const nlohmann::json e = nlohmann::json::parse(line);
    if (e.value("event", "") != "release_descent") continue;
    ++descents;
    EXPECT_EQ(e["stage"], 2);
    EXPECT_GT(e["descent"].get<double>(), 0.15) << e.dump();  // from 16 cm above the rim to just above the floor
  }
  EXPECT_EQ(descents, 1);
}

}  // namespace
}  // namespace rekep::app
