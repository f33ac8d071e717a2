#include "report/report.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "math/statistics.hpp"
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
         "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:2px "
         "6px;text-align:left;vertical-align:top}"
         ".success{color:#060;font-weight:bold}.failure{color:#a00;font-weight:bold}tr.fail,td.fail{background:#fee}"
         "pre{background:#f6f6f6;padding:8px;overflow:auto}img{max-width:100%}.out{color:#a00;font-weight:bold}"
         ".strip{display:flex;flex-wrap:wrap;gap:6px}.strip figure{margin:0}.strip img{width:226px}"
         "figcaption{font-size:small}th.visit{background:#eef}</style></head><body>\n<h1>" +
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
                       unsigned(static_cast<unsigned char>(bytes[i + 1])) << 8 |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += {kDigits[v >> 18], kDigits[(v >> 12) & 63], kDigits[(v >> 6) & 63], kDigits[v & 63]};
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = unsigned(static_cast<unsigned char>(bytes[i])) << 16;
    out += {kDigits[v >> 18], kDigits[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == bytes.size()) {
    const unsigned v =
        unsigned(static_cast<unsigned char>(bytes[i])) << 16 | unsigned(static_cast<unsigned char>(bytes[i + 1])) << 8;
    out += {kDigits[v >> 18], kDigits[(v >> 12) & 63], kDigits[(v >> 6) & 63], '='};
  }
  return out;
}

namespace {

// One JSON object a line; throws naming the file and line that is not JSON.
std::vector<json> read_json_lines(std::istream& in, const fs::path& file) {
  std::vector<json> lines;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    try {
      lines.push_back(json::parse(line));
    } catch (const json::exception& e) {
      throw std::runtime_error(file.string() + ":" + std::to_string(n) + ": not JSON: " + e.what());
    }
  }
  return lines;
}

}  // namespace

RunFolder read_run_folder(const fs::path& dir) {
  RunFolder run;
  run.dir = dir;
  run.summary = read_json(dir / "summary.json");
  const fs::path log = dir / "log.jsonl";
  std::ifstream in(log);
  if (!in) throw std::runtime_error(log.string() + ": missing or unreadable");
  run.log = read_json_lines(in, log);
  run.program = read_file(dir / "program.txt");
  run.overlay_png = read_file(dir / "overlay.png");
  const fs::path index = dir / "frames" / "frames.jsonl";
  std::ifstream frames(index);
  for (const json& e : frames ? read_json_lines(frames, index) : std::vector<json>{}) {
    RunFolder::Still still{e.value("file", std::string()), e.value("at", std::string()), e.value("time", 0.0), {}};
    const fs::path file = still.file;
    const bool inside = file.is_relative() && std::find(file.begin(), file.end(), "..") == file.end();
    if (inside) still.jpeg = read_file(dir / file);  // only files of the folder are inlined
    run.stills.push_back(std::move(still));
  }
  return run;
}

std::string outcome_section(const RunFolder& run) {
  const json& s = run.summary;
  const bool success = s.value("success", false);
  std::string body =
      "<p class=\"instruction\">" + escape(s.value("instruction", std::string("(no instruction recorded)"))) +
      "</p><p class=\"outcome " + (success ? "success" : "failure") + "\">" + (success ? "Success" : "Failure") +
      " — task " + escape(s.value("task", std::string("?"))) + "</p>";
  const std::string failure = s.value("failure", std::string());
  if (!failure.empty()) body += "<p class=\"failure-reason\">" + escape(failure) + "</p>";
  body +=
      "<table class=\"criterion\"><tr><th>condition</th><th>kind</th><th>passed</th><th>measured (limit; "
      "outside it in red)</th><th>message</th></tr>";
  for (const json& c : s.value("criterion", json::array())) {
    std::string measured;
    const json values = c.value("measured", json::object());  // items() of a temporary would dangle
    const json limits = c.value("limits", json::object());
    for (const auto& [key, value] : values.items()) {
      const json limit = limits.value(key, json::object());
      const double v = value.is_number() ? value.get<double>() : NAN;
      const bool out = (limit.contains("min") && !(v >= limit["min"].get<double>())) ||
                       (limit.contains("max") && !(v <= limit["max"].get<double>()));
      std::string bound;
      if (limit.contains("min") && limit.contains("max"))
        bound = num(limit["min"]) + " to " + num(limit["max"]);
      else if (limit.contains("min"))
        bound = "min " + num(limit["min"]);
      else if (limit.contains("max"))
        bound = "max " + num(limit["max"]);
      measured += "<span class=\"" + std::string(out ? "out" : "in") + "\">" + escape(key) + " = " + num(value) +
                  (bound.empty() ? "" : " (" + bound + ")") + "</span><br>";
    }
    body += "<tr class=\"" + std::string(c.value("passed", false) ? "pass" : "fail") + "\"><td>" +
            escape(c.value("name", std::string())) + "</td><td>" + escape(c.value("kind", std::string())) +
            "</td><td>" + (c.value("passed", false) ? "yes" : "no") + "</td><td>" + measured + "</td><td>" +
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

namespace {

// One stay in a stage: the log lines with constraint values from entering it to its stage_end, a backtrack out
// of it, or the run's end.
struct Visit {
  int stage = 0;
  std::vector<const json*> lines;
  std::string ended;  // how it ended, in words
};

std::vector<Visit> stage_visits(const RunFolder& run) {
  std::vector<Visit> visits;
  bool open = false;
  for (const json& e : run.log) {
    if (!e.contains("constraints") || !e.contains("stage")) continue;
    const int stage = e["stage"].get<int>();
    if (!open || visits.back().stage != stage) {
      if (!visits.empty() && visits.back().ended.empty()) visits.back().ended = "left the stage";
      visits.push_back({stage, {}, ""});
    }
    open = true;
    visits.back().lines.push_back(&e);
    const std::string event = e.value("event", std::string());
    if (event == "stage_end") visits.back().ended = "stage ended";
    if (event == "backtrack") visits.back().ended = "backtracked to stage " + num(e.value("to_stage", json()));
    if (!visits.back().ended.empty()) open = false;
  }
  if (!visits.empty() && visits.back().ended.empty()) visits.back().ended = "the run ended in it";
  return visits;
}

// A value of the log's "constraints" (null: NaN in the run).
double constraint_value(const json& v) { return v.is_number() ? v.get<double>() : NAN; }

}  // namespace

std::string program_section(const RunFolder& run) {
  if (run.program.empty()) return section("program", "Program", "<p>program.txt is not in the run folder.</p>");
  std::string table;
  for (const Visit& v : stage_visits(run)) {
    const json& first = *v.lines.front();
    const json& last = *v.lines.back();
    table += "<tr><th class=\"visit\" colspan=\"4\">stage " + std::to_string(v.stage) + ", " +
             num(first.value("time", json())) + " s to " + num(last.value("time", json())) + " s: " + escape(v.ended) +
             "</th></tr>";
    for (const char* kind : {"subgoal", "path"}) {
      const json start = first["constraints"].value(kind, json::object()),
                 end = last["constraints"].value(kind, json::object());
      for (const auto& [name, value] : start.items())
        table += "<tr><td>" + std::string(kind == std::string("subgoal") ? "sub-goal" : "path") + "</td><td>" +
                 escape(name) + "</td><td>" + num(constraint_value(value)) + "</td><td>" +
                 num(constraint_value(end.value(name, json()))) + "</td></tr>";
    }
  }
  std::string body = "<pre>" + escape(run.program) + "</pre>";
  if (table.empty()) return section("program", "Program", body + "<p>The log has no constraint values.</p>");
  return section("program", "Program",
                 body +
                     "<h3>Constraint values at the start and end of each stage visit</h3><p>A constraint holds at "
                     "≤ 0. Sub-goal constraints are evaluated with the end-effector where the sub-goal puts it, "
                     "path constraints where it is; a stage's path constraint above main.constraint_tolerance "
                     "backtracks.</p><table class=\"constraints\"><tr><th>kind</th><th>constraint</th><th>at the "
                     "start</th><th>at the end</th></tr>" +
                     table + "</table>");
}

std::string frames_section(const RunFolder& run) {
  if (run.stills.empty())
    return section("frames", "At the stage boundaries", "<p>frames/frames.jsonl is not in the run folder.</p>");
  std::string body = "<div class=\"strip\">";
  int last_stage = 0;
  for (const RunFolder::Still& f : run.stills) {
    std::string caption = f.at;
    if (f.at.rfind("stage ", 0) == 0) {
      const int stage = std::atoi(f.at.c_str() + 6);
      caption = (stage < last_stage ? "back to " : "") + f.at + (stage < last_stage ? "" : " begins");
      last_stage = stage;
    }
    caption += ", " + num(f.time) + " s";
    body += "<figure>" +
            (f.jpeg.empty()
                 ? "<p>" + escape(f.file) + " is missing</p>"
                 : "<img alt=\"" + escape(caption) + "\" src=\"data:image/jpeg;base64," + base64(f.jpeg) + "\">") +
            "<figcaption>" + escape(caption) + "</figcaption></figure>";
  }
  return section("frames", "At the stage boundaries", body + "</div>");
}

std::string plots_section(const RunFolder& run) {
  Chart subgoal{"Sub-goal constraint values (end-effector where the sub-goal puts it)", "time (s)", "value", {}, {}};
  Chart path{"Path constraint values", "time (s)", "value", {}, {}};
  std::map<std::string, std::size_t> series_of;  // "subgoal/name" -> index into its chart's series
  for (const Visit& v : stage_visits(run)) {
    for (Chart* chart : {&subgoal, &path})  // a gap between visits
      for (Series& s : chart->series) s.points.emplace_back(v.lines.front()->value("time", 0.0), NAN);
    for (const json* e : v.lines)
      for (auto [kind, chart] : {std::pair{"subgoal", &subgoal}, std::pair{"path", &path}}) {
        const json values = (*e)["constraints"].value(kind, json::object());
        for (const auto& [name, value] : values.items()) {
          const auto [it, added] = series_of.try_emplace(std::string(kind) + "/" + name, chart->series.size());
          if (added) chart->series.push_back({name, {}, false});
          chart->series[it->second].points.emplace_back(e->value("time", 0.0), constraint_value(value));
        }
      }
  }
  Chart costs{"Solve costs of each plan (the solvers' objectives, penalties included)", "time (s)", "cost", {}, {}};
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
      for (Chart* c : {&subgoal, &path, &costs, &stages}) c->markers.push_back(m);
    }
  }
  return section("plots", "Over time",
                 svg_chart(subgoal) + "\n" + svg_chart(path) + "\n" + svg_chart(costs) + "\n" + svg_chart(planning) +
                     "\n" + svg_chart(stages));
}

std::string events_section(const RunFolder& run) {
  std::string body = "<table><tr><th>time (s)</th><th>event</th><th>stage</th><th>detail</th></tr>";
  for (const json& e : run.log) {
    const std::string event = e.value("event", std::string());
    if (event == "plan" || event.empty()) continue;
    std::string detail;
    for (const char* key : {"violation", "to_stage", "source", "notice", "reason"})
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
  // The one script of the page: it says in the page whether the browser loaded the video (its length and size,
  // or that it cannot play it), as data-state / data-duration on the element, which the headless-browser test
  // reads. Without it the page is the same less that line.
  static const std::string kVideoScript =
      "<script>(function(){var v=document.getElementById('run-video'),s=document.getElementById('video-status');"
      "function say(state,text){v.setAttribute('data-state',state);s.textContent=text;}"
      "function loaded(){v.setAttribute('data-duration',v.duration);say('playable','Loaded: '+v.duration.toFixed(1)+"
      "' s, '+v.videoWidth+' × '+v.videoHeight+' pixels.');}"
      "function failed(){say('error','This browser cannot play '+v.querySelector('source').getAttribute('src')+"
      "' (missing, or a codec it does not decode).');}"
      "v.addEventListener('loadedmetadata',loaded);v.querySelector('source').addEventListener('error',failed);"
      "if(v.readyState>=1)loaded();else if(v.networkState===3)failed();})();</script>";
  return section("video", "Video",
                 "<video id=\"run-video\" controls preload=\"auto\" width=\"640\"><source src=\"" + escape(file) +
                     "\" type=\"" + type + "\">Your browser cannot play " + escape(file) + ".</video><p>" +
                     escape(file) + ": " + escape(video.value("note", std::string())) +
                     "</p><p id=\"video-status\"></p>" + kVideoScript);
}

std::string run_html(const RunFolder& run) {
  const std::string title = "rekep run: " + run.summary.value("task", std::string("?")) + " — " +
                            (run.summary.value("success", false) ? "success" : "failure");
  return page(title, outcome_section(run) + video_section(run) + frames_section(run) + numbers_section(run) +
                         overlay_section(run) + program_section(run) + plots_section(run) + events_section(run));
}

fs::path write_run_report(const fs::path& dir) {
  const std::string html = run_html(read_run_folder(dir));
  write_text(dir / "report.html", html);
  return dir / "report.html";
}

std::string failure_cause(const std::string& failure) {
  // A number starts at a digit (or a sign before one) that does not continue a name such as stage2.
  auto digit = [&](std::size_t i) {
    return i < failure.size() && std::isdigit(static_cast<unsigned char>(failure[i]));
  };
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

fs::path trial_folder(const json& trial, const fs::path& dir) {
  const fs::path run = trial.value("run", std::string());
  if (!run.filename().empty() && fs::exists(dir / run.filename() / "summary.json")) return dir / run.filename();
  return run;
}

std::string trials_section(const json& results, const fs::path& dir) {
  std::string body =
      "<table class=\"trials\"><tr><th>seed</th><th>outcome</th><th>failure</th><th>planning p50 (ms)"
      "</th><th>planning p95 (ms)</th><th>wall (s)</th><th>report</th></tr>";
  for (const json& t : results.value("trials", json::array())) {
    const bool ok = t.value("success", false);
    const fs::path run = trial_folder(t, dir);
    const fs::path rel = fs::absolute(run).lexically_relative(fs::absolute(dir));  // both relative to the cwd
    const std::string link = (rel.empty() ? run : rel).string() + "/report.html";
    const std::string failure =
        t.contains("error") ? "no summary: " + t.value("error", std::string()) : t.value("failure", std::string());
    body += "<tr class=\"" + std::string(ok ? "pass" : "fail") + "\"><td>" + num(t.value("seed", json())) +
            "</td><td>" + (ok ? "success" : "failure") + "</td><td>" + escape(failure) + "</td><td>" +
            num(t.value("planning_ms_p50", json())) + "</td><td>" + num(t.value("planning_ms_p95", json())) +
            "</td><td>" + num(t.value("wall_s", json())) + "</td><td><a href=\"" + escape(link) + "\">" + escape(link) +
            "</a></td></tr>";
  }
  return section("trials", "Trials", body + "</table>");
}

namespace {

// The planning time (ms) of every "plan" line of a run folder's log.jsonl; false when it has no log. A line
// that is not JSON is passed over (the run page names it; this is a summary of many).
bool read_planning_times(const fs::path& run, std::vector<double>& out) {
  std::ifstream in(run / "log.jsonl");
  if (!in) return false;
  for (std::string line; std::getline(in, line);) {
    const json e = json::parse(line, nullptr, false);
    if (e.is_object() && e.value("event", std::string()) == "plan" && e.contains("planning_ms") &&
        e["planning_ms"].is_number())
      out.push_back(e["planning_ms"].get<double>());
  }
  return true;
}

// The trials of an eval's results.json, each with "folder": its run folder as seen from `dir` (trial_folder).
std::vector<json> trials_in(const json& results, const fs::path& dir, const std::string& label) {
  std::vector<json> trials;
  for (json t : results.value("trials", json::array())) {
    t["folder"] = trial_folder(t, dir).string();
    t["label"] = label + num(t.value("seed", json()));
    trials.push_back(std::move(t));
  }
  return trials;
}

std::string planning_histogram(const std::vector<json>& trials) {
  Histogram h{"Planning time per iteration, every trial", "planning time (ms)", {}, 30};
  int found = 0;
  for (const json& t : trials) found += read_planning_times(t.value("folder", std::string()), h.values);
  const std::string missing = found < static_cast<int>(trials.size())
                                  ? " (" + std::to_string(trials.size() - found) + " trials' log.jsonl not found)"
                                  : "";
  return section("planning", "Planning time",
                 svg_histogram(h) + "<p>" + std::to_string(h.values.size()) + " iterations of " +
                     std::to_string(found) + " trials" + missing + ".</p>");
}

}  // namespace

std::string failure_groups_section(const std::vector<json>& trials) {
  std::map<std::string, std::vector<std::string>> groups;  // cause -> trials
  for (const json& t : trials) {
    if (t.value("success", false)) continue;
    const std::string cause = t.contains("error") ? "the trial wrote no summary (crashed or failed to start)"
                                                  : failure_cause(t.value("failure", std::string("(no failure text)")));
    groups[cause].push_back(t.contains("label") ? t["label"].get<std::string>() : num(t.value("seed", json())));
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
  const std::vector<json> listed = trials_in(results, dir, "");
  return page(title, trials_section(results, dir) + planning_histogram(listed) + failure_groups_section(listed));
}

fs::path write_eval_report(const fs::path& dir) {
  const json results = read_json(dir / "results.json");
  write_text(dir / "report.html", eval_html(results, dir));
  return dir / "report.html";
}

std::string suite_html(const json& suite, const fs::path& dir) {
  const json results = suite.value("results", json::array());  // by_task points into it
  std::map<std::string, std::map<bool, const json*>> by_task;
  for (const json& r : results) by_task[r.value("task", std::string("?"))][r.value("disturb", false)] = &r;
  std::vector<json> all;
  int ok = 0, n = 0;
  std::string body =
      "<table class=\"suite\"><tr><th>task</th><th>plain</th><th>disturbed</th><th>planning p95, "
      "median of the trials (ms)</th><th>wall, median (s)</th></tr>";
  for (const auto& [task, modes] : by_task) {
    std::vector<double> p95, wall;
    body += "<tr><td>" + escape(task) + "</td>";
    for (bool disturb : {false, true}) {
      const auto it = modes.find(disturb);
      if (it == modes.end()) {
        body += "<td>-</td>";
        continue;
      }
      const json& r = *it->second;
      const std::string setting = disturb ? "disturbed" : "plain";
      const json trials = r.value("trials", json::array());
      const int successes = r.value("successes", 0);
      ok += successes;
      n += static_cast<int>(trials.size());
      for (const json& t : trials) {
        if (t.contains("planning_ms_p95") && t["planning_ms_p95"].is_number()) p95.push_back(t["planning_ms_p95"]);
        if (t.contains("wall_s") && t["wall_s"].is_number()) wall.push_back(t["wall_s"]);
      }
      const std::vector<json> listed = trials_in(r, dir / task / setting, task + " " + setting + " ");
      all.insert(all.end(), listed.begin(), listed.end());
      const std::string link = task + "/" + setting + "/report.html";
      body += "<td class=\"" + std::string(successes == static_cast<int>(trials.size()) ? "pass" : "fail") +
              "\"><a href=\"" + escape(link) + "\">" + std::to_string(successes) + "/" + std::to_string(trials.size()) +
              "</a></td>";
    }
    auto median = [](const std::vector<double>& v) {
      return v.empty() ? json() : json(math::median(v));
    };  // as the CLI's table
    body += "<td>" + num(median(p95)) + "</td><td>" + num(median(wall)) + "</td></tr>";
  }
  body += "</table><p>" + std::to_string(ok) + "/" + std::to_string(n) + " successes over " +
          std::to_string(by_task.size()) + " tasks.</p>";
  const std::string title = "rekep eval --suite — " + std::to_string(ok) + " of " + std::to_string(n) + " succeeded";
  return page(title, section("tasks", "Tasks", body) + planning_histogram(all) + failure_groups_section(all));
}

fs::path write_suite_report(const fs::path& dir) {
  const json suite = read_json(dir / "suite.json");
  write_text(dir / "report.html", suite_html(suite, dir));
  return dir / "report.html";
}

fs::path write_report(const fs::path& dir) {
  if (fs::exists(dir / "suite.json")) return write_suite_report(dir);
  return fs::exists(dir / "results.json") ? write_eval_report(dir) : write_run_report(dir);
}

}  // namespace rekep::report
