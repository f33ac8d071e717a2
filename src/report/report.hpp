// report.html of a run folder: one static page that works offline (no script, no CDN; images inline, the video
// by a relative link), built from the folder's files alone. Sections: the outcome with the criterion's measured
// values, the run's numbers, the keypoint overlay, the program, plots over time (inline SVG: solve costs,
// planning time, stages and backtracks), the events, and the video.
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
};

// Throws std::runtime_error naming the file (and line) that is missing or not JSON.
RunFolder read_run_folder(const std::filesystem::path& dir);

// The sections, one function each; run_html puts them in one page.
std::string outcome_section(const RunFolder& run);
std::string numbers_section(const RunFolder& run);
std::string overlay_section(const RunFolder& run);
std::string program_section(const RunFolder& run);
std::string plots_section(const RunFolder& run);
std::string events_section(const RunFolder& run);
std::string video_section(const RunFolder& run);
std::string run_html(const RunFolder& run);

// Reads `dir` and writes dir/report.html; returns its path. Throws std::runtime_error naming what failed.
std::filesystem::path write_run_report(const std::filesystem::path& dir);

// report.html of a `rekep eval` folder from its results.json: the table of trials (seed, outcome, failure,
// planning p50/p95, wall time) linking each trial's report.html, and the failures grouped by cause (the failure
// text with its numbers replaced by '#', so trials that failed the same way fall together).
std::string trials_section(const nlohmann::json& results, const std::filesystem::path& dir);
std::string failure_groups_section(const nlohmann::json& results);
std::string failure_cause(const std::string& failure);
std::string eval_html(const nlohmann::json& results, const std::filesystem::path& dir);
// Reads dir/results.json and writes dir/report.html; throws std::runtime_error naming what failed.
std::filesystem::path write_eval_report(const std::filesystem::path& dir);

// write_eval_report when `dir` holds results.json, write_run_report otherwise (`rekep report DIR`).
std::filesystem::path write_report(const std::filesystem::path& dir);

std::string base64(const std::string& bytes);

}  // namespace rekep::report
