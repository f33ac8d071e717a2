// The two optimisers of the solvers: SciPy's dual annealing (written here: no Debian library has it) and
// NLopt's SLSQP (LD_SLSQP, the Kraft algorithm SciPy also wraps) with analytic gradients.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>

#include "solve/config.hpp"

namespace rekep::solve {

// f(x) for x of size n; writes ∂f/∂x (size n) when grad != nullptr. Must not throw; should not return NaN.
using Objective = std::function<double(const double* x, double* grad)>;
// The same f as a lazy evaluation: f(x) when f(x) < bound, else any v with bound ≤ v ≤ f(x) (up to rounding);
// e.g. a sum of nonnegative terms that stops once its running total reaches bound. Must not throw.
using BoundedObjective = std::function<double(const double* x, double bound)>;

struct OptimizeResult {
  Eigen::VectorXd x;       // best point found
  double value = 0.0;      // f(x)
  int evaluations = 0;     // objective calls (with or without gradient: one each)
  int iterations = 0;      // annealing: global iterations; SLSQP: unused
  int local_searches = 0;  // annealing: SLSQP runs started (reused ones included)
  int restarts = 0;        // annealing: re-annealings from a random point
  std::string message;     // why it stopped
};

// Local minimisation from x0 by SLSQP within [lower, upper] (bounds ignored when `bounded` is false). Returns
// the best evaluated point; NLopt's failure codes (roundoff, maxeval) end the search and are reported in message.
OptimizeResult slsqp_minimize(const Objective& f, const Eigen::VectorXd& x0, const Eigen::VectorXd& lower,
                              const Eigen::VectorXd& upper, const LocalSearchConfig& cfg, bool bounded = true);

// scipy.optimize.dual_annealing (SciPy 1.10-1.13's _dual_annealing.py, held to SciPy 1.10's statistics by
// tests/solve/test_optimize.cpp, MatchesSciPyStatisticsOverSeeds): generalised simulated annealing with the
// Tsallis visiting distribution, strategy chains of 2n moves, re-annealing below initial_temp · restart ratio,
// and (when `local` is non-null) SLSQP local searches after improvements. Stops at the call that reaches
// cfg.max_evaluations (a local search in progress finishes first). x0 (may be empty) is the first location.
// Deterministic for a given cfg.seed; f must be a function of x alone (with cfg.reuse_local_searches a local
// search from a point searched from before is not run again: its result and evaluation count are reused).
// evaluations counts the calls the budget charged, reused ones included. With `bounded` (and
// cfg.lazy_rejection) the strategy chain's candidates are evaluated by it, bounded where SciPy's acceptance
// probability is exactly zero: the same points, values, evaluation counts and result as without it (written
// here; a branch-and-bound style shortcut).
OptimizeResult dual_annealing(const Objective& f, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                              const Eigen::VectorXd& x0, const AnnealingConfig& cfg, const LocalSearchConfig* local,
                              const BoundedObjective* bounded = nullptr);

}  // namespace rekep::solve
