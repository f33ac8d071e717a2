// One closed-loop run of a task in simulation: what `rekep run` does, and what `rekep eval` runs per trial.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "agent/run_log.hpp"

namespace rekep::app {

struct TrialRequest {
  std::string task = "pen";          // a name under the project's tasks/ folder, or a path to a task folder
  std::string program;               // answer .md/.txt or a cached folder; empty = the task's cached program
  std::string config_file;           // YAML over the defaults; empty = defaults
  std::optional<std::uint64_t> seed; // object poses drawn from the task's ranges; none = the scene's poses
  bool disturb = false;              // apply the task's disturbances
  int disturb_stage = 0;             // with disturb: only the disturbances of this stage (0 = all)
  std::string out;                   // run folder (log.jsonl, summary.json, config.yaml, overlay.png, video.mp4)
  bool video = false;
  bool quiet = false;                // no progress on stderr
};

// Runs it, writes the run folder, returns the summary (success from the task's criterion).
agent::Summary run_trial(const TrialRequest& r);

// The task folder for a name or path; throws std::invalid_argument listing where it looked.
std::string resolve_task_dir(const std::string& task);

}  // namespace rekep::app
