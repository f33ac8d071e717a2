// Check a constraint program and evaluate each constraint: `check_program [ANSWER_OR_FOLDER]` (default: the
// pen task's cached program from the installed data, share/rekep/tasks/pen/program.md).
#include <iostream>

#include "lang/program.hpp"
#include "robot/data_path.hpp"
#include "solve/lang_constraint.hpp"

int main(int argc, char** argv) {
  using namespace rekep;
  const std::string path =
      argc > 1 ? argv[1] : robot::find_data("tasks/pen/program.md", "the pen task's program").string();
  try {
    const lang::Program program = lang::load_program(path);
    std::cout << path << ": " << program.num_stages << " stages, " << program.num_keypoints << " keypoints\n";
    // Every constraint at the end-effector (0, 0, 0.1) and keypoints on a line, with its gradient.
    const int k = program.num_keypoints;
    std::vector<double> ee{0.0, 0.0, 0.1}, kp(3 * std::size_t(k)), d_ee(3), d_kp(kp.size());
    for (int i = 0; i < k; ++i) kp[3 * std::size_t(i)] = 0.05 * i;
    for (const lang::Constraint* c : program.all()) {
      solve::LangConstraint f(*c, std::vector<char>(std::size_t(k), 0));
      const double v = f.evaluate(ee.data(), kp.data(), k, d_ee.data(), d_kp.data());
      std::cout << "  " << c->name << " (" << c->file << ":" << c->line << ") = " << v << ", d/d ee = [" << d_ee[0]
                << ", " << d_ee[1] << ", " << d_ee[2] << "]\n";
    }
  } catch (const lang::LangError& e) {  // every diagnostic as file:line:col: error: …
    std::cerr << e.what() << "\n";
    return 1;
  }
}
