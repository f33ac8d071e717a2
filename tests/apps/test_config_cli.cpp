// `rekep config --task` as a user runs it: the real binary, its YAML read back with yaml-cpp.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>

#include "cli.hpp"

namespace rekep::app {
namespace {

using ConfigCli = vlm::testing::CliTest;
const auto read = vlm::testing::read_file;

double path_step(const std::string& yaml) { return YAML::Load(yaml)["path_solver"]["opt_pos_step_size"].as<double>(); }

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
  ASSERT_EQ(rekep("config --task pen --config " + (dir / "user.yaml").string() + " --dump"), 0) << read(dir / "stderr");
  const YAML::Node both = YAML::Load(read(dir / "stdout"));
  EXPECT_DOUBLE_EQ(both["path_solver"]["opt_pos_step_size"].as<double>(), 0.3);
  EXPECT_DOUBLE_EQ(both["path_solver"]["opt_rot_step_size"].as<double>(), 0.45);
}

TEST_F(ConfigCli, UnknownTaskNamesItAndFails) {
  EXPECT_NE(rekep("config --task no_such_task --dump"), 0);
  EXPECT_NE(read(dir / "stderr").find("no_such_task"), std::string::npos) << read(dir / "stderr");
  EXPECT_EQ(read(dir / "stdout"), "");
}

TEST_F(ConfigCli, AnInstalledRekepFindsTasksInItsShareFolder) {
  // <prefix>/bin/rekep reads <prefix>/share/rekep/tasks/<name> (runner/data_path.hpp); REKEP_DATA_DIR comes first.
  namespace fs = std::filesystem;
  const fs::path prefix = dir / "prefix";
  fs::create_directories(prefix / "bin");
  fs::copy_file(REKEP_EXE, prefix / "bin" / "rekep");
  fs::create_directories(prefix / "share" / "rekep" / "tasks");
  fs::copy(fs::path(REKEP_SOURCE_DIR) / "tasks" / "pen", prefix / "share" / "rekep" / "tasks" / "installed_pen",
           fs::copy_options::recursive);
  const auto run = [&](const std::string& env, const std::string& task) {
    const std::string cmd = env + " " + (prefix / "bin" / "rekep").string() + " config --task " + task + " >" +
                            (dir / "stdout").string() + " 2>" + (dir / "stderr").string();
    const int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  };
  ASSERT_EQ(run("env -u REKEP_DATA_DIR", "installed_pen"), 0) << read(dir / "stderr");
  EXPECT_EQ(read(dir / "stdout"), "task installed_pen: valid configuration (--dump prints it)\n");
  // The build's own tasks stay reachable through the source tree, the last fallback.
  EXPECT_EQ(run("env -u REKEP_DATA_DIR", "pen"), 0) << read(dir / "stderr");
  // A name in none of them: the error lists the share folder among the places searched.
  EXPECT_NE(run("env REKEP_DATA_DIR=" + (dir / "data").string(), "no_such_task"), 0);
  const std::string err = read(dir / "stderr");
  EXPECT_NE(err.find((dir / "data" / "tasks" / "no_such_task").string()), std::string::npos) << err;
  EXPECT_NE(err.find((prefix / "share" / "rekep" / "tasks" / "no_such_task").string()), std::string::npos) << err;
}

}  // namespace
}  // namespace rekep::app
