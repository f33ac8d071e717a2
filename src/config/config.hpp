// The whole effective configuration of a run: one section a part, each with the reference's defaults
// (config.yaml and the constants hard-coded in its code; docs/config.md lists them).
#pragma once

#include <string>

#include "agent/config.hpp"

namespace rekep {

struct Config {
  agent::AgentConfig main;  // the reference calls this section `main`

  template <class V>
  void visit(V& v) {
    v("main", main, "closed loop (Algorithm 1)");
  }
};

namespace config {
// Parse YAML text (`source` names it in errors). Absent keys keep their defaults; unknown keys throw ConfigError.
Config load_yaml(const std::string& text, const std::string& source);
Config load_file(const std::string& path);  // throws ConfigError naming the path if it cannot be read
std::string dump_yaml(const Config& c);     // loads back to the same Config, and dumps to the same bytes
}  // namespace config

}  // namespace rekep
