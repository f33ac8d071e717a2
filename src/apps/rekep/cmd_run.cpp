// `rekep run`: one closed-loop run of a task in simulation (with no arguments: the pen-in-holder demo).
#include <chrono>
#include <ctime>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "runner/trial.hpp"

namespace rekep::app {

std::string default_run_folder(const std::string& task) {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  std::ostringstream s;
  s << "runs/" << std::put_time(&tm, "%Y%m%d-%H%M%S") << "-" << task.substr(task.find_last_of('/') + 1);
  return s.str();
}

void add_run_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("run", "run a task in simulation, closed loop (default: the pen-in-holder demo)");
  auto r = std::make_shared<runner::TrialRequest>();
  auto seed = std::make_shared<long long>(-1);
  cmd->add_option("--task", r->task, "task name under tasks/ or a task folder")->capture_default_str();
  cmd->add_option("--program", r->program,
                  "constraint program: a VLM answer (.md/.txt) or a cached folder "
                  "(default: the task's cached program)");
  cmd->add_flag("--auto", r->auto_program,
                "the paper's auto mode: propose keypoints on the VLM camera and ask the "
                "VLM for the program (OPENAI_API_KEY, OPENAI_BASE_URL); it lands in "
                "<out>/program");
  cmd->add_option("--config", r->config_file, "YAML over the default configuration");
  cmd->add_option("--seed", *seed, "draw object poses from the task's ranges with this seed (default: scene poses)");
  cmd->add_flag("--disturb", r->disturb, "apply the task's disturbances");
  cmd->add_option("--disturb-stage", r->disturb_stage, "with --disturb: only the disturbance of this stage");
  cmd->add_option("--out", r->out, "run folder (default runs/<time>-<task>)");
  r->video = true;  // the demo's outcome a user looks at; eval's trials and tests pass --no-video
  cmd->add_flag("--video,!--no-video", r->video,
                "record the task's recording camera to video.mp4 (default; "
                "--no-video skips it, several times faster)");
  cmd->add_flag("--quiet", r->quiet, "no progress on stderr");
  cmd->callback([r, seed] {
    if (*seed >= 0) r->seed = static_cast<std::uint64_t>(*seed);
    if (r->out.empty()) r->out = default_run_folder(r->task);
    const agent::Summary s = runner::run_trial(*r);
    std::cout << (s.success ? "success" : "failure") << ": " << s.stages_visited.size() << " stage entries, "
              << s.backtracks << " backtracks, " << s.iterations << " iterations, " << s.sim_s << " s simulated, "
              << s.wall_s << " s wall, planning p50 " << s.planning_ms_p50 << " ms / p95 " << s.planning_ms_p95 << " ms"
              << (s.failure.empty() ? "" : " (" + s.failure + ")") << "\n"
              << "run folder: " << r->out << "\n";
    if (!s.success) exit_status() = 3;
  });
}

}  // namespace rekep::app
