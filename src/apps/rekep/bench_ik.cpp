// `rekep bench ik [--poses N] [--seed reset|nearby] [--config YAML]`: the Panda IK on random reachable poses (FK
// of uniform random joints within the limits), seeded from the reset posture (`--seed reset`, the default) or from
// the solution's joints perturbed by N(0, 0.2 rad) per joint (`--seed nearby`, as in closed-loop use where the seed
// is the current posture), with the `ik` section of the YAML over the defaults. Also the closed-form solver
// (robot::PandaClosedForm) on the same poses at their joint 7: time per call (all branches).
#include <time.h>

#include <chrono>
#include <memory>
#include <random>
#include <sstream>

#include "bench.hpp"
#include "commands.hpp"
#include "config/config.hpp"
#include "robot/panda_closed_form.hpp"
#include "robot/panda_ik.hpp"

namespace rekep::app {

namespace {

// CPU time of this thread (µs): on a shared machine it is steadier than wall time.
double thread_cpu_us() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) * 1e-3;
}

struct IkBenchOptions {
  int poses = 10000;
  std::string seed = "reset";
  std::string config_file;  // section ik over the defaults
};

}  // namespace

void add_ik_bench(BenchRegistry& r) {
  auto opt = std::make_shared<IkBenchOptions>();
  CLI::App* sub = r.add("ik", "Panda IK on random reachable poses: success rate and time per solve", [opt] {
    const Config cfg = config::load_file_if_given(opt->config_file);
    const robot::PandaIk ik(std::make_shared<const robot::PandaModel>(), cfg.ik);
    const robot::PandaModel& arm = ik.arm();
    std::mt19937 rng(0);
    std::normal_distribution<double> noise(0.0, 0.2);
    std::vector<double> us, cpu;
    us.reserve(static_cast<std::size_t>(opt->poses));
    cpu.reserve(static_cast<std::size_t>(opt->poses));
    std::vector<math::Pose> targets;
    std::vector<double> q7s;
    int solved = 0;
    long iterations = 0, restarts = 0;
    double worst_pos = 0, worst_rot = 0;
    for (int k = 0; k < opt->poses; ++k) {
      robot::Joints q;
      for (int j = 0; j < robot::kArmDof; ++j)
        q[j] = std::uniform_real_distribution<double>(arm.lower()[j], arm.upper()[j])(rng);
      const math::Pose target = ik.forward(q);
      targets.push_back(target);
      q7s.push_back(q[6]);
      Eigen::VectorXd seed = ik.reset_posture();
      if (opt->seed == "nearby")
        for (int j = 0; j < robot::kArmDof; ++j) seed[j] = q[j] + noise(rng);
      const double c0 = thread_cpu_us();
      const auto t0 = std::chrono::steady_clock::now();
      const robot::IkResult res = ik.solve(target, seed);
      const auto t1 = std::chrono::steady_clock::now();
      cpu.push_back(thread_cpu_us() - c0);
      us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      iterations += res.iterations;
      restarts += res.restarts;
      if (res.success) {
        ++solved;
        worst_pos = std::max(worst_pos, res.position_error);
        worst_rot = std::max(worst_rot, res.orientation_error);
      }
    }
    const robot::PandaClosedForm closed_form(arm);
    robot::Joints sols[robot::PandaClosedForm::kMaxSolutions];
    long branches = 0;
    int found = 0;
    const auto c0 = std::chrono::steady_clock::now();
    for (std::size_t k = 0; k < targets.size(); ++k) {
      const int m = closed_form.solve(targets[k], q7s[k], sols);
      branches += m;
      found += m > 0;
    }
    const double cf_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - c0).count() /
                         double(targets.size());
    double mean = 0, mean_cpu = 0;
    for (double t : us) mean += t / static_cast<double>(us.size());
    for (double t : cpu) mean_cpu += t / static_cast<double>(cpu.size());
    const double n = opt->poses;
    BenchReport rep;
    rep.figures = {{"poses", opt->poses},
                   {"seed", opt->seed},
                   {"success_rate", solved / n},
                   {"mean_us", mean},
                   {"median_us", median(us)},
                   {"p95_us", percentile(us, 95)},
                   {"max_us", percentile(us, 100)},
                   {"mean_cpu_us", mean_cpu},
                   {"p95_cpu_us", percentile(cpu, 95)},
                   {"mean_iterations", iterations / n},
                   {"mean_restarts", restarts / n},
                   {"worst_position_error_m", worst_pos},
                   {"worst_orientation_error_rad", worst_rot},
                   {"position_tolerance_m", ik.config().position_tolerance},
                   {"orientation_tolerance_rad", ik.config().orientation_tolerance},
                   {"closed_form_us", cf_us},
                   {"closed_form_found_rate", found / n},
                   {"closed_form_mean_branches", double(branches) / n}};
    std::ostringstream t;
    t << "Panda IK, " << opt->poses << " random reachable poses, seed = " << opt->seed
      << (opt->seed == "nearby" ? " (solution joints + N(0, 0.2 rad))" : " (reset posture)") << "\n"
      << "success rate       " << 100.0 * solved / n << " %\n"
      << "wall mean / median " << mean << " / " << median(us) << " us\n"
      << "p95 / max          " << percentile(us, 95) << " / " << percentile(us, 100) << " us\n"
      << "thread CPU mean/p95 " << mean_cpu << " / " << percentile(cpu, 95) << " us\n"
      << "iterations, mean   " << iterations / n << "  (restarts " << restarts / n << ")\n"
      << "worst error (ok)   " << worst_pos << " m, " << worst_rot << " rad  (tolerances "
      << ik.config().position_tolerance << " m, " << ik.config().orientation_tolerance << " rad)\n"
      << "closed form        " << cf_us << " us a call at the pose's joint 7, solved " << 100.0 * found / n << " %, "
      << double(branches) / n << " branches on average\n";
    rep.table = t.str();
    return rep;
  });
  sub->add_option("--poses", opt->poses, "number of random target poses")->check(CLI::PositiveNumber);
  sub->add_option("--config", opt->config_file, "YAML over the defaults (section ik)")->check(CLI::ExistingFile);
  sub->add_option("--seed", opt->seed, "seed of each solve: reset | nearby")->check(CLI::IsMember({"reset", "nearby"}));
}

}  // namespace rekep::app
