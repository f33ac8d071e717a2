#include "runner/data_path.hpp"

#include <cstdlib>
#include <stdexcept>
#include <system_error>

#ifndef REKEP_SOURCE_DIR
#error "REKEP_SOURCE_DIR (the source tree, the last data root) is set by src/runner/CMakeLists.txt"
#endif

namespace fs = std::filesystem;

namespace rekep::runner {

std::vector<fs::path> data_roots() {
  std::vector<fs::path> roots;
  if (const char* env = std::getenv("REKEP_DATA_DIR"); env != nullptr && *env != '\0') roots.emplace_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec && exe.has_parent_path() && exe.parent_path().filename() == "bin")
    roots.push_back(exe.parent_path().parent_path() / "share" / "rekep");
  roots.emplace_back(REKEP_SOURCE_DIR);
  return roots;
}

fs::path find_data(const fs::path& relative, const std::string& what) {
  std::string tried;
  for (const fs::path& root : data_roots()) {
    const fs::path p = root / relative;
    if (fs::exists(p)) return p;
    tried += "\n  " + p.string();
  }
  throw std::invalid_argument(what + " not found; looked in (REKEP_DATA_DIR, <prefix>/share/rekep, the source tree):" +
                              tried);
}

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

}  // namespace rekep::runner
