#!/usr/bin/env python3
"""Two or more builds of psmesh on the same random geometries: element quality
and meshing time, for deciding whether a change that alters meshes is worth it.

Usage:
    python3 benches/random_stars.py [--count N] [--seed S] PSMESH [PSMESH ...]

Each PSMESH is a path to a `psmesh` program (say target/release/psmesh of two
checkouts).  The script writes N random geometries (60 by default, the same
ones for the same --seed) into a temporary folder: star-shaped polygons of 5
to 14 points at radii 0.45 to 1 times 10, each point's spacing drawn so that
the spacings of one geometry span a ratio up to 1e3, every second geometry
with a polygonal hole of 3 to 6 points near the centre at the finest
spacing.  Every build meshes every geometry with the default options
(`psmesh mesh FILE --json`); the script prints, per build, the average of
the meshes' mean 2r/R and smallest angle, the lowest smallest angle, the
total triangle count and the summed meshing time, and, for two builds, the
average and the spread of the per-geometry difference of the mean 2r/R, on
how many geometries the second build is higher and lower, and the largest
fall.  A geometry that any
build fails to mesh is left out of the figures and counted.

It asserts nothing; the times are those of one run each, so compare the
quality figures, and time the large cases with benches/disk_vs_triangle.py.
"""

import argparse
import json
import math
import os
import random
import statistics
import subprocess
import sys
import tempfile


def star(rng, k):
    """The k-th random geometry of the run, as a psmesh-geometry document."""
    m = rng.randint(5, 14)
    radius = 10.0
    finest = rng.uniform(0.02, 0.2)
    ratio = 10 ** rng.uniform(0, 3)
    points = []
    for i in range(m):
        a = 2 * math.pi * (i + rng.uniform(-0.3, 0.3)) / m
        r = radius * rng.uniform(0.45, 1.0)
        h = 3 * finest * radius * ratio ** rng.random() / ratio
        points.append([r * math.cos(a), r * math.sin(a), h])
    rings = [{"points": list(range(m))}]
    if k % 2 == 1:
        q = rng.randint(3, 6)
        c = rng.uniform(0.05, 0.2) * radius
        h = 6 * finest * radius / ratio
        hole = []
        for i in range(q):
            a = -2 * math.pi * i / q  # clockwise: an inner ring
            hole.append(len(points))
            points.append([c * math.cos(a), c * math.sin(a), h])
        rings.append({"points": hole})
    return {
        "format": "psmesh-geometry",
        "version": 1,
        "name": f"star{k}",
        "description": "random star-shaped polygon (benches/random_stars.py)",
        "points": points,
        "domains": [{"id": 1, "rings": rings}],
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--count", type=int, default=60)
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("programs", nargs="+", metavar="PSMESH")
    args = parser.parse_args()
    for program in args.programs:
        if not os.access(program, os.X_OK):
            sys.exit(f"random_stars.py: {program} is not an executable psmesh program")
    rng = random.Random(args.seed)
    results = {p: [] for p in args.programs}
    with tempfile.TemporaryDirectory(prefix="psmesh-stars-") as folder:
        for k in range(args.count):
            path = os.path.join(folder, f"star{k}.json")
            with open(path, "w") as f:
                json.dump(star(rng, k), f)
            for program in args.programs:
                run = subprocess.run(
                    [program, "mesh", path, "--json"], capture_output=True, text=True
                )
                if run.returncode != 0:
                    results[program].append(None)
                    continue
                d = json.loads(run.stdout)
                q = d["quality"]
                results[program].append(
                    (q["mean_radius_ratio"], q["min_angle_deg"], d["triangles"], d["seconds_meshing"])
                )
    both = [i for i in range(args.count) if all(results[p][i] for p in args.programs)]
    print(f"{len(both)} of {args.count} geometries meshed by every build (seed {args.seed})")
    for program in args.programs:
        r = [results[program][i] for i in both]
        if not r:
            continue
        print(
            f"{program}: mean 2r/R {statistics.mean(x[0] for x in r):.6f}, "
            f"smallest angle {statistics.mean(x[1] for x in r):.3f} "
            f"(lowest {min(x[1] for x in r):.2f}), {sum(x[2] for x in r)} triangles, "
            f"{sum(x[3] for x in r):.2f} s"
        )
    if len(args.programs) == 2 and both:
        first, second = args.programs
        d = [results[second][i][0] - results[first][i][0] for i in both]
        print(
            f"mean 2r/R, second minus first: {statistics.mean(d):+.2e} on average, "
            f"spread {statistics.pstdev(d):.2e}, higher on {sum(x > 0 for x in d)}, "
            f"lower on {sum(x < 0 for x in d)} of {len(d)} (lowest {min(d):+.2e})"
        )


if __name__ == "__main__":
    main()
