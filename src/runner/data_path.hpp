// Where a run finds the project's data (tasks/<name>/task.yaml, configs/*.yaml) at run time: one lookup for
// the command line, the tests and the Python module, in this order (the first root holding the file wins):
//   1. $REKEP_DATA_DIR, when set (a folder laid out as the source tree: tasks/, configs/);
//   2. <prefix>/share/rekep, when the running executable is <prefix>/bin/... (an installed build);
//   3. the source tree this build was configured from (a build tree; the last fallback).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace rekep::runner {

// The data roots in search order (those of 1–3 that apply; a root may not exist).
std::vector<std::filesystem::path> data_roots();

// root / relative for the first data root where that file or folder exists. Throws std::invalid_argument
// naming `what` and every path tried.
std::filesystem::path find_data(const std::filesystem::path& relative, const std::string& what);

// The folder of a task: `task` itself when it is a folder holding task.yaml, else tasks/<task> of the first data
// root holding tasks/<task>/task.yaml. Throws std::invalid_argument listing the places searched.
std::filesystem::path resolve_task_dir(const std::string& task);

}  // namespace rekep::runner
