// The one door to the benchmarks: `rekep bench NAME [options] [--json]`, `rekep bench --list`.
// A benchmark returns its figures as JSON (printed with --json, one object) and a readable table (otherwise).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "math/statistics.hpp"

namespace rekep::app {

struct BenchReport {
  nlohmann::json figures;  // one object; keys named by the benchmark's issue (e.g. tape_ns, mean_us)
  std::string table;       // human-readable, ends with a newline
};

class BenchRegistry {
 public:
  explicit BenchRegistry(CLI::App& bench) : bench_(bench) {}
  // Registers a benchmark; returns its subcommand so the benchmark can add its own options (bound to state it
  // owns, e.g. through a shared_ptr captured by `run`).
  CLI::App* add(const std::string& name, const std::string& description, std::function<BenchReport()> run);

 private:
  CLI::App& bench_;
};

using math::median;  // timing figures: math/statistics.hpp
using math::percentile;

}  // namespace rekep::app
