#include "report/report.hpp"

#include <cctype>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "report/svg.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace rekep::report {
namespace {

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return {};
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string num(const json& v) {
  if (!v.is_number()) return escape(v.is_string() ? v.get<std::string>() : v.dump());
  std::ostringstream s;
  s.precision(4);
  s << v.get<double>();
  return s.str();
}

json read_json(const fs::path& p) {
  if (!fs::exists(p)) throw std::runtime_error(p.string() + ": missing");
  try {
    return json::parse(read_file(p));
  } catch (const json::exception& e) {
    throw std::runtime_error(p.string() + ": not JSON: " + e.what());
  }
}

std::string page(const std::string& title, const std::string& body) {
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + escape(title) +
         "</title><style>body{font-family:sans-serif;max-width:960px;margin:auto;padding:1em}"
         "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:2px 6px;text-align:left;vertical-align:top}"
         ".success{color:#060;font-weight:bold}.failure{color:#a00;font-weight:bold}tr.fail{background:#fee}"
         "pre{background:#f6f6f6;padding:8px;overflow:auto}img{max-width:100%}</style></head><body>\n<h1>" +
         escape(title) + "</h1>\n" + body + "</body></html>\n";
}

void write_text(const fs::path& out, const std::string& text) {
  std::ofstream f(out, std::ios::binary);
  if (!(f << text)) throw std::runtime_error(out.string() + ": cannot be written");
}

std::string section(const std::string& id, const std::string& title, const std::string& body) {
  return "<section id=\"" + id + "\"><h2>" + escape(title) + "</h2>\n" + body + "\n</section>\n";
}

std::string row(const std::string& key, const std::string& value_html) {
  return "<tr><th>" + escape(key) + "</th><td>" + value_html + "</td></tr>";
}

}  // namespace

std::string base64(const std::string& bytes) {
  static constexpr char kDigits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = unsigned(static_cast<unsigned char>(bytes[i])) << 16 |
                       unsigned(static_cast<unsigned char>(bytes[i + 1])) << 8 | static_cast<unsigned char>(bytes[i + 2]);
    out += {kDigits[v >> 18], kDigits[(v >> 12) & 63], kDigits[(v >> 6) & 63], kDigits[v & 63]};
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = unsigned(static_cast<unsigned char>(bytes[i])) << 16;
    out += {kDigits[v >> 18], kDigits[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == bytes.size()) {
    const unsigned v = unsigned(static_cast<unsigned char>(bytes[i])) << 16 | unsigned(static_cast<unsigned char>(bytes[i + 1])) << 8;
    out += {kDigits[v >> 18], kDigits[(v >> 12) & 63], kDigits[(v >> 6) & 63], '='};
  }
  return out;
}

RunFolder read_run_folder(const fs::path& dir) {
  RunFolder run;
  run.dir = dir;
  run.summary = read_json(dir / "summary.json");
  const fs::path log = dir / "log.jsonl";
  std::ifstream in(log);
  if (!in) throw std::runtime_error(log.string() + ": missing or unreadable");
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    try {
      run.log.push_back(json::parse(line));
    } catch (const json::exception& e) {
      throw std::runtime_error(log.string() + ":" + std::to_string(n) + ": not JSON: " + e.what());
    }
  }
  run.program = read_file(dir / "program.txt");
  run.overlay_png = read_file(dir / "overlay.png");
  return run;
}

std::string outcome_section(const RunFolder& run) {
  const json& s = run.summary;
  const bool success = s.value("success", false);
  std::string body = "<p class=\"instruction\">" + escape(s.value("instruction", std::string("(no instruction recorded)"))) +
                     "</p><p class=\"outcome " + (success ? "success" : "failure") + "\">" +
                     (success ? "Success" : "Failure") + " — task " + escape(s.value("task", std::string("?"))) + "</p>";
  const std::string failure = s.value("failure", std::string());
  if (!failure.empty()) body += "<p class=\"failure-reason\">" + escape(failure) + "</p>";
  body += "<table class=\"criterion\"><tr><th>condition</th><th>kind</th><th>passed</th><th>measured</th><th>message</th></tr>";
  for (const json& c : s.value("criterion", json::array())) {
    std::string measured;
    const json values = c.value("measured", json::object());  // items() of a temporary would dangle
    for (const auto& [key, value] : values.items())
      measured += escape(key) + " = " + num(value) + "<br>";
    body += "<tr class=\"" + std::string(c.value("passed", false) ? "pass" : "fail") + "\"><td>" +
            escape(c.value("name", std::string())) + "</td><td>" + escape(c.value("kind", std::string())) + "</td><td>" +
            (c.value("passed", false) ? "yes" : "no") + "</td><td>" + measured + "</td><td>" +
            escape(c.value("message", std::string())) + "</td></tr>";
  }
  return section("outcome", "Outcome", body + "</table>");
}

std::string numbers_section(const RunFolder& run) {
  const json& s = run.summary;
  std::string stages;
  for (const json& v : s.value("stages_visited", json::array())) stages += (stages.empty() ? "" : " → ") + num(v);
  std::string body = "<table>";
  body += row("completed", s.value("completed", false) ? "yes" : "no");
  body += row("stages visited", stages);
  for (const char* key : {"backtracks", "iterations", "wall_s", "sim_s", "planning_ms_p50", "planning_ms_p95"})
    body += row(key, num(s.value(key, json())));
  return section("numbers", "The run", body + "</table>");
}

std::string overlay_section(const RunFolder& run) {
  if (run.overlay_png.empty()) return section("overlay", "Keypoints", "<p>overlay.png is not in the run folder.</p>");
  return section("overlay", "Keypoints",
                 "<img alt=\"keypoint overlay\" src=\"data:image/png;base64," + base64(run.overlay_png) + "\">");
}

std::string program_section(const RunFolder& run) {
  if (run.program.empty()) return section("program", "Program", "<p>program.txt is not in the run folder.</p>");
  return section("program", "Program", "<pre>" + escape(run.program) + "</pre>");
}

std::string plots_section(const RunFolder& run) {
  Chart costs{"Solve costs of each plan (sub-goal and path; include the constraints' penalties)", "time (s)", "cost", {}, {}};
  Chart planning{"Planning time per iteration", "iteration", "ms", {{"planning", {}, false}}, {}};
  Chart stages{"Stage over time", "time (s)", "stage", {{"stage", {}, true}}, {}};
  for (const json& e : run.log) {
    const double t = e.value("time", 0.0);
    const std::string event = e.value("event", std::string());
    if (e.contains("stage")) stages.series[0].points.emplace_back(t, e["stage"].get<double>());
    if (event == "plan") {
      planning.series[0].points.emplace_back(e.value("iteration", 0.0), e.value("planning_ms", 0.0));
      const json arms = e.value("arms", json::array());
      for (std::size_t a = 0; a < arms.size(); ++a) {
        const std::string arm = arms.size() > 1 ? " (arm " + std::to_string(a) + ")" : "";
        if (costs.series.size() < 2 * (a + 1)) {
          costs.series.push_back({"sub-goal" + arm, {}, false});
          costs.series.push_back({"path" + arm, {}, false});
        }
        costs.series[2 * a].points.emplace_back(t, arms[a].value("subgoal_cost", 0.0));
        costs.series[2 * a + 1].points.emplace_back(t, arms[a].value("path_cost", 0.0));
      }
    } else if (event == "backtrack" || event == "stage_end" || event == "recheck") {
      const Marker m{t, event == "backtrack" ? "backtrack → " + num(e.value("to_stage", json())) : event};
      costs.markers.push_back(m);
      stages.markers.push_back(m);
    }
  }
  return section("plots", "Over time", svg_chart(costs) + "\n" + svg_chart(planning) + "\n" + svg_chart(stages));
}

std::string events_section(const RunFolder& run) {
  std::string body = "<table><tr><th>time (s)</th><th>event</th><th>stage</th><th>detail</th></tr>";
  for (const json& e : run.log) {
    const std::string event = e.value("event", std::string());
    if (event == "plan" || event.empty()) continue;
    std::string detail;
    for (const char* key : {"violation", "to_stage", "source", "notice"})
      if (e.contains(key)) detail += std::string(key) + " = " + num(e[key]) + " ";
    body += "<tr class=\"" + escape(event) + "\"><td>" + num(e.value("time", json())) + "</td><td>" + escape(event) +
            "</td><td>" + num(e.value("stage", json())) + "</td><td>" + detail + "</td></tr>";
  }
  return section("events", "Events", body + "</table>");
}

std::string video_section(const RunFolder& run) {
  const json video = run.summary.value("video", json());
  if (!video.is_object()) return section("video", "Video", "<p>Not recorded (the run had --no-video).</p>");
  const std::string file = video.value("file", std::string());
  const std::string type = fs::path(file).extension() == ".webm" ? "video/webm" : "video/mp4";
  return section("video", "Video",
                 "<video controls preload=\"metadata\" width=\"640\"><source src=\"" + escape(file) + "\" type=\"" +
                     type + "\">Your browser cannot play " + escape(file) + ".</video><p>" + escape(file) + ": " +
                     escape(video.value("note", std::string())) + "</p>");
}

std::string run_html(const RunFolder& run) {
  const std::string title = "rekep run: " + run.summary.value("task", std::string("?")) + " — " +
                            (run.summary.value("success", false) ? "success" : "failure");
  return page(title, outcome_section(run) + numbers_section(run) + overlay_section(run) + program_section(run) +
                         plots_section(run) + events_section(run) + video_section(run));
}

fs::path write_run_report(const fs::path& dir) {
  const std::string html = run_html(read_run_folder(dir));
  write_text(dir / "report.html", html);
  return dir / "report.html";
}

std::string failure_cause(const std::string& failure) {
  // A number starts at a digit (or a sign before one) that does not continue a name such as stage2.
  auto digit = [&](std::size_t i) { return i < failure.size() && std::isdigit(static_cast<unsigned char>(failure[i])); };
  auto in_name = [&](std::size_t i) {
    return i > 0 && (std::isalnum(static_cast<unsigned char>(failure[i - 1])) || failure[i - 1] == '_');
  };
  std::string cause;
  for (std::size_t i = 0; i < failure.size(); ++i) {
    const bool starts = !in_name(i) && (digit(i) || (failure[i] == '-' && digit(i + 1)));
    if (!starts) {
      cause += failure[i];
      continue;
    }
    cause += '#';
    while (digit(i + 1) || (i + 1 < failure.size() && (failure[i + 1] == '.' || failure[i + 1] == 'e' ||
                                                        (failure[i + 1] == '-' && failure[i] == 'e'))))
      ++i;
  }
  return cause;
}

std::string trials_section(const json& results, const fs::path& dir) {
  std::string body = "<table class=\"trials\"><tr><th>seed</th><th>outcome</th><th>failure</th><th>planning p50 (ms)"
                     "</th><th>planning p95 (ms)</th><th>wall (s)</th><th>report</th></tr>";
  for (const json& t : results.value("trials", json::array())) {
    const bool ok = t.value("success", false);
    const fs::path run = t.value("run", std::string());
    const fs::path rel = fs::absolute(run).lexically_relative(fs::absolute(dir));  // both relative to the cwd
    const std::string link = (rel.empty() ? run : rel).string() + "/report.html";
    const std::string failure = t.contains("error") ? "no summary: " + t.value("error", std::string())
                                                      : t.value("failure", std::string());
    body += "<tr class=\"" + std::string(ok ? "pass" : "fail") + "\"><td>" + num(t.value("seed", json())) +
            "</td><td>" + (ok ? "success" : "failure") + "</td><td>" + escape(failure) + "</td><td>" +
            num(t.value("planning_ms_p50", json())) + "</td><td>" + num(t.value("planning_ms_p95", json())) +
            "</td><td>" + num(t.value("wall_s", json())) + "</td><td><a href=\"" + escape(link) + "\">" +
            escape(link) + "</a></td></tr>";
  }
  return section("trials", "Trials", body + "</table>");
}

std::string failure_groups_section(const json& results) {
  std::map<std::string, std::vector<std::string>> groups;  // cause -> seeds
  for (const json& t : results.value("trials", json::array())) {
    if (t.value("success", false)) continue;
    const std::string cause = t.contains("error") ? "the trial wrote no summary (crashed or failed to start)"
                                                  : failure_cause(t.value("failure", std::string("(no failure text)")));
    groups[cause].push_back(num(t.value("seed", json())));
  }
  if (groups.empty()) return section("failures", "Failures by cause", "<p>No failure.</p>");
  std::string body = "<table><tr><th>cause</th><th>trials</th><th>seeds</th></tr>";
  for (const auto& [cause, seeds] : groups) {
    std::string list;
    for (const std::string& s : seeds) list += (list.empty() ? "" : ", ") + s;
    body += "<tr><td>" + escape(cause) + "</td><td>" + std::to_string(seeds.size()) + "</td><td>" + list + "</td></tr>";
  }
  return section("failures", "Failures by cause", body + "</table>");
}

std::string eval_html(const json& results, const fs::path& dir) {
  const json trials = results.value("trials", json::array());
  const std::string title = "rekep eval: " + results.value("task", std::string("?")) + " — " +
                            num(results.value("successes", json())) + " of " + std::to_string(trials.size()) +
                            " succeeded";
  return page(title, trials_section(results, dir) + failure_groups_section(results));
}

fs::path write_eval_report(const fs::path& dir) {
  const json results = read_json(dir / "results.json");
  write_text(dir / "report.html", eval_html(results, dir));
  return dir / "report.html";
}

fs::path write_report(const fs::path& dir) {
  return fs::exists(dir / "results.json") ? write_eval_report(dir) : write_run_report(dir);
}

}  // namespace rekep::report
