#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "solve/optimize.hpp"

using namespace rekep::solve;

namespace {

// Standard global-optimisation test functions with their known minima (value 0 at the origin unless noted).
double rastrigin(const double* x, double* g, int n) {
  double f = 10.0 * n;
  for (int i = 0; i < n; ++i) {
    f += x[i] * x[i] - 10.0 * std::cos(2 * M_PI * x[i]);
    if (g) g[i] = 2 * x[i] + 20 * M_PI * std::sin(2 * M_PI * x[i]);
  }
  return f;
}

double ackley(const double* x, double* g, int n) {
  double s2 = 0, sc = 0;
  for (int i = 0; i < n; ++i) {
    s2 += x[i] * x[i];
    sc += std::cos(2 * M_PI * x[i]);
  }
  const double r = std::sqrt(s2 / n);
  const double e1 = std::exp(-0.2 * r), e2 = std::exp(sc / n);
  if (g)
    for (int i = 0; i < n; ++i)
      g[i] = (r > 1e-300 ? 20 * 0.2 * e1 * x[i] / (n * r) : 0.0) + e2 * 2 * M_PI * std::sin(2 * M_PI * x[i]) / n;
  return -20 * e1 - e2 + 20 + M_E;
}

// Styblinski–Tang: minimum −39.16617 n at x_i = −2.903534.
double styblinski_tang(const double* x, double* g, int n) {
  double f = 0;
  for (int i = 0; i < n; ++i) {
    f += 0.5 * (std::pow(x[i], 4) - 16 * x[i] * x[i] + 5 * x[i]);
    if (g) g[i] = 0.5 * (4 * std::pow(x[i], 3) - 32 * x[i] + 5);
  }
  return f;
}

Objective wrap(double (*fn)(const double*, double*, int), int n) {
  return [fn, n](const double* x, double* g) { return fn(x, g, n); };
}

}  // namespace

TEST(DualAnnealing, FindsGlobalMinimaOfStandardFunctions) {
  struct Case {
    const char* name;
    double (*fn)(const double*, double*, int);
    double lo, hi, fmin, xstar;
  };
  const Case cases[] = {{"rastrigin", rastrigin, -5.12, 5.12, 0.0, 0.0},
                        {"ackley", ackley, -32.768, 32.768, 0.0, 0.0},
                        {"styblinski_tang", styblinski_tang, -5.0, 5.0, -39.16617 * 6, -2.903534}};
  const LocalSearchConfig local;
  for (const Case& c : cases) {
    const int n = 6;
    AnnealingConfig cfg;
    cfg.max_evaluations = 20000;
    const Eigen::VectorXd lo = Eigen::VectorXd::Constant(n, c.lo), hi = Eigen::VectorXd::Constant(n, c.hi);
    const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(n, c.hi * 0.7);
    const OptimizeResult r = dual_annealing(wrap(c.fn, n), lo, hi, x0, cfg, &local);
    EXPECT_NEAR(r.value, c.fmin, 1e-4) << c.name;
    EXPECT_LT((r.x - Eigen::VectorXd::Constant(n, c.xstar)).cwiseAbs().maxCoeff(), 1e-3) << c.name;
    EXPECT_LE(r.evaluations, cfg.max_evaluations + local.max_evaluations) << c.name;
  }
}

TEST(DualAnnealing, DeterministicForASeedAndRespectsTheBudget) {
  AnnealingConfig cfg;
  cfg.max_evaluations = 3000;
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(4, -5.12), hi = -lo;
  const LocalSearchConfig local;
  const OptimizeResult a = dual_annealing(wrap(rastrigin, 4), lo, hi, Eigen::VectorXd(), cfg, &local);
  const OptimizeResult b = dual_annealing(wrap(rastrigin, 4), lo, hi, Eigen::VectorXd(), cfg, &local);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_GE(a.evaluations, cfg.max_evaluations);
  // Without local search the budget stops annealing exactly at the call that reaches it.
  const OptimizeResult c = dual_annealing(wrap(rastrigin, 4), lo, hi, Eigen::VectorXd(), cfg, nullptr);
  EXPECT_EQ(c.evaluations, cfg.max_evaluations);
  EXPECT_TRUE((c.x.array() >= lo.array()).all() && (c.x.array() <= hi.array()).all());
  cfg.seed = 1;
  const OptimizeResult d = dual_annealing(wrap(rastrigin, 4), lo, hi, Eigen::VectorXd(), cfg, nullptr);
  EXPECT_NE(c.x, d.x);
}

TEST(DualAnnealing, LazyRejectionSearchesExactlyTheSame) {
  // Rastrigin as a sum of nonnegative terms, evaluated lazily: it stops once the running sum reaches the bound,
  // else returns the function's own value (as the solvers' objectives: their full sum in its usual order).
  const int n = 4;
  int stopped = 0;
  const BoundedObjective lazy = [&](const double* x, double bound) {
    double f = 0;
    for (int i = 0; i < n; ++i) {
      f += 10.0 + x[i] * x[i] - 10.0 * std::cos(2 * M_PI * x[i]);
      if (f >= bound) {
        ++stopped;
        return f;
      }
    }
    return rastrigin(x, nullptr, n);
  };
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(n, -5.12), hi = -lo;
  const LocalSearchConfig local;
  for (const LocalSearchConfig* ls : {&local, static_cast<const LocalSearchConfig*>(nullptr)}) {
    AnnealingConfig cfg;
    cfg.max_evaluations = 3000;
    const OptimizeResult full = dual_annealing(wrap(rastrigin, n), lo, hi, Eigen::VectorXd(), cfg, ls);
    stopped = 0;
    const OptimizeResult fast = dual_annealing(wrap(rastrigin, n), lo, hi, Eigen::VectorXd(), cfg, ls, &lazy);
    EXPECT_GT(stopped, 100) << "the bound should cut most candidates short";
    EXPECT_EQ(fast.x, full.x);
    EXPECT_EQ(fast.value, full.value);
    EXPECT_EQ(fast.evaluations, full.evaluations);
    EXPECT_EQ(fast.iterations, full.iterations);
    cfg.lazy_rejection = false;  // the switch: the bounded objective is not used at all
    stopped = 0;
    const OptimizeResult off = dual_annealing(wrap(rastrigin, n), lo, hi, Eigen::VectorXd(), cfg, ls, &lazy);
    EXPECT_EQ(stopped, 0);
    EXPECT_EQ(off.x, full.x);
  }
}

TEST(DualAnnealing, ReusedLocalSearchesSearchExactlyTheSame) {
  // Local searches restart from unchanged best points: reused, they give the same search with fewer calls.
  const int n = 4;
  int calls = 0;
  const Objective f = [&](const double* x, double* g) {
    ++calls;
    return rastrigin(x, g, n);
  };
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(n, -5.12), hi = -lo;
  const LocalSearchConfig local;
  AnnealingConfig cfg;
  cfg.max_evaluations = 4000;
  cfg.restart_temp_ratio = 0.05;  // frequent re-annealing, each restart searching again from the best point
  const OptimizeResult reused = dual_annealing(f, lo, hi, Eigen::VectorXd(), cfg, &local);
  const int reused_calls = std::exchange(calls, 0);
  cfg.reuse_local_searches = false;
  const OptimizeResult every = dual_annealing(f, lo, hi, Eigen::VectorXd(), cfg, &local);
  EXPECT_EQ(reused.x, every.x);
  EXPECT_EQ(reused.value, every.value);
  EXPECT_EQ(reused.evaluations, every.evaluations);  // the budget charged the same
  EXPECT_EQ(reused.iterations, every.iterations);
  EXPECT_EQ(calls, every.evaluations);
  EXPECT_LT(reused_calls, calls);  // and some local searches were not run again
}

namespace {

double mean_of(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / double(v.size()); }

double fraction_below(const std::vector<double>& v, double threshold) {
  return double(std::count_if(v.begin(), v.end(), [&](double b) { return b < threshold; })) / double(v.size());
}

}  // namespace

// The annealer's behaviour against SciPy 1.10's over 100 seeds each (tests/data/solve/make_annealing_fixture.py:
// the same functions, bounds, x0, budgets, bounded SLSQP local searches with analytic gradients). The random
// streams differ, so the distributions are compared: mean local searches, re-annealings, iterations and
// evaluations, and the share of seeds that reach the global minimum. An annealer that searches locally after
// every chain (SciPy's K read as 0) runs ~60× SciPy's local searches on Rastrigin-6 and fails here.
TEST(DualAnnealing, MatchesSciPyStatisticsOverSeeds) {
  std::ifstream in(REKEP_TEST_DATA "/solve/annealing_fixture.json");
  ASSERT_TRUE(in) << "missing " REKEP_TEST_DATA "/solve/annealing_fixture.json";
  const nlohmann::json fixture = nlohmann::json::parse(in);
  const int seeds = fixture["seeds"];
  for (const nlohmann::json& c : fixture["cases"]) {
    const std::string name = c["name"], function = c["function"];
    const int n = c["n"];
    const bool rastrigin_case = function == "rastrigin";
    const double half = rastrigin_case ? 5.12 : 5.0;
    const Objective f = wrap(rastrigin_case ? rastrigin : styblinski_tang, n);
    const double fmin = rastrigin_case ? 0.0 : -39.16617 * n;
    const Eigen::VectorXd lo = Eigen::VectorXd::Constant(n, -half), hi = -lo;
    const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(n, 0.7 * half);
    AnnealingConfig cfg;
    cfg.max_evaluations = c["max_evaluations"];
    cfg.restart_temp_ratio = c["restart_temp_ratio"];
    const LocalSearchConfig local;
    std::vector<double> searches, restarts, iterations, evaluations, best;
    for (int seed = 0; seed < seeds; ++seed) {
      cfg.seed = seed;
      const OptimizeResult r = dual_annealing(f, lo, hi, x0, cfg, c["local_search"] ? &local : nullptr);
      searches.push_back(r.local_searches);
      restarts.push_back(r.restarts);
      iterations.push_back(r.iterations);
      evaluations.push_back(r.evaluations);
      best.push_back(r.value);
    }
    const auto scipy = [&](const char* key) { return mean_of(c[key].get<std::vector<double>>()); };
    EXPECT_NEAR(mean_of(evaluations), scipy("evaluations"), 0.02 * scipy("evaluations")) << name;
    if (scipy("restarts") < 1.0) {
      // Local searches: within a quarter of SciPy's mean, or one search when SciPy's mean is small.
      EXPECT_NEAR(mean_of(searches), scipy("local_searches"), std::max(1.0, 0.25 * scipy("local_searches"))) << name;
      EXPECT_NEAR(mean_of(restarts), scipy("restarts"), 0.5) << name;
      EXPECT_NEAR(mean_of(iterations), scipy("iterations"), 0.1 * scipy("iterations")) << name;
    } else {
      // Frequent re-annealing: each restart's first chain ends in a local search from the best point. NLopt's
      // SLSQP spends 7-25 calls to stop at a point SciPy's SLSQP stops at in one, so the budget holds fewer
      // restarts here; per restart, the annealer must run SciPy's iterations and local searches.
      EXPECT_NEAR(mean_of(iterations) / mean_of(restarts), scipy("iterations") / scipy("restarts"),
                  0.1 * scipy("iterations") / scipy("restarts"))
          << name;
      EXPECT_NEAR(mean_of(searches) / mean_of(restarts), scipy("local_searches") / scipy("restarts"), 0.1) << name;
    }
    const double tol = 1e-3 * std::max(1.0, std::fabs(fmin));
    const std::vector<double> scipy_best = c["best"].get<std::vector<double>>();
    EXPECT_NEAR(fraction_below(best, fmin + tol), fraction_below(scipy_best, fmin + tol), 0.2) << name;
  }
}

TEST(Slsqp, ConvergesOnABoundedQuadraticAndStopsAtTheBound) {
  const Objective f = [](const double* x, double* g) {
    if (g) {
      g[0] = 2 * (x[0] - 0.3);
      g[1] = 2 * (x[1] - 2.0);
    }
    return (x[0] - 0.3) * (x[0] - 0.3) + (x[1] - 2.0) * (x[1] - 2.0);
  };
  const Eigen::VectorXd lo = -Eigen::VectorXd::Ones(2), hi = Eigen::VectorXd::Ones(2);
  const OptimizeResult r = slsqp_minimize(f, Eigen::Vector2d(-0.9, -0.9), lo, hi, LocalSearchConfig{});
  EXPECT_NEAR(r.x[0], 0.3, 1e-5);
  EXPECT_NEAR(r.x[1], 1.0, 1e-9);
  EXPECT_NEAR(r.value, 1.0, 1e-8);
  EXPECT_LT(r.evaluations, 50);
}
