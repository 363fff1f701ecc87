#!/usr/bin/env python3
"""Reference curves for the psmesh B-spline module (src/boundary/bspline.rs).

Each case is an interpolating B-spline with chord-length parameters, built
with SciPy's ``make_interp_spline`` exactly as the geometry format defines a
curved segment (see ../../../../shared/geometries/README.md, "curved"):

* open curve: ``make_interp_spline(t, P, k)`` (not-a-knot, bc_type=None), the
  degree lowered to ``len(P) - 1`` when there are too few points;
* closed curve: ``make_interp_spline(t, P_closed, k, bc_type="periodic")``,
  where ``P_closed`` repeats the first point at the end and ``t`` includes
  the closing chord.

``t_0 = 0`` and ``t_i = t_{i-1} + |P_i - P_{i-1}|`` (not normalised).

For every case the script writes ``<name>.json`` next to itself with the data
points (given once, without the closing repeat), the requested degree, the
data parameters and samples ``[u, x, y, dx, dy, ddx, ddy]`` of the position
and of the first and second derivatives with respect to ``u``.

Run from anywhere:  python3 tests/data/bspline/make_reference.py
(needs numpy and scipy; the Rust tests only read the JSON files).
"""

import json
import os
import sys

import numpy as np
import scipy
from scipy.interpolate import make_interp_spline

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", "..", ".."))
SAMPLES = 50


def shared_geometries():
    """The shared geometry folder, next to the project root (../shared)."""
    for candidate in (
        os.path.join(ROOT, "..", "shared", "geometries"),
        os.path.join(ROOT, "shared", "geometries"),
    ):
        if os.path.isdir(candidate):
            return candidate
    sys.exit("shared/geometries not found next to the project root")


def disk_ring():
    """The 16 data points of disk.json's only ring, in ring order."""
    with open(os.path.join(shared_geometries(), "disk.json")) as f:
        geometry = json.load(f)
    points = geometry["points"]
    ring = geometry["domains"][0]["rings"][0]["points"]
    return [[points[i][0], points[i][1]] for i in ring]


def chord_parameters(points):
    p = np.asarray(points, dtype=float)
    chords = np.hypot(*np.diff(p, axis=0).T)
    return np.r_[0.0, np.cumsum(chords)]


def sample_parameters(t0, t1, rng):
    """Evenly spaced values (ends included) plus a few random ones."""
    even = np.linspace(t0, t1, SAMPLES - 10)
    extra = rng.uniform(t0, t1, 10)
    return np.sort(np.r_[even, extra])


def build(name, points, degree, closed, rng):
    points = [list(map(float, p)) for p in points]
    if closed:
        data = np.asarray(points + [points[0]])
        t = chord_parameters(data)
        spline = make_interp_spline(t, data, k=degree, bc_type="periodic")
    else:
        data = np.asarray(points)
        t = chord_parameters(data)
        k = min(degree, len(points) - 1)
        spline = make_interp_spline(t, data, k=k)
    d1 = spline.derivative(1)
    d2 = spline.derivative(2) if spline.k >= 2 else None
    u = sample_parameters(t[0], t[-1], rng)
    pos = spline(u)
    der = d1(u)
    sec = d2(u) if d2 is not None else np.zeros_like(pos)
    samples = [
        [float(u[i]), *map(float, pos[i]), *map(float, der[i]), *map(float, sec[i])]
        for i in range(len(u))
    ]
    case = {
        "name": name,
        "generator": "tests/data/bspline/make_reference.py, scipy " + scipy.__version__,
        "closed": closed,
        "degree": degree,
        "scipy_degree": int(spline.k),
        "points": points,
        "parameters": [float(x) for x in t],
        "columns": ["u", "x", "y", "dx", "dy", "ddx", "ddy"],
        "samples": samples,
    }
    # One point or sample per line; json.dumps writes the shortest decimal
    # that reads back as the same double.
    lines = ["{"]
    for key, value in case.items():
        if key in ("points", "samples"):
            rows = ",\n".join("  " + json.dumps(row) for row in value)
            lines.append(f' "{key}": [\n{rows}\n ],')
        else:
            lines.append(f" {json.dumps(key)}: {json.dumps(value)},")
    lines[-1] = lines[-1].rstrip(",")
    lines.append("}")
    with open(os.path.join(HERE, name + ".json"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"{name}: {len(points)} points, k={spline.k}, {len(samples)} samples")


def main():
    rng = np.random.default_rng(20130901)
    irregular7 = [[0.0, 0.0], [1.3, 0.4], [1.9, 1.7], [3.4, 1.5], [3.6, 0.2], [5.9, -0.8], [6.2, 2.4]]
    irregular9 = [[2.0, 0.1], [1.6, 1.2], [0.3, 1.9], [-0.9, 1.4], [-2.2, 0.8],
                  [-1.7, -0.6], [-0.4, -1.1], [0.7, -1.9], [1.8, -1.0]]
    build("closed_disk16_k3", disk_ring(), 3, True, rng)
    build("open7_k3", irregular7, 3, False, rng)
    build("open3_k2", [[0.0, 0.0], [2.0, 1.5], [3.0, -0.5]], 2, False, rng)
    build("open3_k3_lowered", [[0.5, -1.0], [1.0, 0.75], [-2.0, 1.25]], 3, False, rng)
    build("open8_k4", irregular7 + [[7.5, 3.1]], 4, False, rng)
    build("open8_k5", irregular7 + [[7.5, 3.1]], 5, False, rng)
    build("closed3_k3", [[0.0, 0.0], [3.0, 0.5], [1.0, 2.0]], 3, True, rng)
    build("closed9_k3", irregular9, 3, True, rng)
    build("closed9_k2", irregular9, 2, True, rng)
    build("closed9_k5", irregular9, 5, True, rng)


if __name__ == "__main__":
    main()
