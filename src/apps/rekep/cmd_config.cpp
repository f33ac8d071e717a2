#include <iostream>
#include <memory>

#include "commands.hpp"
#include "config/config.hpp"
#include "sim/task.hpp"
#include "runner/data_path.hpp"
#include "runner/trial.hpp"

namespace rekep::app {

void add_config_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("config", "print the effective configuration (defaults = the reference's)");
  auto file = std::make_shared<std::string>();
  auto task = std::make_shared<std::string>();
  auto dump = std::make_shared<bool>(false);
  cmd->add_option("--config", *file, "YAML file to load over the defaults (unknown keys are an error)");
  cmd->add_option("--task", *task,
                  "task name or folder: its task.yaml's config section over the defaults, as `rekep run --task` "
                  "uses it (then --config over both)");
  cmd->add_flag("--dump", *dump, "print the full effective config as YAML");
  cmd->callback([file, task, dump] {
    const Config c = !task->empty()  ? runner::task_config(sim::load_task(runner::resolve_task_dir(*task)), *file)
                     : file->empty() ? Config{}
                                     : config::load_file(*file);
    if (*dump) {
      std::cout << config::dump_yaml(c);
      return;
    }
    std::string what = file->empty() ? std::string("defaults") : *file;
    if (!task->empty()) what = "task " + *task + (file->empty() ? std::string() : " + " + *file);
    std::cout << what << ": valid configuration (--dump prints it)\n";
  });
}

}  // namespace rekep::app
