// Where a run finds the project's data (tasks/<name>/task.yaml, configs/*.yaml) at run time: one lookup for
// the command line, the tests and the Python module, in this order (the first root holding the file wins):
//   $REKEP_DATA_DIR, roots added by the embedding program, <prefix>/share/rekep beside the executable's
//   <prefix>/bin, then the source tree (robot/data_path.hpp lists them).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "robot/data_path.hpp"

namespace rekep::runner {

// The data roots and the lookup: robot/data_path.hpp (the robot part reads models/ through it too).
using robot::add_data_root;
using robot::data_roots;
using robot::find_data;

// The folder of a task: `task` itself when it is a folder holding task.yaml, else tasks/<task> of the first data
// root holding tasks/<task>/task.yaml. Throws std::invalid_argument listing the places searched.
std::filesystem::path resolve_task_dir(const std::string& task);

// The names of the tasks under tasks/ of every data root (folders holding task.yaml; a name in an earlier root
// hides the same name in a later one), sorted: what `rekep eval --suite` runs.
std::vector<std::string> task_names();

}  // namespace rekep::runner
