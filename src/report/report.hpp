// report.html of a run folder: one static page that works offline (no CDN; images inline, the video by a
// relative link), built from the folder's files alone. Sections: the outcome with the criterion's measured
// values against its limits, the video and a strip of stills at the stage boundaries, the run's numbers, the
// keypoint overlay, the program with each constraint's value at the start and end of each stage visit, plots
// over time (inline SVG: sub-goal and path constraint values, solve costs, planning time, stages and
// backtracks), and the events. One small inline script reports whether the video loaded (its duration, or why
// not) into the page; everything else needs no script (docs/run-log.md says why).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rekep::report {

// What a run folder holds (docs/run-log.md). summary.json and log.jsonl are required; the rest may be missing
// (left empty) and the page says so.
struct RunFolder {
  std::filesystem::path dir;
  nlohmann::json summary;
  std::vector<nlohmann::json> log;  // log.jsonl, one object a line
  std::string program;              // program.txt
  std::string overlay_png;          // overlay.png's bytes
  struct Still {
    std::string file, at;  // path in the folder (frames/<n>.jpg), where in the run ("stage 2", "end")
    double time = 0;       // s, environment time
    std::string jpeg;      // its bytes; empty when the file is missing
  };
  std::vector<Still> stills;  // frames/frames.jsonl's lines, in order (none when it is missing)
};

// Throws std::runtime_error naming the file (and line) that is missing or not JSON.
RunFolder read_run_folder(const std::filesystem::path& dir);

// The sections, one function each; run_html puts them in one page.
std::string outcome_section(const RunFolder& run);
std::string numbers_section(const RunFolder& run);
std::string overlay_section(const RunFolder& run);
std::string program_section(const RunFolder& run);
std::string frames_section(const RunFolder& run);
std::string plots_section(const RunFolder& run);
std::string events_section(const RunFolder& run);
std::string video_section(const RunFolder& run);
std::string run_html(const RunFolder& run);

// Reads `dir` and writes dir/report.html; returns its path. Throws std::runtime_error naming what failed.
std::filesystem::path write_run_report(const std::filesystem::path& dir);

// report.html of a `rekep eval` folder from its results.json: the table of trials (seed, outcome, failure,
// planning p50/p95, wall time) linking each trial's report.html, a histogram of the planning time of every
// iteration of every trial (from the trials' log.jsonl), and the failures grouped by cause (the failure text
// with its numbers replaced by '#', so trials that failed the same way fall together).
std::string trials_section(const nlohmann::json& results, const std::filesystem::path& dir);
// The trials' failures grouped by cause; a trial's "label" (else its seed) lists it.
std::string failure_groups_section(const std::vector<nlohmann::json>& trials);
std::string failure_cause(const std::string& failure);
std::string eval_html(const nlohmann::json& results, const std::filesystem::path& dir);
// Reads dir/results.json and writes dir/report.html; throws std::runtime_error naming what failed.
std::filesystem::path write_eval_report(const std::filesystem::path& dir);

// report.html of a `rekep eval --suite` folder from its suite.json: a row a task (successes plain and
// disturbed, each linking its eval report <task>/<plain|disturbed>/report.html), the planning-time histogram
// over every trial, and the failures of every task grouped by cause.
std::string suite_html(const nlohmann::json& suite, const std::filesystem::path& dir);
std::filesystem::path write_suite_report(const std::filesystem::path& dir);

// The folder of a trial record's run (its "run" key) as seen from the eval folder `dir`: dir/<its name> when
// that holds the trial (an eval folder moved or read from another working directory), else as recorded.
std::filesystem::path trial_folder(const nlohmann::json& trial, const std::filesystem::path& dir);

// write_suite_report when `dir` holds suite.json, write_eval_report when results.json, write_run_report
// otherwise (`rekep report DIR`).
std::filesystem::path write_report(const std::filesystem::path& dir);

std::string base64(const std::string& bytes);

}  // namespace rekep::report
