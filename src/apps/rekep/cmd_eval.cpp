// `rekep eval`: independent seeded trials of a task, each a `rekep run` in its own process (so trials run in
// parallel with --jobs and shard across machines with --shard i/N), then a table and results.json.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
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
  int jobs = 1;
  std::string shard = "0/1";
  std::string out;
  std::string program, config_file;
  std::vector<std::string> merge;
};

std::pair<int, int> parse_shard(const std::string& s) {
  int i = -1, n = -1;
  char slash = 0;
  std::istringstream in(s);
  if (!(in >> i >> slash >> n) || slash != '/' || n < 1 || i < 0 || i >= n || !in.eof())
    throw std::invalid_argument("--shard '" + s + "': expected i/N with 0 <= i < N");
  return {i, n};
}

pid_t spawn_trial(const EvalOptions& o, int seed, const std::string& dir) {
  std::vector<std::string> args = {"rekep", "run", "--task", o.task, "--seed", std::to_string(seed), "--out", dir, "--quiet", "--no-video"};
  if (o.disturb) args.push_back("--disturb");
  if (!o.program.empty()) args.insert(args.end(), {"--program", o.program});
  if (!o.config_file.empty()) args.insert(args.end(), {"--config", o.config_file});
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  const std::string log = dir + "/stdout.txt";
  fs::create_directories(dir);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, (dir + "/stderr.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, "/proc/self/exe", &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("cannot start a trial process: " + std::string(strerror(rc)));
  return pid;
}

nlohmann::json trial_record(int seed, const std::string& dir) {
  nlohmann::json t = {{"seed", seed}, {"success", false}, {"stages_visited", nlohmann::json::array()},
                      {"backtracks", 0}, {"wall_s", 0.0}, {"run", dir}};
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
  for (const char* k : {"success", "stages_visited", "backtracks", "wall_s", "failure", "planning_ms_p50", "planning_ms_p95"})
    if (s.contains(k)) t[k] = s[k];
  return t;
}

void print_table(const nlohmann::json& results) {
  std::cout << "seed  success  stages  backtracks  wall_s  plan_p50_ms  plan_p95_ms\n";
  std::vector<double> p95;  // per trial, for the line below the table
  auto ms = [](const nlohmann::json& t, const char* k) { return t.contains(k) ? t[k].get<double>() : NAN; };
  for (const auto& t : results["trials"]) {
    std::cout << std::setw(4) << t["seed"].get<int>() << "  " << std::setw(7)
              << (t["success"].get<bool>() ? "yes" : "no") << "  " << std::setw(6) << t["stages_visited"].size()
              << "  " << std::setw(10) << t["backtracks"].get<int>() << "  " << std::setw(6) << std::fixed
              << std::setprecision(1) << t["wall_s"].get<double>() << "  " << std::setw(11)
              << ms(t, "planning_ms_p50") << "  " << std::setw(11) << ms(t, "planning_ms_p95") << "\n";
    if (t.contains("planning_ms_p95")) p95.push_back(ms(t, "planning_ms_p95"));
  }
  std::cout << results["successes"].get<int>() << "/" << results["trials"].size() << " successes ("
            << results["task"].get<std::string>() << (results["disturb"].get<bool>() ? ", with disturbances" : "")
            << ")";
  if (!p95.empty())  // the median by nearest rank, as the run summaries' percentiles
    std::cout << "; planning p95 per trial: median " << math::median(p95) << " ms, worst "
              << *std::max_element(p95.begin(), p95.end()) << " ms";
  std::cout << "\n";
}

nlohmann::json merge_results(const std::vector<std::string>& files) {
  nlohmann::json out;
  std::map<int, nlohmann::json> by_seed;
  for (const auto& f : files) {
    std::ifstream in(f);
    if (!in) throw std::invalid_argument("--merge: cannot read '" + f + "'");
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded() || !j.contains("trials")) throw std::invalid_argument("--merge: '" + f + "' is not a results.json");
    if (out.is_null()) out = {{"task", j["task"]}, {"disturb", j["disturb"]}};
    if (j["task"] != out["task"] || j["disturb"] != out["disturb"])
      throw std::invalid_argument("--merge: '" + f + "' is for another task or disturbance setting");
    for (const auto& t : j["trials"]) by_seed[t["seed"].get<int>()] = t;
  }
  out["trials"] = nlohmann::json::array();
  int ok = 0;
  for (auto& [seed, t] : by_seed) {
    ok += t["success"].get<bool>();
    out["trials"].push_back(t);
  }
  out["successes"] = ok;
  return out;
}

}  // namespace

void add_eval_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("eval", "seeded trials of a task in simulation, and a table of successes");
  auto o = std::make_shared<EvalOptions>();
  cmd->add_option("--task", o->task, "task name or folder")->capture_default_str();
  cmd->add_option("--trials", o->trials, "number of trials (seeds first-seed ...)")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--first-seed", o->first_seed, "seed of the first trial")->capture_default_str();
  cmd->add_flag("--disturb", o->disturb, "apply the task's disturbances");
  cmd->add_option("--jobs", o->jobs, "trials run in parallel processes")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--shard", o->shard, "run only trials t with t % N == i (i/N)")->capture_default_str();
  cmd->add_option("--out", o->out, "folder for results.json and each trial's run folder (default runs/<time>-eval)");
  cmd->add_option("--program", o->program, "constraint program instead of the task's cached one");
  cmd->add_option("--config", o->config_file, "YAML over the default configuration");
  cmd->add_option("--merge", o->merge, "merge shard results.json files into one (with --out: written there)");
  cmd->callback([o] {
    if (!o->merge.empty()) {
      const nlohmann::json merged = merge_results(o->merge);
      if (!o->out.empty()) {
        fs::create_directories(o->out);
        std::ofstream(o->out + "/results.json") << merged.dump(2) << "\n";
        report::write_eval_report(o->out);
      }
      print_table(merged);
      return;
    }
    const auto [shard_i, shard_n] = parse_shard(o->shard);
    const sim::Task task = sim::load_task(runner::resolve_task_dir(o->task));  // fail early on an unknown task
    if (o->disturb) runner::check_disturbances(task);
    if (o->out.empty()) o->out = default_run_folder(o->task) + "-eval";
    fs::create_directories(o->out);
    std::vector<int> seeds;
    for (int t = 0; t < o->trials; ++t)
      if (t % shard_n == shard_i) seeds.push_back(o->first_seed + t);
    std::map<pid_t, int> running;
    std::size_t next = 0;
    while (next < seeds.size() || !running.empty()) {
      while (next < seeds.size() && static_cast<int>(running.size()) < o->jobs) {
        const int seed = seeds[next++];
        running[spawn_trial(*o, seed, o->out + "/trial_" + std::to_string(seed))] = seed;
      }
      int status = 0;
      const pid_t pid = waitpid(-1, &status, 0);
      if (pid < 0) break;
      const auto it = running.find(pid);
      if (it == running.end()) continue;
      std::cerr << "rekep eval: trial seed " << it->second << " finished (exit " << (WIFEXITED(status) ? WEXITSTATUS(status) : -1) << ")\n";
      running.erase(it);
    }
    nlohmann::json results = {{"task", o->task}, {"disturb", o->disturb}, {"trials", nlohmann::json::array()}};
    int ok = 0;
    for (int seed : seeds) {
      nlohmann::json t = trial_record(seed, o->out + "/trial_" + std::to_string(seed));
      ok += t["success"].get<bool>();
      results["trials"].push_back(std::move(t));
    }
    results["successes"] = ok;
    std::ofstream(o->out + "/results.json") << results.dump(2) << "\n";
    std::cerr << "rekep eval: " << report::write_eval_report(o->out).string() << "\n";
    print_table(results);
  });
}

}  // namespace rekep::app
