// The subcommands of `rekep`, one file each (cmd_<name>.cpp). Each adds itself to the app; its callback runs
// the command and throws on error (main prints the message and exits non-zero).
#pragma once

#include <CLI/CLI.hpp>

namespace rekep::app {

class BenchRegistry;

// Exit status a command wants main to return (0 = success); set by callbacks that report failure without throwing.
int& exit_status();

void add_config_command(CLI::App& app);
void add_bench_command(CLI::App& app);
void add_check_command(CLI::App& app);
void add_run_command(CLI::App& app);
void add_eval_command(CLI::App& app);
void add_query_command(CLI::App& app);
void add_propose_command(CLI::App& app);
void add_report_command(CLI::App& app);

// Benchmarks, one adder a part (bench_<name>.cpp), registered in cmd_bench.cpp.
void add_math_bench(BenchRegistry& r);
void add_lang_bench(BenchRegistry& r);
void add_ik_bench(BenchRegistry& r);
void add_solve_bench(BenchRegistry& r);
void add_sim_bench(BenchRegistry& r);
void add_perception_bench(BenchRegistry& r);

}  // namespace rekep::app
