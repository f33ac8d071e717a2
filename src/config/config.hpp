// The whole effective configuration of a run: one section a part, each with the reference's defaults
// (config.yaml and the constants hard-coded in its code). `rekep config --dump` prints them all, commented.
#pragma once

#include <string>

#include "agent/config.hpp"
#include "perception/config.hpp"
#include "robot/config.hpp"
#include "sim/config.hpp"
#include "solve/config.hpp"
#include "vlm/config.hpp"

namespace rekep {

struct Config {
  agent::AgentConfig main;                       // the reference calls this section `main`
  sim::SimConfig env;                            // the simulator (the reference's `env`)
  robot::IkConfig ik;                            // inverse kinematics (reachability and control)
  solve::SubgoalSolverConfig subgoal_solver;     // A.8
  solve::PathSolverConfig path_solver;           // A.9
  perception::FeatureConfig features;            // image feature backend
  perception::ProposerConfig keypoint_proposer;  // A.5
  perception::TrackerConfig keypoint_tracker;    // A.7
  perception::FusionConfig fusion;               // depth-fused ESDF
  vlm::GeneratorConfig constraint_generator;     // A.6

  template <class V>
  void visit(V& v) {
    v("main", main, "closed loop (Algorithm 1)");
    v("env", env, "MuJoCo simulation");
    v("ik", ik, "inverse kinematics");
    v("subgoal_solver", subgoal_solver, "sub-goal solver");
    v("path_solver", path_solver, "path solver");
    v("features", features, "image features");
    v("keypoint_proposer", keypoint_proposer, "keypoint proposal");
    v("keypoint_tracker", keypoint_tracker, "keypoint tracker");
    v("fusion", fusion, "depth fusion into the ESDF");
    v("constraint_generator", constraint_generator, "VLM query");
  }
};

namespace config {
// Parse YAML text (`source` names it in errors). Absent keys keep their defaults; unknown keys, and values outside
// their field's allowed range (validate), throw ConfigError.
Config load_yaml(const std::string& text, const std::string& source);
// The same over `base` instead of the defaults (layers: defaults < a task's `config:` < the user's file).
Config load_yaml(const std::string& text, const std::string& source, Config base);
Config load_file(const std::string& path);  // throws ConfigError naming the path if it cannot be read
Config load_file(const std::string& path, Config base);
// The same, for an optional file (a command's --config): `base` itself when path is empty.
Config load_file_if_given(const std::string& path, Config base = {});
// Every numeric setting within its allowed range (the `v(...)` calls of the parts' config.hpp) and each part's
// rules between fields (e.g. main.bounds_min below main.bounds_max); throws ConfigError naming the dotted key, the
// value and the range.
void validate(const Config& c);
std::string dump_yaml(const Config& c);  // loads back to the same Config, and dumps to the same bytes
}  // namespace config

}  // namespace rekep
