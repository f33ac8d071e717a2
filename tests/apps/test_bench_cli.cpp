// `rekep bench solve` and `rekep bench ik` as a user runs them: the real binary, its JSON read back.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "cli.hpp"

namespace rekep::app {
namespace {

using BenchCli = vlm::testing::CliTest;
const auto read = vlm::testing::read_file;

TEST_F(BenchCli, SeedSpreadHoldsTheDefaultSeedsSolve) {
  ASSERT_EQ(rekep("bench solve --repeat 1 --seeds 2 --json"), 0) << read(dir / "stderr");
  const nlohmann::json j = nlohmann::json::parse(read(dir / "stdout"));
  for (const char* stage : {"stage1", "stage2", "stage3"}) {
    SCOPED_TRACE(stage);
    const nlohmann::json& c = j.at(stage);
    const nlohmann::json& s = c.at("seeds");
    EXPECT_EQ(s.at("count"), 2);
    // Seed 0 is the default: the annealing is deterministic, so its objective is one end of the spread.
    const double objective = c.at("objective");
    EXPECT_TRUE(objective == s.at("objective_min").get<double>() || objective == s.at("objective_max").get<double>())
        << objective << " not in " << s.dump();
    EXPECT_LE(s.at("objective_min").get<double>(), s.at("objective_median").get<double>());
    EXPECT_LE(s.at("objective_median").get<double>(), s.at("objective_max").get<double>());
    EXPECT_LE(s.at("first_ms_min").get<double>(), s.at("first_ms_median").get<double>());
    EXPECT_LE(s.at("first_ms_median").get<double>(), s.at("first_ms_max").get<double>());
    EXPECT_EQ(s.at("infeasible"), 0);
  }
}

// The collision sums' AVX2 kernel changes no result: the scalar loop (--scalar-esdf) reaches the same objectives
// with the same evaluation counts, to the bit.
TEST_F(BenchCli, ScalarCollisionSumsSolveTheSame) {
  ASSERT_EQ(rekep("bench solve --repeat 1 --json"), 0) << read(dir / "stderr");
  const nlohmann::json fast = nlohmann::json::parse(read(dir / "stdout"));
  ASSERT_EQ(rekep("bench solve --repeat 1 --json --scalar-esdf"), 0) << read(dir / "stderr");
  const nlohmann::json scalar = nlohmann::json::parse(read(dir / "stdout"));
  for (const char* stage : {"stage1", "stage2", "stage3"}) {
    SCOPED_TRACE(stage);
    EXPECT_FALSE(scalar.at(stage).at("avx2_collision").get<bool>());
    for (const char* key : {"objective", "first_evals", "warm_evals", "path_first_evals"})
      EXPECT_EQ(fast.at(stage).at(key), scalar.at(stage).at(key)) << key;
  }
}

// `bench ik --config` solves with the file's IK settings: with the earlier heavy damping (error_damping 1,
// max_step 0.4 rad) the same poses take more iterations than with the defaults.
TEST_F(BenchCli, IkBenchTakesItsSettingsFromTheConfigFile) {
  std::ofstream(dir / "ik.yaml") << "ik:\n  error_damping: 1.0\n  max_step: 0.4\n";
  ASSERT_EQ(rekep("bench ik --poses 200 --json"), 0) << read(dir / "stderr");
  const nlohmann::json defaults = nlohmann::json::parse(read(dir / "stdout"));
  ASSERT_EQ(rekep("bench ik --poses 200 --json --config " + (dir / "ik.yaml").string()), 0) << read(dir / "stderr");
  const nlohmann::json heavy = nlohmann::json::parse(read(dir / "stdout"));
  EXPECT_EQ(heavy.at("success_rate"), defaults.at("success_rate"));
  EXPECT_GT(heavy.at("mean_iterations").get<double>(), 1.2 * defaults.at("mean_iterations").get<double>());
}

TEST_F(BenchCli, NegativeSeedCountIsRefused) {
  EXPECT_NE(rekep("bench solve --seeds -1"), 0);
  EXPECT_NE(read(dir / "stderr").find("--seeds"), std::string::npos) << read(dir / "stderr");
}

}  // namespace
}  // namespace rekep::app
