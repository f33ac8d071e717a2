#!/usr/bin/env python3
"""Statistics of scipy.optimize.dual_annealing (SciPy 1.10, Debian 12's python3-scipy) over seeds, for
tests/solve/test_annealing_scipy.cpp. The random streams of SciPy and of the C++ annealer differ, so the test
compares distributions over seeds: local searches, re-annealings, iterations, evaluations, best values.

    /usr/bin/python3 tests/data/solve/make_annealing_fixture.py > tests/data/solve/annealing_fixture.json

Local searches are SLSQP with analytic gradients and the box bounds (the C++ annealer's LocalSearchConfig
default, bounded); SciPy counts only objective calls in nfev, as the C++ counts one call per value+gradient.
"""
import json
import sys

import numpy as np
import scipy
from scipy.optimize import _dual_annealing as da


def rastrigin(x):
    return 10.0 * x.size + np.sum(x * x - 10.0 * np.cos(2 * np.pi * x))


def rastrigin_grad(x):
    return 2 * x + 20 * np.pi * np.sin(2 * np.pi * x)


def styblinski_tang(x):
    return 0.5 * np.sum(x**4 - 16 * x * x + 5 * x)


def styblinski_tang_grad(x):
    return 0.5 * (4 * x**3 - 32 * x + 5)


FUNCTIONS = {
    "rastrigin": (rastrigin, rastrigin_grad, 5.12),
    "styblinski_tang": (styblinski_tang, styblinski_tang_grad, 5.0),
}

# name, function, dimension, maxfun, local search on, restart_temp_ratio
CASES = [
    ("rastrigin6_5000", "rastrigin", 6, 5000, True, 2e-5),
    ("rastrigin2_2000", "rastrigin", 2, 2000, True, 2e-5),
    ("styblinski4_3000", "styblinski_tang", 4, 3000, True, 2e-5),
    ("rastrigin6_5000_nolocal", "rastrigin", 6, 5000, False, 2e-5),
    ("rastrigin3_5000_restarts", "rastrigin", 3, 5000, True, 0.05),
]
SEEDS = range(100)


def run_case(fname, n, maxfun, local, restart_ratio, seed):
    fun, grad, half = FUNCTIONS[fname]
    counts = {"local_searches": 0, "resets": 0}
    orig_ls, orig_reset = da.LocalSearchWrapper.local_search, da.EnergyState.reset

    def counting_ls(self, x, e):
        counts["local_searches"] += 1
        return orig_ls(self, x, e)

    def counting_reset(self, *a, **k):
        counts["resets"] += 1
        return orig_reset(self, *a, **k)

    da.LocalSearchWrapper.local_search, da.EnergyState.reset = counting_ls, counting_reset
    try:
        bounds = [(-half, half)] * n
        res = da.dual_annealing(
            fun, bounds, maxfun=maxfun, seed=seed, no_local_search=not local,
            restart_temp_ratio=restart_ratio, x0=np.full(n, 0.7 * half),
            minimizer_kwargs={"method": "SLSQP", "jac": grad, "bounds": bounds, "options": {"maxiter": 200}})
    finally:
        da.LocalSearchWrapper.local_search, da.EnergyState.reset = orig_ls, orig_reset
    return {"local_searches": counts["local_searches"], "restarts": counts["resets"] - 1,
            "iterations": int(res.nit), "evaluations": int(res.nfev), "best": float(res.fun)}


def main():
    out = {"scipy": scipy.__version__, "seeds": len(SEEDS), "cases": []}
    for name, fname, n, maxfun, local, ratio in CASES:
        runs = [run_case(fname, n, maxfun, local, ratio, s) for s in SEEDS]
        case = {"name": name, "function": fname, "n": n, "max_evaluations": maxfun, "local_search": local,
                "restart_temp_ratio": ratio}
        for key in runs[0]:
            case[key] = [r[key] for r in runs]
        out["cases"].append(case)
        print(name, {k: float(np.mean(case[k])) for k in runs[0]}, file=sys.stderr)
    json.dump(out, sys.stdout, indent=None, separators=(",", ":"))
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
