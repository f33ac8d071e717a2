// A task folder copied into a temporary folder with its task.yaml's text passed through an edit, for the loader's
// error tests; removed when it goes out of scope.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>

namespace rekep::sim::testing {

struct EditedTask {
  explicit EditedTask(std::filesystem::path d) : dir(std::move(d)) {}
  EditedTask(const EditedTask&) = delete;
  EditedTask& operator=(const EditedTask&) = delete;
  ~EditedTask() { std::filesystem::remove_all(dir); }
  operator const std::filesystem::path&() const { return dir; }
  const std::filesystem::path dir;
};

// The copy of `task` (its scene.xml and task.yaml), named after `name` and the process.
inline EditedTask edited_task(const std::filesystem::path& task, const std::string& name,
                              const std::function<std::string(std::string)>& edit) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("rekep_task_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::copy_file(task / "scene.xml", dir / "scene.xml", fs::copy_options::overwrite_existing);
  std::ifstream in(task / "task.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(dir / "task.yaml") << edit(text);
  return EditedTask(dir);
}

}  // namespace rekep::sim::testing
