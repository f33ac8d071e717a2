// One closed-loop run of a task in simulation (task -> environment -> IK -> agent -> run folder): what
// `rekep run` does, what `rekep eval` runs per trial, and what the tests and the Python module call.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "agent/run_log.hpp"
#include "config/config.hpp"
#include "lang/program.hpp"
#include "perception/proposal.hpp"
#include "robot/ik.hpp"
#include "sim/mujoco_env.hpp"
#include "sim/task.hpp"
#include "vlm/generator.hpp"

namespace rekep::runner {

struct TrialRequest {
  std::string task = "pen";  // a name under tasks/ of a data root (data_path.hpp), or a task folder
  std::string program;       // answer .md/.txt or a cached folder; empty = the task's cached program
  // The paper's "auto" mode: keypoints proposed on the VLM camera and the program from a live VLM query
  // (generate_program into out/program), instead of the annotated keypoints and the cached program.
  bool auto_program = false;
  std::string config_file;            // YAML over the defaults; empty = defaults
  std::optional<std::uint64_t> seed;  // object poses drawn from the task's ranges; none = the scene's poses
  bool disturb = false;               // apply the task's disturbances
  int disturb_stage = 0;              // with disturb: only the disturbances of this stage (0 = all)
  std::string out;                    // run folder (docs/run-log.md: log.jsonl, summary.json, report.html, …)
  bool video = false;
  bool quiet = false;  // no progress on stderr
};

// Runs it, writes the run folder, returns the summary (success from the task's criterion).
agent::Summary run_trial(const TrialRequest& r);

// The simulated world of a run and its arms' IK, all built here from one configuration: the controller of
// `env` solves with config `ik` under env.ik_position_tolerance (m) / env.ik_orientation_tolerance (rad);
// `planner_ik` (one per arm, what the agent's solvers use) with config `ik` as it is.
struct World {
  std::unique_ptr<sim::MujocoEnv> env;
  std::vector<std::shared_ptr<const robot::InverseKinematics>> planner_ik;
};
World make_world(const sim::Task& task, const Config& config);

// The program as the run read it, for the run folder's program.txt: its comments, then per stage (and arm) the
// grasp/release keypoints and each constraint's source.
std::string program_text(const lang::Program& program);

// Throws std::invalid_argument naming the task file when `task` has no disturbance to apply (in `stage` if > 0).
void check_disturbances(const sim::Task& task, int stage = 0);

// The configuration of a run on `task`: the defaults, the task's `config:` section over them, then the user's
// YAML file (if not empty) over both. Throws ConfigError naming the file and key.
Config task_config(const sim::Task& task, const std::string& user_file);

// Keypoint proposal on a task's VLM camera (what `rekep propose` shows and `rekep query` sends): the camera
// rendered at the seed's object poses (the scene's without), keypoints proposed on the segmentation's object
// masks within the workspace. Throws naming what failed (a bad feature model, no frame, no keypoint).
struct TaskProposal {
  perception::CameraFrame frame;
  perception::Proposal proposal;
  std::string features;  // the feature backend's name
  double features_ms = 0, proposal_ms = 0;
  int num_arms = 1;
};
TaskProposal propose_on_task(const sim::Task& task, std::optional<std::uint64_t> seed, const Config& config);

// What the VLM is asked about a task: propose_on_task's overlay and keypoints, and the instruction (the task's
// if empty).
vlm::Query task_query(const sim::Task& task, std::optional<std::uint64_t> seed, const Config& config,
                      const std::string& instruction = "");
// Asks the VLM (config constraint_generator; OPENAI_API_KEY, OPENAI_BASE_URL) with repair rounds and writes the
// reference's cache folder to `out`; returns the valid answer. Throws vlm::VlmError (no key, dead endpoint, …)
// or std::runtime_error when the answer is still invalid after the repair rounds (everything kept in `out`).
std::string generate_program(const vlm::Query& query, const Config& config, const std::string& out, bool quiet);

}  // namespace rekep::runner
