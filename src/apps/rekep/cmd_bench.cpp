#include <algorithm>
#include <iostream>
#include <memory>

#include "bench.hpp"
#include "commands.hpp"

namespace rekep::app {

CLI::App* BenchRegistry::add(const std::string& name, const std::string& description,
                             std::function<BenchReport()> run) {
  CLI::App* sub = bench_.add_subcommand(name, description);
  auto json = std::make_shared<bool>(false);
  sub->add_flag("--json", *json, "print the figures as one JSON object instead of a table");
  sub->callback([run = std::move(run), json] {
    const BenchReport r = run();
    if (*json)
      std::cout << r.figures.dump(2) << "\n";
    else
      std::cout << r.table;
  });
  return sub;
}

void add_bench_command(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "run one benchmark and print its figures (--list names them)");
  bench->require_subcommand(0, 1);
  auto list = std::make_shared<bool>(false);
  bench->add_flag("--list", *list, "list the benchmarks");
  BenchRegistry r(*bench);
  add_math_bench(r);
  add_lang_bench(r);
  add_ik_bench(r);
  add_solve_bench(r);
  add_sim_bench(r);
  add_perception_bench(r);
  bench->callback([bench, list] {
    if (*list || bench->get_subcommands().empty()) {
      for (const CLI::App* s : bench->get_subcommands({}))
        std::cout << s->get_name() << "\t" << s->get_description() << "\n";
      if (!*list) exit_status() = 2;  // `rekep bench` with no name: show the list, but report misuse
    }
  });
}

}  // namespace rekep::app
