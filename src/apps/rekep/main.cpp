// rekep: Relational Keypoint Constraints for robotic manipulation, from the command line.
#include <exception>
#include <iostream>

#include "commands.hpp"

#ifndef REKEP_VERSION
#define REKEP_VERSION "unknown"
#endif

namespace rekep::app {
int& exit_status() {
  static int status = 0;
  return status;
}
}  // namespace rekep::app

int main(int argc, char** argv) {
  CLI::App app{
      "rekep: ReKep (Relational Keypoint Constraints, Huang et al. 2024) in C++.\n"
      "A VLM writes per-stage keypoint constraints as Python; rekep parses and compiles them (never runs Python),\n"
      "solves for sub-goal poses and paths in closed loop, and drives a simulated (MuJoCo) or real robot.",
      "rekep"};
  app.set_version_flag("--version", std::string("rekep ") + REKEP_VERSION);
  app.require_subcommand(1);
  rekep::app::add_run_command(app);
  rekep::app::add_eval_command(app);
  rekep::app::add_query_command(app);
  rekep::app::add_propose_command(app);
  rekep::app::add_report_command(app);
  rekep::app::add_config_command(app);
  rekep::app::add_bench_command(app);
  rekep::app::add_check_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "rekep: error: " << e.what() << "\n";
    return 1;
  }
  return rekep::app::exit_status();
}
