// The record of one closed-loop run: one JSON object a line per iteration (`log.jsonl`), and `summary.json` at
// the end. Keys are documented in docs/run-log.md.
#pragma once

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace rekep::agent {

struct Summary {
  bool success = false;             // the task's success criterion held at the end (set by the task's checker)
  bool completed = false;           // every stage of the program ran to its end
  std::string failure;              // why not completed ("" when completed)
  std::vector<int> stages_visited;  // 1-based stage numbers in the order entered (backtracks re-enter)
  int backtracks = 0;
  int iterations = 0;
  // Per stage (index stage − 1), its largest sub-goal constraint violation max(0, c) when it last ended (0: every
  // one held; +inf: one was not finite), NaN for a stage that never ended. Tells a criterion that the program's
  // constraints miss from a sub-goal the loop did not bring about.
  std::vector<double> subgoal_at_end;
  double wall_s = 0;           // s, wall-clock time of the run
  double sim_s = 0;            // s, environment time (simulated time in simulation)
  double planning_ms_p50 = 0;  // ms, per-iteration planning time (sub-goal + path solve), median
  double planning_ms_p95 = 0;  // ms, 95th percentile
  double peak_rss_mb = 0;      // MiB, the process's peak resident memory when the run ended (0: not measured)
  nlohmann::json tracking;     // the vision tracker's error report (PerceivedEnvironment::tracking_report), or null
  // Set by the runner of a simulated task: the task's name and instruction, the criterion's conditions as
  // measured at the end (each: name, kind, passed, measured {key: value}, message), and the recording (file
  // name in the run folder, its FourCC, the codec in words and why a fallback was needed); empty when not recorded.
  std::string task, instruction;
  nlohmann::json criterion = nlohmann::json::array();
  std::string video, video_codec, video_note;

  nlohmann::json to_json() const;
};

class RunLog {
 public:
  RunLog() = default;                       // discards everything (no folder)
  explicit RunLog(const std::string& dir);  // creates dir if needed; throws std::runtime_error naming it
  void append(const nlohmann::json& iteration);
  void write_summary(const Summary& s) const;
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  std::ofstream lines_;
};

}  // namespace rekep::agent
