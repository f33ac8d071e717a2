#!/usr/bin/env python3
"""Generates scipy_rotations.json: the independent reference the math tests compare against.

Run with Debian's interpreter (it has numpy and scipy; a pyenv python3 on PATH may not):
    /usr/bin/python3 tests/data/math/make_fixtures.py
Made with SciPy 1.10.1 (Debian 12's python3-scipy). The tests read the committed JSON; they never run Python.
"""
import json
import os

import numpy as np
from scipy.spatial.transform import Rotation

rng = np.random.default_rng(20261214)
N = 1000

# Random Euler triples over the full box the solvers use (each angle in [-pi, pi]), plus cases at and near
# gimbal lock (second angle = +-pi/2 + tiny offsets), where as_euler must pick the same branch as SciPy.
euler = rng.uniform(-np.pi, np.pi, size=(N, 3))
near = []
for sign in (1.0, -1.0):
    for delta in (0.0, 1e-12, -1e-12, 1e-9, -1e-9, 1e-7, -1e-7, 1e-6, -1e-6, 1e-4, -1e-4, 1e-2):
        for _ in range(10):
            a, c = rng.uniform(-np.pi, np.pi, size=2)
            near.append([a, sign * np.pi / 2 + delta, c])
euler = np.vstack([euler, np.array(near)])

from_euler = Rotation.from_euler("xyz", euler)
quat = from_euler.as_quat()       # x y z w, as SciPy composes it
matrix = from_euler.as_matrix()

# as_euler of random unit quaternions (both signs) and of the near-gimbal rotations above.
q_rand = rng.normal(size=(N, 4))
q_rand /= np.linalg.norm(q_rand, axis=1, keepdims=True)
q_all = np.vstack([q_rand, quat])
import warnings
with warnings.catch_warnings():
    warnings.simplefilter("ignore")  # "Gimbal lock detected": expected for the near cases
    as_euler = Rotation.from_quat(q_all).as_euler("xyz")
    as_euler_from_matrix = Rotation.from_matrix(Rotation.from_quat(q_all).as_matrix()).as_euler("xyz")
from_matrix_quat = Rotation.from_matrix(Rotation.from_quat(q_all).as_matrix()).as_quat()

# Rotation distance of the reference: arccos(clip((trace(P Q^T) - 1) / 2, -1, 1)).
P = Rotation.from_quat(q_rand[: N // 2]).as_matrix()
Q = Rotation.from_quat(q_rand[N // 2 :]).as_matrix()
dist = np.arccos(np.clip((np.einsum("nij,nij->n", P, Q) - 1) / 2, -1, 1))

out = {
    "generator": "tests/data/math/make_fixtures.py",
    "scipy": __import__("scipy").__version__,
    "from_euler": {"euler": euler.tolist(), "quat_xyzw": quat.tolist(), "matrix": matrix.reshape(-1, 9).tolist()},
    "as_euler": {"quat_xyzw": q_all.tolist(), "euler": as_euler.tolist(),
                 "euler_via_matrix": as_euler_from_matrix.tolist()},
    "from_matrix": {"quat_xyzw": from_matrix_quat.tolist()},  # input: the matrices of as_euler.quat_xyzw
    "rotation_distance": {"P_quat": q_rand[: N // 2].tolist(), "Q_quat": q_rand[N // 2 :].tolist(),
                          "angle": dist.tolist()},
}
path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "scipy_rotations.json")
with open(path, "w") as f:
    json.dump(out, f, separators=(",", ":"))
print(path, os.path.getsize(path), "bytes")
