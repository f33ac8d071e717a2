// `rekep report DIR`: rebuilds report.html of a run folder, or of an eval folder (one with results.json), from
// its files (docs/run-log.md).
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "report/report.hpp"

namespace rekep::app {

void add_report_command(CLI::App& app) {
  CLI::App* cmd =
      app.add_subcommand("report", "rebuild report.html of a run or eval folder (a page that works offline)");
  auto dir = std::make_shared<std::string>();
  cmd->add_option("RUN_DIR", *dir,
                  "run folder of `rekep run` (summary.json, log.jsonl, …) or of `rekep eval` (results.json)")
      ->required();
  cmd->callback([dir] { std::cout << report::write_report(*dir).string() << "\n"; });
}

}  // namespace rekep::app
