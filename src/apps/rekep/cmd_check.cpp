// `rekep check ANSWER.md|FOLDER|- [--keypoints K] [--inputs INPUTS.json [--grasped all|none|i,j] [--grad]]`:
// validate a constraint program and print it, or its errors; with --inputs also evaluate every constraint.
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "commands.hpp"
#include "lang/inputs.hpp"
#include "lang/program.hpp"

namespace rekep::app {

namespace {

struct CheckOptions {
  std::string path;
  int keypoints = 0;  // 0 = not given
  std::string inputs;
  std::string grasped = "none";
  bool grad = false;
  bool tape = false;
};

std::vector<lang::ConstraintInput> read_inputs(const std::string& path, int* k) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read the inputs file");
  return lang::parse_inputs(std::string(std::istreambuf_iterator<char>(in), {}), path, k);
}

std::vector<char> grasp_state(const std::string& spec, int k) {
  if (spec == "all") return std::vector<char>(static_cast<std::size_t>(k), 1);
  std::vector<char> held(static_cast<std::size_t>(k), 0);
  if (spec == "none" || spec.empty()) return held;
  std::stringstream ss(spec);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    int i = -1;
    try {
      i = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || i < 0 || i >= k)
      throw std::runtime_error("--grasped: '" + item + "' is not a keypoint index in 0.." + std::to_string(k - 1));
    held[static_cast<std::size_t>(i)] = 1;
  }
  return held;
}

void print_program(const lang::Program& p, bool tape) {
  std::cout << "program: " << p.num_stages << " stage" << (p.num_stages == 1 ? "" : "s") << ", "
            << (p.num_arms == 2 ? "bimanual" : "single-arm") << ", compiled for " << p.num_keypoints
            << " keypoints (indices used: 0.." << p.num_keypoints_used - 1 << ")\n";
  for (const std::string& c : p.comments)
    if (!c.empty()) std::cout << "  # " << c << "\n";
  static const char* arm_names[] = {"left arm", "right arm"};
  for (int s = 0; s < p.num_stages; ++s) {
    std::cout << "stage " << s + 1 << ":\n";
    for (int a = 0; a < p.num_arms; ++a) {
      const lang::ArmStage& as = p.at(s, a);
      const std::string ind = p.num_arms == 2 ? "    " : "  ";
      if (p.num_arms == 2) std::cout << "  " << arm_names[a] << ":\n";
      std::cout << ind << "grasp: "
                << (as.grasp_keypoint < 0 ? std::string("none") : "keypoint " + std::to_string(as.grasp_keypoint))
                << ", release at end: "
                << (as.release_keypoint < 0 ? std::string("none") : "keypoint " + std::to_string(as.release_keypoint))
                << "\n";
      for (int kind = 0; kind < 2; ++kind) {
        const auto& list = kind ? as.path : as.subgoal;
        std::cout << ind << (kind ? "path constraints" : "sub-goal constraints") << ":" << (list.empty() ? " none" : "")
                  << "\n";
        for (const lang::Constraint& c : list) {
          std::string uses;
          for (const auto& [on, what] : {std::pair{c.tape.depends_on_end_effector(), "end-effector"},
                                         std::pair{c.tape.depends_on_keypoints(), "keypoints"},
                                         std::pair{c.tape.depends_on_grasp(), "grasp state"}})
            if (on) {
              if (!uses.empty()) uses += ", ";
              uses += what;
            }
          std::cout << ind << "  " << c.name << "  (" << c.tape.num_nodes() << " ops; uses "
                    << (uses.empty() ? "nothing: constant" : uses) << ")\n";
          if (!c.docstring.empty()) std::cout << ind << "    \"" << c.docstring << "\"\n";
          if (tape) {
            std::istringstream l(c.tape.listing());
            std::string line;
            while (std::getline(l, line)) std::cout << ind << "      " << line << "\n";
          }
        }
      }
    }
  }
  for (const lang::Diagnostic& w : p.warnings) std::cout << w.format() << "\n";
}

void run_check(const CheckOptions& o) {
  int k = o.keypoints;
  std::vector<lang::ConstraintInput> inputs;
  if (!o.inputs.empty()) inputs = read_inputs(o.inputs, &k);
  lang::Program p;
  try {
    p = lang::load_program(o.path, k > 0 ? std::optional<int>(k) : std::nullopt);
  } catch (const lang::LangError& e) {
    std::cerr << e.what() << "\n";
    const std::size_t n = e.diagnostics().size();
    std::cerr << n << " error" << (n == 1 ? "" : "s") << "\n";
    exit_status() = 1;
    return;
  }
  if (o.inputs.empty()) {
    print_program(p, o.tape);
    return;
  }
  const std::vector<char> held = grasp_state(o.grasped, p.num_keypoints);
  lang::Workspace ws(p.workspace_size());
  nlohmann::json out = nlohmann::json::array();
  std::vector<double> dee(3), dkp(static_cast<std::size_t>(3 * p.num_keypoints));
  for (const lang::ConstraintInput& in : inputs) {
    nlohmann::json row = nlohmann::json::object();
    for (const lang::Constraint* c : p.all()) {
      if (!o.grad) {
        row[c->name] = c->tape.value(in.end_effector.data(), in.keypoints.data(), held, ws);
        continue;
      }
      const double v = c->tape.gradient(in.end_effector.data(), in.keypoints.data(), held, ws, dee.data(), dkp.data());
      nlohmann::json g = nlohmann::json::array();
      for (int r = 0; r < p.num_keypoints; ++r)
        g.push_back({dkp[static_cast<std::size_t>(3 * r)], dkp[static_cast<std::size_t>(3 * r + 1)],
                     dkp[static_cast<std::size_t>(3 * r + 2)]});
      row[c->name] = {{"value", v}, {"grad_end_effector", dee}, {"grad_keypoints", g}};
    }
    out.push_back(std::move(row));
  }
  std::cout << out.dump(2) << "\n";
}

}  // namespace

void add_check_command(CLI::App& app) {
  auto o = std::make_shared<CheckOptions>();
  CLI::App* c = app.add_subcommand(
      "check", "validate a constraint program (VLM answer, cached folder, or - for stdin) and print it or its errors");
  c->add_option("program", o->path,
                "ANSWER.md, a bare code file, a cached folder (metadata.json + stage*_constraints.txt), or -")
      ->required();
  c->add_option("--keypoints,-k", o->keypoints, "number K of proposed keypoints: every index is checked against it")
      ->check(CLI::Range(1, 64));
  c->add_option(
      "--inputs", o->inputs,
      "evaluate on INPUTS.json, an array of {\"end_effector\": [x,y,z], \"keypoints\": [[x,y,z], ...]}; prints JSON");
  c->add_option("--grasped", o->grasped, "what get_grasping_cost_by_keypoint_idx sees: all, none (default) or i,j,...");
  c->add_flag("--grad", o->grad, "with --inputs: also print the gradient w.r.t. end-effector and keypoints");
  c->add_flag("--tape", o->tape, "print each constraint's compiled tape");
  c->callback([o] { run_check(*o); });
}

}  // namespace rekep::app
