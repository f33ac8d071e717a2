#include "solve/optimize.hpp"

#include <nlopt.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

namespace rekep::solve {

namespace {

struct SlsqpData {
  const Objective* f;
  Eigen::VectorXd best_x;
  double best = std::numeric_limits<double>::infinity();
  int evaluations = 0;
};

double slsqp_callback(unsigned n, const double* x, double* grad, void* data) {
  auto* d = static_cast<SlsqpData*>(data);
  ++d->evaluations;
  double v = (*d->f)(x, grad);
  if (!std::isfinite(v)) {  // keep NLopt's line search away from the non-finite region
    v = std::numeric_limits<double>::max() / 4;
    if (grad)
      for (unsigned i = 0; i < n; ++i) grad[i] = 0.0;
  }
  if (v < d->best) {
    d->best = v;
    d->best_x = Eigen::Map<const Eigen::VectorXd>(x, n);
  }
  return v;
}

const char* nlopt_message(nlopt_result r) {
  switch (r) {
    case NLOPT_SUCCESS: return "success";
    case NLOPT_STOPVAL_REACHED: return "stopval reached";
    case NLOPT_FTOL_REACHED: return "ftol reached";
    case NLOPT_XTOL_REACHED: return "xtol reached";
    case NLOPT_MAXEVAL_REACHED: return "maximum evaluations reached";
    case NLOPT_MAXTIME_REACHED: return "maximum time reached";
    case NLOPT_ROUNDOFF_LIMITED: return "roundoff limited (converged)";
    case NLOPT_FORCED_STOP: return "forced stop";
    case NLOPT_OUT_OF_MEMORY: return "out of memory";
    case NLOPT_INVALID_ARGS: return "invalid arguments";
    default: return "failure";
  }
}

}  // namespace

OptimizeResult slsqp_minimize(const Objective& f, const Eigen::VectorXd& x0, const Eigen::VectorXd& lower,
                              const Eigen::VectorXd& upper, const LocalSearchConfig& cfg, bool bounded) {
  const auto n = unsigned(x0.size());
  SlsqpData data{&f, x0, std::numeric_limits<double>::infinity(), 0};
  OptimizeResult r;
  nlopt_opt opt = nlopt_create(NLOPT_LD_SLSQP, n);
  Eigen::VectorXd x = x0;
  if (bounded) {
    x = x.cwiseMax(lower).cwiseMin(upper);
    nlopt_set_lower_bounds(opt, lower.data());
    nlopt_set_upper_bounds(opt, upper.data());
  }
  nlopt_set_min_objective(opt, slsqp_callback, &data);
  nlopt_set_ftol_abs(opt, cfg.ftol_abs);
  nlopt_set_xtol_rel(opt, 1e-10);  // NLopt 2.7.1 needs a tolerance set (toolchain-notes §2)
  nlopt_set_maxeval(opt, std::max(1, cfg.max_evaluations));
  double fx = 0.0;
  const nlopt_result code = nlopt_optimize(opt, x.data(), &fx);
  nlopt_destroy(opt);
  r.message = nlopt_message(code);
  r.evaluations = data.evaluations;
  if (data.evaluations == 0) {  // NLopt refused to start (invalid arguments): report the start point
    r.x = x;
    r.value = f(x.data(), nullptr);
    r.evaluations = 1;
  } else {
    r.x = data.best_x;
    r.value = data.best;
  }
  return r;
}

namespace {

// SciPy's VisitingDistribution, EnergyState and StrategyChain, one state object.
class Annealer {
 public:
  Annealer(const Objective& f, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, const AnnealingConfig& cfg,
           const LocalSearchConfig* local, const BoundedObjective* bounded)
      : f_(f), bounded_(cfg.lazy_rejection && cfg.accept < 1.0 ? bounded : nullptr), lo_(lo), hi_(hi), range_(hi - lo),
        cfg_(cfg), local_(local), rng_(std::uint64_t(cfg.seed)), n_(int(lo.size())), k_(100 * n_) {
    const double q = cfg.visit_param;
    factor2_ = std::exp((4.0 - q) * std::log(q - 1.0));
    factor3_ = std::exp((2.0 - q) * std::log(2.0) / (q - 1.0));
    factor4p_ = std::sqrt(M_PI) * factor2_ / (factor3_ * (3.0 - q));
    factor5_ = 1.0 / (q - 1.0) - 0.5;
    const double d1 = 2.0 - factor5_;
    factor6_ = M_PI * (1.0 - factor5_) / std::sin(M_PI * (1.0 - factor5_)) / std::exp(std::lgamma(d1));
    visit_.resize(n_);
    current_.resize(n_);
  }

  OptimizeResult run(const Eigen::VectorXd& x0) {
    reset(x0.size() == n_ ? &x0 : nullptr);
    emin_ = current_e_;
    xmin_ = current_;
    const double q = cfg_.visit_param;
    const double t1 = std::exp((q - 1.0) * std::log(2.0)) - 1.0;
    const double t_restart = cfg_.initial_temp * cfg_.restart_temp_ratio;
    int iteration = 0;
    std::string message;
    bool stop = false;
    while (!stop) {
      for (int i = 0; i < cfg_.max_iterations; ++i) {
        const double s = double(i) + 2.0;
        const double t2 = std::exp((q - 1.0) * std::log(s)) - 1.0;
        const double temperature = cfg_.initial_temp * t1 / t2;
        if (iteration >= cfg_.max_iterations) {
          message = "maximum number of iterations reached";
          stop = true;
          break;
        }
        if (temperature < t_restart) {  // re-annealing from a random location
          reset(nullptr);
          ++restarts_;
          break;
        }
        if (chain(i, temperature)) {
          message = "maximum number of function calls reached during annealing";
          stop = true;
          break;
        }
        if (local_ && local_search()) {
          message = "maximum number of function calls reached during local search";
          stop = true;
          break;
        }
        ++iteration;
      }
      if (cfg_.max_iterations <= 0) break;
    }
    OptimizeResult r;
    r.x = xbest_;
    r.value = ebest_;
    r.evaluations = nfev_;
    r.iterations = iteration;
    r.local_searches = local_searches_;
    r.restarts = restarts_;
    r.message = message;
    return r;
  }

 private:
  double eval(const Eigen::VectorXd& x) {
    ++nfev_;
    return f_(x.data(), nullptr);
  }
  // A strategy-chain candidate. accept_reject accepts e ≥ current_e_ with probability
  // (1 − (1 − q_a)(e − current_e_)/T_step)^(1/(1 − q_a)), exactly 0 once e ≥ current_e_ + T_step/(1 − q_a): a
  // candidate costlier than that (plus a rounding margin) is rejected whatever its exact cost, so the bounded
  // objective may stop there. screened_ records that e may be such a lower bound.
  double eval_candidate(const Eigen::VectorXd& x) {
    screened_ = false;
    if (!bounded_) return eval(x);
    const double threshold = current_e_ + temperature_step_ / (1.0 - cfg_.accept);
    const double bound = threshold + 1e-9 * (1.0 + std::fabs(threshold));
    ++nfev_;
    const double e = (*bounded_)(x.data(), std::isfinite(bound) ? bound : INFINITY);
    screened_ = e >= bound;
    return e;
  }
  bool budget_spent() const { return nfev_ >= cfg_.max_evaluations; }
  double uniform() { return std::uniform_real_distribution<double>(0.0, 1.0)(rng_); }
  double normal() { return normal_(rng_); }

  // EnergyState.reset: start at x0 or a uniform random point; retry random points while f is not finite.
  void reset(const Eigen::VectorXd* x0) {
    if (x0)
      current_ = *x0;
    else
      for (int d = 0; d < n_; ++d) current_[d] = lo_[d] + uniform() * range_[d];
    for (int tries = 0;; ++tries) {
      current_e_ = eval(current_);
      if (std::isfinite(current_e_) || tries >= 1000 || budget_spent()) break;
      for (int d = 0; d < n_; ++d) current_[d] = lo_[d] + uniform() * range_[d];
    }
    if (!have_best_) {
      have_best_ = true;
      ebest_ = current_e_;
      xbest_ = current_;
    }
  }

  // VisitingDistribution.visit_fn for one coordinate.
  double visit_fn(double temperature) {
    const double q = cfg_.visit_param;
    double x = normal();
    const double y = normal();
    const double factor1 = std::exp(std::log(temperature) / (q - 1.0));
    const double factor4 = factor4p_ * factor1;
    x *= std::exp(-(q - 1.0) * std::log(factor6_ / factor4) / (3.0 - q));
    const double den = std::exp((q - 1.0) * std::log(std::fabs(y)) / (3.0 - q));
    return x / den;
  }

  double wrap(double v, int d) const {  // back into [lo, hi) by periodic folding, as SciPy
    const double a = v - lo_[d];
    const double b = std::fmod(a, range_[d]) + range_[d];
    double r = std::fmod(b, range_[d]) + lo_[d];
    if (std::fabs(r - lo_[d]) < 1e-10) r += 1e-10;
    return r;
  }

  // VisitingDistribution.visiting: all coordinates for step < n, else coordinate step − n.
  void visiting(int step, double temperature) {
    constexpr double tail = 1e8;
    if (step < n_) {
      for (int d = 0; d < n_; ++d) visit_[d] = visit_fn(temperature);
      const double upper_sample = uniform(), lower_sample = uniform();
      for (int d = 0; d < n_; ++d) {
        double v = visit_[d];
        if (v > tail) v = tail * upper_sample;
        if (v < -tail) v = -tail * lower_sample;
        visit_[d] = wrap(v + current_[d], d);
      }
    } else {
      visit_ = current_;
      double v = visit_fn(temperature);
      if (v > tail)
        v = tail * uniform();
      else if (v < -tail)
        v = -tail * uniform();
      const int d = step - n_;
      visit_[d] = wrap(v + current_[d], d);
    }
  }

  void accept_reject(int j, double e) {
    const double r = uniform();
    if (screened_ && r <= 0.0) e = f_(visit_.data(), nullptr);  // accepted at probability 0: its exact cost
    const double pqv_temp = 1.0 - ((1.0 - cfg_.accept) * (e - current_e_) / temperature_step_);
    const double pqv = pqv_temp <= 0.0 ? 0.0 : std::exp(std::log(pqv_temp) / (1.0 - cfg_.accept));
    if (r <= pqv) {
      current_e_ = e;
      current_ = visit_;
      xmin_ = current_;
    }
    if (not_improved_idx_ >= not_improved_max_idx_) {
      if (j == 0 || current_e_ < emin_) {
        emin_ = current_e_;
        xmin_ = current_;
      }
    }
  }

  // StrategyChain.run; true when the evaluation budget is spent.
  bool chain(int step, double temperature) {
    temperature_step_ = temperature / double(step + 1);
    ++not_improved_idx_;
    for (int j = 0; j < 2 * n_; ++j) {
      if (j == 0) improved_ = step == 0;
      visiting(j, temperature);
      const double e = eval_candidate(visit_);
      if (e < current_e_) {
        current_e_ = e;
        current_ = visit_;
        if (e < ebest_) {
          ebest_ = e;
          xbest_ = visit_;
          improved_ = true;
          not_improved_idx_ = 0;
        }
      } else {
        accept_reject(j, e);
      }
      if (budget_spent()) return true;
    }
    return false;
  }

  // LocalSearchWrapper.local_search: the SLSQP result only if finite, in bounds and better. SciPy's annealing
  // often starts a local search again from the very same point (its best unchanged); f and SLSQP being
  // deterministic, such a run is looked up instead of repeated, its evaluations still charged to the budget
  // (cfg.reuse_local_searches).
  bool local_minimize(Eigen::VectorXd& x, double& e) {
    const OptimizeResult* known = nullptr;
    if (cfg_.reuse_local_searches)
      for (const LocalRun& run : local_runs_)
        if (std::memcmp(run.start.data(), x.data(), sizeof(double) * std::size_t(n_)) == 0) {
          known = &run.result;
          break;
        }
    ++local_searches_;
    const OptimizeResult r = known ? *known : slsqp_minimize(f_, x, lo_, hi_, *local_, local_->bounded);
    if (!known && cfg_.reuse_local_searches) local_runs_.push_back({x, r});
    nfev_ += r.evaluations;
    const bool valid = r.x.allFinite() && std::isfinite(r.value) && (r.x.array() >= lo_.array()).all() &&
                       (r.x.array() <= hi_.array()).all();
    if (valid && r.value < e) {
      x = r.x;
      e = r.value;
      return true;
    }
    return false;
  }

  // StrategyChain.local_search; true when the evaluation budget is spent.
  bool local_search() {
    if (improved_) {
      Eigen::VectorXd x = xbest_;
      double e = ebest_;
      if (local_minimize(x, e) && e < ebest_) {
        not_improved_idx_ = 0;
        ebest_ = e;
        xbest_ = x;
        current_e_ = e;
        current_ = x;
      }
      if (budget_spent()) return true;
    }
    // SciPy's probabilistic local search. With its K = 100 n the guard is never true, so SciPy draws no random
    // number here and searches only after an improvement or n chains without one; kept as SciPy writes it.
    bool do_ls = false;
    if (k_ < 90 * n_) {
      const double pls = std::exp(k_ * (ebest_ - current_e_) / temperature_step_);
      if (pls >= uniform()) do_ls = true;
    }
    if (not_improved_idx_ >= not_improved_max_idx_) do_ls = true;
    if (do_ls) {
      Eigen::VectorXd x = xmin_;
      double e = emin_;
      local_minimize(x, e);
      xmin_ = x;
      emin_ = e;
      not_improved_idx_ = 0;
      not_improved_max_idx_ = n_;
      if (e < ebest_) {
        ebest_ = e;
        xbest_ = x;
        current_e_ = e;
        current_ = x;
      }
      if (budget_spent()) return true;
    }
    return false;
  }

  struct LocalRun {
    Eigen::VectorXd start;
    OptimizeResult result;
  };
  const Objective& f_;
  const BoundedObjective* bounded_;
  std::vector<LocalRun> local_runs_;
  Eigen::VectorXd lo_, hi_, range_;
  AnnealingConfig cfg_;
  const LocalSearchConfig* local_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  int n_;
  double factor2_, factor3_, factor4p_, factor5_, factor6_;
  Eigen::VectorXd visit_, current_, xbest_, xmin_;
  double current_e_ = 0.0, ebest_ = 0.0, emin_ = 0.0, temperature_step_ = 1.0;
  bool have_best_ = false, improved_ = false, screened_ = false;
  int nfev_ = 0, not_improved_idx_ = 0, not_improved_max_idx_ = 1000;
  int local_searches_ = 0, restarts_ = 0;
  int k_;  // SciPy's StrategyChain.K
};

}  // namespace

OptimizeResult dual_annealing(const Objective& f, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                              const Eigen::VectorXd& x0, const AnnealingConfig& cfg, const LocalSearchConfig* local,
                              const BoundedObjective* bounded) {
  Annealer a(f, lower, upper, cfg, local, bounded);
  return a.run(x0);
}

}  // namespace rekep::solve
