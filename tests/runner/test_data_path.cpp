// runner/data_path.hpp: tasks found through REKEP_DATA_DIR, else the source tree of a build tree; clear errors.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>

#include "runner/data_path.hpp"

namespace fs = std::filesystem;
using rekep::runner::data_roots;
using rekep::runner::resolve_task_dir;

namespace {

// Sets REKEP_DATA_DIR for one test and restores the environment after it.
class DataDir : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const char* v = std::getenv("REKEP_DATA_DIR")) saved_ = v;
    root_ = fs::temp_directory_path() / ("rekep_test_data_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_ / "tasks" / "mine");
    std::ofstream(root_ / "tasks" / "mine" / "task.yaml") << "name: mine\n";
  }
  void TearDown() override {
    if (saved_)
      setenv("REKEP_DATA_DIR", saved_->c_str(), 1);
    else
      unsetenv("REKEP_DATA_DIR");
    fs::remove_all(root_);
  }
  fs::path root_;
  std::optional<std::string> saved_;
};

}  // namespace

TEST_F(DataDir, TheEnvironmentVariableComesFirst) {
  setenv("REKEP_DATA_DIR", root_.c_str(), 1);
  ASSERT_FALSE(data_roots().empty());
  EXPECT_EQ(data_roots().front(), root_);
  EXPECT_EQ(data_roots().back(), fs::path(REKEP_SOURCE_DIR));
  EXPECT_EQ(resolve_task_dir("mine"), root_ / "tasks" / "mine");
  // A task it does not hold is still found further down the list: the source tree's pen.
  EXPECT_EQ(resolve_task_dir("pen"), fs::path(REKEP_SOURCE_DIR) / "tasks" / "pen");
}

TEST_F(DataDir, WithoutItTheSourceTreeOfThisBuild) {
  unsetenv("REKEP_DATA_DIR");
  // The test executable does not lie in <prefix>/bin: no installed share folder is searched.
  EXPECT_EQ(data_roots(), std::vector<fs::path>{fs::path(REKEP_SOURCE_DIR)});
  EXPECT_EQ(resolve_task_dir("pen"), fs::path(REKEP_SOURCE_DIR) / "tasks" / "pen");
  EXPECT_THROW(resolve_task_dir("mine"), std::invalid_argument);
}

TEST_F(DataDir, AFolderHoldingTaskYamlIsTakenAsIs) {
  unsetenv("REKEP_DATA_DIR");
  const fs::path dir = root_ / "tasks" / "mine";
  EXPECT_EQ(resolve_task_dir(dir.string()), dir);
}

TEST_F(DataDir, AnUnknownTaskListsEveryPlaceSearched) {
  setenv("REKEP_DATA_DIR", root_.c_str(), 1);
  try {
    resolve_task_dir("nope");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("task 'nope' not found"), std::string::npos) << m;
    EXPECT_NE(m.find((root_ / "tasks" / "nope" / "task.yaml").string()), std::string::npos) << m;
    EXPECT_NE(m.find((fs::path(REKEP_SOURCE_DIR) / "tasks" / "nope" / "task.yaml").string()), std::string::npos) << m;
    EXPECT_NE(m.find("REKEP_DATA_DIR"), std::string::npos) << m;
  }
  EXPECT_THROW(resolve_task_dir(""), std::invalid_argument);
}
