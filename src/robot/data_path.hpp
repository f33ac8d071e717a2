// Where the project's data (models/, tasks/, configs/, prompts/) is found at run time: one lookup for the robot
// models, the runner's tasks and configs, the command line, the tests and the Python module. Roots in search
// order (the first root holding the file wins):
//   1. $REKEP_DATA_DIR, when set (a folder laid out as the source tree: models/, tasks/, configs/);
//   2. roots added by the embedding program (add_data_root; the Python module adds <its prefix>/share/rekep);
//   3. <prefix>/share/rekep, when the running executable is <prefix>/bin/... (an installed build);
//   4. the source tree this build was configured from (a build tree; the last fallback, never needed by an
//      installed build).
// The robot part is the lowest that reads data files, so the lookup lives here; runner/data_path.hpp adds tasks.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace rekep::robot {

// The data roots in search order (those of 1–4 that apply; a root may not exist).
std::vector<std::filesystem::path> data_roots();

// Adds a root searched after $REKEP_DATA_DIR and before the executable's prefix (process-wide; a root already
// added is not added twice). For programs whose executable does not lie in <prefix>/bin (Python, plugins).
void add_data_root(const std::filesystem::path& root);

// root / relative for the first data root where that file or folder exists. Throws std::invalid_argument
// naming `what` and every path tried.
std::filesystem::path find_data(const std::filesystem::path& relative, const std::string& what);

}  // namespace rekep::robot
