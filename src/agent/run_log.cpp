#include "agent/run_log.hpp"

#include <cmath>
#include <filesystem>
#include <stdexcept>

namespace rekep::agent {

nlohmann::json Summary::to_json() const {
  nlohmann::json j = {{"success", success},
                      {"completed", completed},
                      {"failure", failure},
                      {"stages_visited", stages_visited},
                      {"backtracks", backtracks},
                      {"iterations", iterations},
                      {"wall_s", wall_s},
                      {"sim_s", sim_s},
                      {"planning_ms_p50", planning_ms_p50},
                      {"planning_ms_p95", planning_ms_p95},
                      {"task", task},
                      {"instruction", instruction},
                      {"criterion", criterion}};
  nlohmann::json ends = nlohmann::json::array();  // JSON has no NaN or infinity: null and "non-finite"
  for (double v : subgoal_at_end)
    ends.push_back(std::isnan(v) ? nlohmann::json() : std::isinf(v) ? nlohmann::json("non-finite") : nlohmann::json(v));
  j["subgoal_at_end"] = ends;
  if (peak_rss_mb > 0) j["peak_rss_mb"] = peak_rss_mb;
  if (!video.empty()) j["video"] = {{"file", video}, {"codec", video_codec}, {"note", video_note}};
  if (!tracking.is_null()) j["tracking"] = tracking;
  return j;
}

RunLog::RunLog(const std::string& dir) : dir_(dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("run folder '" + dir + "' cannot be created: " + ec.message());
  lines_.open(dir + "/log.jsonl");
  if (!lines_) throw std::runtime_error("run log '" + dir + "/log.jsonl' cannot be written");
}

void RunLog::append(const nlohmann::json& iteration) {
  if (!lines_.is_open()) return;
  lines_ << iteration.dump() << "\n";
  lines_.flush();
}

void RunLog::write_summary(const Summary& s) const {
  if (dir_.empty()) return;
  std::ofstream out(dir_ + "/summary.json");
  if (!out) throw std::runtime_error("summary '" + dir_ + "/summary.json' cannot be written");
  out << s.to_json().dump(2) << "\n";
}

}  // namespace rekep::agent
