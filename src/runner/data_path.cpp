#include "runner/data_path.hpp"

#include <set>
#include <stdexcept>

namespace fs = std::filesystem;

namespace rekep::runner {

fs::path resolve_task_dir(const std::string& task) {
  if (task.empty()) throw std::invalid_argument("no task given (a task name under tasks/, or a task folder)");
  if (fs::is_directory(task) && fs::exists(fs::path(task) / "task.yaml")) return task;
  try {
    return find_data(fs::path("tasks") / task / "task.yaml", "task '" + task + "'").parent_path();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(e.what()) +
                                "\n(give a task name, or the path of a folder holding task.yaml)");
  }
}

std::vector<std::string> task_names() {
  std::set<std::string> names;
  for (const fs::path& root : data_roots()) {
    std::error_code ec;  // a root may not exist, or not hold tasks/
    for (const fs::directory_entry& e : fs::directory_iterator(root / "tasks", ec))
      if (fs::exists(e.path() / "task.yaml")) names.insert(e.path().filename().string());
  }
  return {names.begin(), names.end()};
}

}  // namespace rekep::runner
