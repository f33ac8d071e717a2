#include <iostream>
#include <memory>

#include "commands.hpp"
#include "config/config.hpp"

namespace rekep::app {

void add_config_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("config", "print the effective configuration (defaults = the reference's)");
  auto file = std::make_shared<std::string>();
  auto dump = std::make_shared<bool>(false);
  cmd->add_option("--config", *file, "YAML file to load over the defaults (unknown keys are an error)");
  cmd->add_flag("--dump", *dump, "print the full effective config as YAML");
  cmd->callback([file, dump] {
    const Config c = file->empty() ? Config{} : config::load_file(*file);
    if (*dump)
      std::cout << config::dump_yaml(c);
    else
      std::cout << (file->empty() ? std::string("defaults") : *file) << ": valid configuration (--dump prints it)\n";
  });
}

}  // namespace rekep::app
