// ReKep's closed loop, Algorithm 1 of the paper (A.1), as the reference runs it (reference-behaviour.md §1.3–1.6):
// a stage machine over the program's stages. Each iteration observes the world, backtracks when a path
// constraint of the current stage is violated, otherwise solves the sub-goal and the path to it, executes the
// next m actions and re-plans. Grasp stages end with the approach-and-close motion, release stages with a straight
// descent until the hand or the held object nears the scene (main.release_descent), then opening.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "agent/environment.hpp"
#include "agent/run_log.hpp"
#include "config/config.hpp"
#include "lang/program.hpp"
#include "robot/ik.hpp"

namespace rekep::agent {

// How far (m) `points` (n × 3, world) can move straight down, in `step` increments up to `max_descent`, with
// every point at least `clearance` (m) outside the scene by `esdf`; 0 when the first step is not clear. A point
// that would pass below the grid's floor blocks; one beside or above the grid (no scene known there) does not.
// Throws std::invalid_argument if step <= 0.
double free_descent(const scene::Esdf& esdf, const math::Points3& points, double max_descent, double clearance,
                    double step);

class Agent {
 public:
  // `ik[a]` solves arm a of `env` in the world frame (size env.num_arms()). The program's arm count must match
  // the environment's and its keypoints must be registered (env.register_keypoints) before run().
  Agent(Environment& env, const lang::Program& program, std::vector<std::shared_ptr<const robot::InverseKinematics>> ik,
        const Config& config);
  ~Agent();

  // Called with the 1-based stage number each time a stage is entered (the simulator arms its disturbances).
  std::function<void(int stage)> on_stage;
  // Progress lines (stage, iteration, solve ms); default: nothing.
  std::function<void(const std::string& line)> on_progress;

  // Runs the program to its end or until a budget (config main.max_iterations / max_time) runs out. Writes one
  // line per iteration to `log`. `success` of the summary is left false: the task's checker sets it.
  Summary run(RunLog& log);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rekep::agent
