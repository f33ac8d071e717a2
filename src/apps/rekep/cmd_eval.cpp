// `rekep eval`: independent seeded trials of a task, each a `rekep run` in its own process (so trials run in
// parallel with --jobs and shard across machines with --shard i/N), then a table and results.json.
// `rekep eval --suite`: the same for every task (plain and disturbed), one table and suite.json.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "math/statistics.hpp"
#include "report/report.hpp"
#include "sim/task.hpp"
#include "runner/data_path.hpp"
#include "runner/trial.hpp"

extern char** environ;

namespace fs = std::filesystem;

namespace rekep::app {

std::string default_run_folder(const std::string& task);

namespace {

struct EvalOptions {
  std::string task = "pen";
  int trials = 10;
  int first_seed = 0;
  bool disturb = false;
  bool suite = false;
  int jobs = 1;
  std::string shard = "0/1";
  std::string out;
  std::string program, config_file;
  std::vector<std::string> merge;
};

// One trial: a `rekep run` of `task` at `seed` into `dir`.
struct Job {
  std::string task;
  bool disturb = false;
  int seed = 0;
  std::string dir;
};

std::pair<int, int> parse_shard(const std::string& s) {
  int i = -1, n = -1;
  char slash = 0;
  std::istringstream in(s);
  if (!(in >> i >> slash >> n) || slash != '/' || n < 1 || i < 0 || i >= n || !in.eof())
    throw std::invalid_argument("--shard '" + s + "': expected i/N with 0 <= i < N");
  return {i, n};
}

pid_t spawn_trial(const EvalOptions& o, const Job& job) {
  std::vector<std::string> args = {"rekep", "run",   "--task",  job.task,    "--seed", std::to_string(job.seed),
                                   "--out", job.dir, "--quiet", "--no-video"};
  if (job.disturb) args.push_back("--disturb");
  if (!o.program.empty()) args.insert(args.end(), {"--program", o.program});
  if (!o.config_file.empty()) args.insert(args.end(), {"--config", o.config_file});
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  const std::string log = job.dir + "/stdout.txt";
  fs::create_directories(job.dir);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, (job.dir + "/stderr.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, "/proc/self/exe", &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("cannot start a trial process: " + std::string(strerror(rc)));
  return pid;
}

nlohmann::json trial_record(int seed, const std::string& dir) {
  nlohmann::json t = {{"seed", seed},    {"success", false}, {"stages_visited", nlohmann::json::array()},
                      {"backtracks", 0}, {"wall_s", 0.0},    {"run", dir}};
  std::ifstream in(dir + "/summary.json");
  const nlohmann::json s = in ? nlohmann::json::parse(in, nullptr, false) : nlohmann::json();
  if (s.is_discarded() || s.is_null()) {
    std::ifstream err(dir + "/stderr.txt");
    std::stringstream ss;
    ss << err.rdbuf();
    std::string e = ss.str();
    t["error"] = e.size() > 500 ? e.substr(e.size() - 500) : e;
    return t;
  }
  for (const char* k : {"success", "stages_visited", "backtracks", "wall_s", "failure", "planning_ms_p50",
                        "planning_ms_p95", "peak_rss_mb"})
    if (s.contains(k)) t[k] = s[k];
  return t;
}

// Progress of the trials on stderr: k/N, successes so far, time left (from the mean time a trial has taken).
// One line updated in place on a terminal, a line a trial otherwise, nothing when $CI is set.
class Progress {
 public:
  explicit Progress(std::size_t total) : total_(total), tty_(isatty(2) != 0), quiet_(std::getenv("CI") != nullptr) {}
  void finished(const Job& job, bool success) {
    ++done_;
    ok_ += success;
    if (quiet_) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double left = elapsed / static_cast<double>(done_) * static_cast<double>(total_ - done_);
    std::cerr << (tty_ ? "\r\033[K" : "") << "rekep eval: " << done_ << "/" << total_ << " trials, " << ok_
              << " successes; last " << job.task << (job.disturb ? " disturbed" : "") << " seed " << job.seed
              << (success ? " ok" : " failed") << "; about " << static_cast<int>(std::lround(left)) << " s left"
              << (tty_ && done_ < total_ ? "" : "\n") << std::flush;
  }

 private:
  std::size_t total_, done_ = 0;
  int ok_ = 0;
  bool tty_, quiet_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

// Runs `jobs`, o.jobs at a time, each in its own process; returns each job's record (trial_record).
std::vector<nlohmann::json> run_jobs(const EvalOptions& o, const std::vector<Job>& jobs) {
  std::vector<nlohmann::json> records(jobs.size());
  Progress progress(jobs.size());
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0;
  while (next < jobs.size() || !running.empty()) {
    while (next < jobs.size() && static_cast<int>(running.size()) < o.jobs) {
      running[spawn_trial(o, jobs[next])] = next;
      ++next;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) break;
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const Job& job = jobs[it->second];
    records[it->second] = trial_record(job.seed, job.dir);
    progress.finished(job, records[it->second]["success"].get<bool>());
    running.erase(it);
  }
  return records;
}

// results.json of one task and setting: {task, disturb, trials: [records by seed], successes}.
nlohmann::json results_of(const std::string& task, bool disturb, std::vector<nlohmann::json> trials) {
  std::sort(trials.begin(), trials.end(), [](const auto& a, const auto& b) { return a["seed"] < b["seed"]; });
  int ok = 0;
  for (const auto& t : trials) ok += t["success"].get<bool>();
  return {{"task", task}, {"disturb", disturb}, {"trials", std::move(trials)}, {"successes", ok}};
}

double field(const nlohmann::json& t, const char* k) { return t.contains(k) ? t[k].get<double>() : NAN; }

void print_table(const nlohmann::json& results) {
  std::cout << "seed  success  stages  backtracks  wall_s  plan_p50_ms  plan_p95_ms\n";
  std::vector<double> p95;  // per trial, for the line below the table
  for (const auto& t : results["trials"]) {
    std::cout << std::setw(4) << t["seed"].get<int>() << "  " << std::setw(7)
              << (t["success"].get<bool>() ? "yes" : "no") << "  " << std::setw(6) << t["stages_visited"].size() << "  "
              << std::setw(10) << t["backtracks"].get<int>() << "  " << std::setw(6) << std::fixed
              << std::setprecision(1) << t["wall_s"].get<double>() << "  " << std::setw(11)
              << field(t, "planning_ms_p50") << "  " << std::setw(11) << field(t, "planning_ms_p95") << "\n";
    if (t.contains("planning_ms_p95")) p95.push_back(field(t, "planning_ms_p95"));
  }
  for (const auto& t : results["trials"]) {  // why each failed trial failed: its summary's words
    if (t["success"].get<bool>()) continue;
    std::string why = t.value("failure", std::string());
    if (t.contains("error")) {  // no summary: the last line of the trial's stderr
      std::string e = t.value("error", std::string());
      while (!e.empty() && (e.back() == '\n' || e.back() == ' ')) e.pop_back();
      const std::size_t line = e.find_last_of('\n');
      why = "no summary: " + (line == std::string::npos ? e : e.substr(line + 1));
    }
    std::cout << "seed " << t["seed"].get<int>() << ": " << why << "\n";
  }
  std::cout << results["successes"].get<int>() << "/" << results["trials"].size() << " successes ("
            << results["task"].get<std::string>() << (results["disturb"].get<bool>() ? ", with disturbances" : "")
            << ")";
  if (!p95.empty())  // the median by nearest rank, as the run summaries' percentiles
    std::cout << "; planning p95 per trial: median " << math::median(p95) << " ms, worst "
              << *std::max_element(p95.begin(), p95.end()) << " ms";
  std::cout << "\n";
}

// A suite's table: a row a task; "successes/trials" plain and disturbed ("-" where the task defines no
// disturbance), and over all of the task's trials the median of the trials' planning p95 and of their wall times.
void print_suite_table(const nlohmann::json& suite) {
  std::map<std::string, std::map<bool, const nlohmann::json*>> by_task;
  for (const auto& r : suite["results"]) by_task[r["task"].get<std::string>()][r["disturb"].get<bool>()] = &r;
  std::cout << std::left << std::setw(20) << "task" << std::right << std::setw(10) << "plain" << std::setw(12)
            << "disturbed" << std::setw(16) << "plan_p95_ms" << std::setw(10) << "wall_s"
            << "\n";
  int ok = 0, n = 0;
  for (const auto& [task, modes] : by_task) {
    std::vector<double> p95, wall;
    std::cout << std::left << std::setw(20) << task << std::right;
    for (bool disturb : {false, true}) {
      const auto it = modes.find(disturb);
      std::string cell = "-";
      if (it != modes.end()) {
        const nlohmann::json& r = *it->second;
        cell = std::to_string(r["successes"].get<int>()) + "/" + std::to_string(r["trials"].size());
        ok += r["successes"].get<int>();
        n += static_cast<int>(r["trials"].size());
        for (const auto& t : r["trials"]) {
          if (t.contains("planning_ms_p95")) p95.push_back(field(t, "planning_ms_p95"));
          wall.push_back(field(t, "wall_s"));
        }
      }
      std::cout << std::setw(disturb ? 12 : 10) << cell;
    }
    std::cout << std::fixed << std::setprecision(1) << std::setw(16) << (p95.empty() ? NAN : math::median(p95))
              << std::setw(10) << (wall.empty() ? NAN : math::median(wall)) << "\n";
  }
  std::cout << ok << "/" << n << " successes over " << by_task.size() << " tasks\n";
}

nlohmann::json read_json_file(const std::string& f) {
  std::ifstream in(f);
  if (!in) throw std::invalid_argument("--merge: cannot read '" + f + "'");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw std::invalid_argument("--merge: '" + f + "' is not JSON");
  return j;
}

nlohmann::json merge_results(const std::vector<std::string>& files) {
  nlohmann::json out;
  std::map<int, nlohmann::json> by_seed;
  for (const auto& f : files) {
    const nlohmann::json j = read_json_file(f);
    if (!j.contains("trials")) throw std::invalid_argument("--merge: '" + f + "' is not a results.json");
    if (out.is_null()) out = {{"task", j["task"]}, {"disturb", j["disturb"]}};
    if (j["task"] != out["task"] || j["disturb"] != out["disturb"])
      throw std::invalid_argument("--merge: '" + f + "' is for another task or disturbance setting");
    for (const auto& t : j["trials"]) by_seed[t["seed"].get<int>()] = t;
  }
  std::vector<nlohmann::json> trials;
  for (auto& [seed, t] : by_seed) trials.push_back(t);
  return results_of(out["task"], out["disturb"].get<bool>(), std::move(trials));
}

// The shards' suite.json files as one: each task and setting's trials joined by seed.
nlohmann::json merge_suites(const std::vector<std::string>& files) {
  std::map<std::pair<std::string, bool>, std::map<int, nlohmann::json>> groups;
  for (const auto& f : files) {
    const nlohmann::json j = read_json_file(f);
    if (!j.contains("results")) throw std::invalid_argument("--merge: '" + f + "' is not a suite.json");
    for (const auto& r : j["results"])
      for (const auto& t : r["trials"]) groups[{r["task"], r["disturb"]}][t["seed"].get<int>()] = t;
  }
  nlohmann::json suite = {{"results", nlohmann::json::array()}};
  for (auto& [key, by_seed] : groups) {
    std::vector<nlohmann::json> trials;
    for (auto& [seed, t] : by_seed) trials.push_back(t);
    suite["results"].push_back(results_of(key.first, key.second, std::move(trials)));
  }
  return suite;
}

// Writes each task and setting's results.json (and report.html) under out/<task>/<plain|disturbed>/, then
// out/suite.json and the suite's report.html, so a suite folder reads as eval folders and `rekep report` works
// on each and on the whole.
void write_suite(const nlohmann::json& suite, const fs::path& out) {
  fs::create_directories(out);
  for (const auto& r : suite["results"]) {
    const fs::path dir = out / r["task"].get<std::string>() / (r["disturb"].get<bool>() ? "disturbed" : "plain");
    fs::create_directories(dir);
    std::ofstream(dir / "results.json") << r.dump(2) << "\n";
    report::write_eval_report(dir);
  }
  std::ofstream(out / "suite.json") << suite.dump(2) << "\n";
  report::write_suite_report(out);
}

// The seeds of this shard: trial t (0 ... trials-1 over the whole job list) runs where t % N == i.
template <class F>
void for_shard(const EvalOptions& o, std::size_t total, F f) {
  const auto [i, n] = parse_shard(o.shard);
  for (std::size_t t = 0; t < total; ++t)
    if (static_cast<int>(t % static_cast<std::size_t>(n)) == i) f(t);
}

void run_eval(EvalOptions& o) {
  const sim::Task task = sim::load_task(runner::resolve_task_dir(o.task));  // fail early on an unknown task
  if (o.disturb) runner::check_disturbances(task);
  if (o.out.empty()) o.out = default_run_folder(o.task) + "-eval";
  fs::create_directories(o.out);
  std::vector<Job> jobs;
  for_shard(o, static_cast<std::size_t>(o.trials), [&](std::size_t t) {
    const int seed = o.first_seed + static_cast<int>(t);
    jobs.push_back({o.task, o.disturb, seed, o.out + "/trial_" + std::to_string(seed)});
  });
  const nlohmann::json results = results_of(o.task, o.disturb, run_jobs(o, jobs));
  std::ofstream(o.out + "/results.json") << results.dump(2) << "\n";
  std::cerr << "rekep eval: " << report::write_eval_report(o.out).string() << "\n";
  print_table(results);
}

// The tasks of --suite: those --task names (comma-separated) when given, else every task under tasks/.
std::vector<std::string> suite_tasks(const std::string& list, bool given) {
  std::vector<std::string> tasks;
  if (!given) return runner::task_names();
  std::stringstream in(list);
  for (std::string t; std::getline(in, t, ',');)
    if (!t.empty()) tasks.push_back(t);
  return tasks;
}

void run_suite(EvalOptions& o, bool tasks_given) {
  if (o.disturb) throw std::invalid_argument("--suite runs every task plain and disturbed: give no --disturb");
  if (!o.program.empty()) throw std::invalid_argument("--suite runs each task's own program: give no --program");
  const std::vector<std::string> names = suite_tasks(o.task, tasks_given);
  if (names.empty()) throw std::invalid_argument("--suite: no tasks found under tasks/ of the data roots");
  std::vector<Job> all;  // every task's trials, plain then disturbed (the latter where the task defines some)
  for (const std::string& name : names) {
    const sim::Task task = sim::load_task(runner::resolve_task_dir(name));  // fail early on a bad task
    for (bool disturb : {false, true}) {
      if (disturb && task.disturbances.empty()) continue;
      for (int t = 0; t < o.trials; ++t) {
        const int seed = o.first_seed + t;
        all.push_back({name, disturb, seed, ""});
      }
    }
  }
  if (o.out.empty()) o.out = default_run_folder("suite") + "-eval";
  std::vector<Job> jobs;
  for_shard(o, all.size(), [&](std::size_t t) {
    Job j = all[t];
    j.dir = o.out + "/" + j.task + "/" + (j.disturb ? "disturbed" : "plain") + "/trial_" + std::to_string(j.seed);
    jobs.push_back(std::move(j));
  });
  const std::vector<nlohmann::json> records = run_jobs(o, jobs);
  std::map<std::pair<std::string, bool>, std::vector<nlohmann::json>> groups;
  for (std::size_t k = 0; k < jobs.size(); ++k) groups[{jobs[k].task, jobs[k].disturb}].push_back(records[k]);
  nlohmann::json suite = {{"results", nlohmann::json::array()}};
  for (auto& [key, trials] : groups) suite["results"].push_back(results_of(key.first, key.second, std::move(trials)));
  write_suite(suite, o.out);
  std::cerr << "rekep eval: " << (fs::path(o.out) / "suite.json").string() << ", "
            << (fs::path(o.out) / "report.html").string() << "\n";
  print_suite_table(suite);
}

}  // namespace

void add_eval_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("eval", "seeded trials of a task in simulation, and a table of successes");
  auto o = std::make_shared<EvalOptions>();
  CLI::Option* task = cmd->add_option("--task", o->task, "task name or folder (with --suite: a comma-separated list)")
                          ->capture_default_str();
  cmd->add_option("--trials", o->trials, "number of trials (seeds first-seed ...; with --suite: a task and setting)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--first-seed", o->first_seed, "seed of the first trial")->capture_default_str();
  cmd->add_flag("--disturb", o->disturb, "apply the task's disturbances");
  cmd->add_flag("--suite", o->suite,
                "every task under tasks/ (or those --task lists), plain and disturbed; writes suite.json");
  cmd->add_option("--jobs", o->jobs, "trials run in parallel processes")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--shard", o->shard, "run only trials t with t % N == i (i/N; with --suite t counts over all tasks)")
      ->capture_default_str();
  cmd->add_option("--out", o->out,
                  "folder for results.json (suite.json) and each trial's run folder (default runs/<time>-eval)");
  cmd->add_option("--program", o->program, "constraint program instead of the task's cached one");
  cmd->add_option("--config", o->config_file, "YAML over the default configuration");
  cmd->add_option("--merge", o->merge,
                  "merge shard results.json (or suite.json) files into one (with --out: written there)");
  cmd->callback([o, task] {
    if (!o->merge.empty()) {
      const bool suites = read_json_file(o->merge.front()).contains("results");  // suite.json, not results.json
      const nlohmann::json merged = suites ? merge_suites(o->merge) : merge_results(o->merge);
      if (!o->out.empty()) {
        if (suites) {
          write_suite(merged, o->out);
        } else {
          fs::create_directories(o->out);
          std::ofstream(o->out + "/results.json") << merged.dump(2) << "\n";
          report::write_eval_report(o->out);
        }
      }
      if (suites)
        print_suite_table(merged);
      else
        print_table(merged);
      return;
    }
    if (o->suite)
      run_suite(*o, task->count() > 0);
    else
      run_eval(*o);
  });
}

}  // namespace rekep::app
