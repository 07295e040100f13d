"""Independent reference values for kinema-curve, computed with scipy.

The open uniform cubic B-spline with natural ends through D_0..D_n is the natural cubic
spline through (i, D_i); the closed one is the periodic cubic spline. This script evaluates
scipy's CubicSpline at fixed parameters and integrates the speed with scipy.integrate.quad,
and writes reference.json, read by tests/reference.rs. Rerun: python3 make_reference.py
"""
import json

import numpy as np
from scipy.integrate import quad
from scipy.interpolate import CubicSpline

rng = np.random.default_rng(20261214)
cases = []
for name, n_points, dim, closed in [
    ("open-4-3d", 4, 3, False),
    ("open-2-2d", 2, 2, False),
    ("open-3-3d", 3, 3, False),
    ("open-7-2d", 7, 2, False),
    ("open-60-3d", 60, 3, False),
    ("closed-3-2d", 3, 2, True),
    ("closed-4-3d", 4, 3, True),
    ("closed-9-3d", 9, 3, True),
    ("closed-50-2d", 50, 2, True),
]:
    if name == "open-4-3d":
        d = np.array([[0, 0, 0], [1, 2, 0], [3, 3, 1], [4, 0, 2]], dtype=float)
    else:
        d = rng.uniform(-10, 10, size=(n_points, dim))
    x = np.arange(len(d) + (1 if closed else 0), dtype=float)
    y = np.vstack([d, d[:1]]) if closed else d
    bc = "periodic" if closed else "natural"
    if len(d) == 2:
        bc = "not-a-knot"  # two points: scipy fits the straight line, which is the answer
    cs = CubicSpline(x, y, bc_type=bc)
    n = len(x) - 1
    us = sorted(set([0.0, n * 1.0, 0.5, n - 0.25] + list(rng.uniform(0, n, size=12))))
    speed = lambda u: float(np.linalg.norm(cs(u, 1)))
    length = sum(quad(speed, i, i + 1, epsabs=1e-13, epsrel=1e-13, limit=200)[0] for i in range(n))
    cases.append(
        {
            "name": name,
            "closed": closed,
            "points": d.tolist(),
            "u": us,
            "position": cs(us).tolist(),
            "velocity": cs(us, 1).tolist(),
            "acceleration": cs(us, 2).tolist(),
            "length": length,
        }
    )
with open("reference.json", "w") as f:
    json.dump({"generator": "scipy " + __import__("scipy").__version__, "cases": cases}, f, indent=1)
