#include "robot/data_path.hpp"

#include <algorithm>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <system_error>

#ifndef REKEP_SOURCE_DIR
#error "REKEP_SOURCE_DIR (the source tree, the last data root) is set by src/robot/CMakeLists.txt"
#endif

namespace fs = std::filesystem;

namespace rekep::robot {

namespace {
std::mutex added_mutex;
std::vector<fs::path>& added_roots() {
  static std::vector<fs::path> roots;
  return roots;
}
}  // namespace

void add_data_root(const fs::path& root) {
  const std::lock_guard<std::mutex> lock(added_mutex);
  std::vector<fs::path>& roots = added_roots();
  if (std::find(roots.begin(), roots.end(), root) == roots.end()) roots.push_back(root);
}

std::vector<fs::path> data_roots() {
  std::vector<fs::path> roots;
  if (const char* env = std::getenv("REKEP_DATA_DIR"); env != nullptr && *env != '\0') roots.emplace_back(env);
  {
    const std::lock_guard<std::mutex> lock(added_mutex);
    roots.insert(roots.end(), added_roots().begin(), added_roots().end());
  }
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
  throw std::invalid_argument(what +
                              " not found; looked in (REKEP_DATA_DIR, added roots, <prefix>/share/rekep, "
                              "the source tree):" +
                              tried);
}

}  // namespace rekep::robot
