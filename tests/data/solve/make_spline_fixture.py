#!/usr/bin/python3
"""Fixture for math/spline: the reference's spline_interpolate_poses pieces computed by SciPy.

Run with Debian's /usr/bin/python3 (numpy + scipy): writes spline_fixture.json next to this file.
Positions: splprep(s=0, k=min(3, n-1)) with default chord-length u, sampled by splev at linspace(0, 1, m);
rotations: RotationSpline(u, rotations) at the same parameters. Cases with 2..6 control poses.
"""
import json
import os

import numpy as np
from scipy.interpolate import splev, splprep
from scipy.spatial.transform import Rotation, RotationSpline

rng = np.random.RandomState(7)
cases = []
for n in [2, 3, 4, 5, 6, 6]:
    pos = np.cumsum(rng.uniform(-0.15, 0.15, size=(n, 3)) + np.array([0.05, 0.0, 0.0]), axis=0)
    rots = Rotation.from_rotvec(rng.normal(scale=1.0, size=(n, 3)))
    m = 11
    k = min(3, n - 1)
    tck, u = splprep(pos.T, s=0, k=k)
    t = np.linspace(0, 1, m)
    p = np.array(splev(t, tck)).T
    q = RotationSpline(u, rots)(t).as_quat()  # x y z w
    cases.append({"positions": pos.tolist(), "quats_xyzw": rots.as_quat().tolist(), "num_steps": m,
                  "u": u.tolist(), "sample_positions": p.tolist(), "sample_quats_xyzw": q.tolist()})
with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "spline_fixture.json"), "w") as f:
    json.dump({"cases": cases}, f, indent=1)
