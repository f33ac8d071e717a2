// `rekep config --task` as a user runs it: the real binary, its YAML read back with yaml-cpp.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <fstream>

#include "cli.hpp"

namespace rekep::app {
namespace {

using ConfigCli = vlm::testing::CliTest;
const auto read = vlm::testing::read_file;

double path_step(const std::string& yaml) {
  return YAML::Load(yaml)["path_solver"]["opt_pos_step_size"].as<double>();
}

TEST_F(ConfigCli, TaskSectionOverDefaultsThenUserFile) {
  ASSERT_EQ(rekep("config --dump"), 0) << read(dir / "stderr");
  EXPECT_DOUBLE_EQ(path_step(read(dir / "stdout")), 0.20);  // the reference's default
  // The pen task's config section asks for denser path control poses (tasks/pen/task.yaml).
  ASSERT_EQ(rekep("config --task pen --dump"), 0) << read(dir / "stderr");
  const YAML::Node pen = YAML::Load(read(dir / "stdout"));
  EXPECT_DOUBLE_EQ(pen["path_solver"]["opt_pos_step_size"].as<double>(), 0.12);
  EXPECT_DOUBLE_EQ(pen["path_solver"]["opt_rot_step_size"].as<double>(), 0.45);
  // --config goes over the task's section, key by key.
  {
    std::ofstream f(dir / "user.yaml");
    f << "path_solver:\n  opt_pos_step_size: 0.3\n";
  }
  ASSERT_EQ(rekep("config --task pen --config " + (dir / "user.yaml").string() + " --dump"), 0)
      << read(dir / "stderr");
  const YAML::Node both = YAML::Load(read(dir / "stdout"));
  EXPECT_DOUBLE_EQ(both["path_solver"]["opt_pos_step_size"].as<double>(), 0.3);
  EXPECT_DOUBLE_EQ(both["path_solver"]["opt_rot_step_size"].as<double>(), 0.45);
}

TEST_F(ConfigCli, UnknownTaskNamesItAndFails) {
  EXPECT_NE(rekep("config --task no_such_task --dump"), 0);
  EXPECT_NE(read(dir / "stderr").find("no_such_task"), std::string::npos) << read(dir / "stderr");
  EXPECT_EQ(read(dir / "stdout"), "");
}

}  // namespace
}  // namespace rekep::app
