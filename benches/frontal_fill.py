#!/usr/bin/env python3
"""How much of a graded case's time per triangle is its grading, and how much
the uniform disk's lattice: each case beside the unit disk at its own
triangle count filled two ways.

    python3 benches/frontal_fill.py                       # the ratio_* cases, 7 repeats
    python3 benches/frontal_fill.py --repeats 11 ratio_ortho aquifer_utm:0.2

The default method lays an equilateral lattice in a domain whose nodes all
have one spacing (`interior/lattice.rs`, within 5 %), a batch insertion, and
fills every other domain by frontal-Delaunay placement, one point at a time.
The uniform disk (`disk.json`) takes the lattice; a graded case cannot. The
second disk here is disk.json with its first data point's spacing 6 % above
the others (written to a temporary file; its triangle count stays within a
fraction of a percent of the disk's), so that the frontal placement fills
it as it fills a graded case. Each repeat runs
the case, the lattice disk and the frontal disk in turn (`psmesh mesh FILE
--spacing-factor F --json`, default threads; time = `seconds_meshing`), and
the ratios of time per triangle are taken within each repeat, so that a slow
spell of the shared machine falls on both sides of a ratio; medians and
ranges are printed, and the interior stage's time per triangle of each. A
case is `NAME` or `NAME:FACTOR`. Asserts nothing.
"""
import argparse, json, math, os, statistics, subprocess, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.path.join(ROOT, "..", "shared", "geometries")
EXE = os.path.join(ROOT, "target", "release", "psmesh")


def run(path, factor):
    out = subprocess.run([EXE, "mesh", path, "--spacing-factor", repr(factor), "--json"],
                         check=True, capture_output=True, text=True).stdout
    d = json.loads(out)
    return d["seconds_meshing"] / d["triangles"], d["seconds_stages"]["interior"] / d["triangles"], d["triangles"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("cases", nargs="*", default=["ratio_holes", "ratio_nested", "ratio_ortho"])
    args = ap.parse_args()
    subprocess.run(["cargo", "build", "--release", "--features", "cli", "--bin", "psmesh"], cwd=ROOT, check=True)
    disk = os.path.join(SHARED, "disk.json")
    with open(disk) as f:
        geometry = json.load(f)
    geometry["points"][0][2] *= 1.06
    geometry["name"] = "disk, frontal fill"
    with tempfile.TemporaryDirectory() as work:
        frontal = os.path.join(work, "disk_frontal.json")
        with open(frontal, "w") as f:
            json.dump(geometry, f)
        disk_at_one = run(disk, 1.0)[2]
        print("| case | triangles | per triangle / lattice disk's | range | per triangle / frontal disk's | range "
              "| interior per triangle, us: case, lattice disk, frontal disk |")
        print("| --- | --- | --- | --- | --- | --- | --- |")
        for arg in args.cases:
            name, _, factor = arg.partition(":")
            factor = float(factor or 1.0)
            path = os.path.join(SHARED, name + ".json")
            n = run(path, factor)[2]
            same = math.sqrt(disk_at_one / n)
            to_lattice, to_frontal, interior = [], [], []
            for _ in range(args.repeats):
                case, lattice, front = run(path, factor), run(disk, same), run(frontal, same)
                to_lattice.append(case[0] / lattice[0])
                to_frontal.append(case[0] / front[0])
                interior.append((case[1], lattice[1], front[1]))
            med = statistics.median
            print(f"| {name} x{factor:g} | {n} | {med(to_lattice):.2f} | {min(to_lattice):.2f}-{max(to_lattice):.2f} "
                  f"| {med(to_frontal):.2f} | {min(to_frontal):.2f}-{max(to_frontal):.2f} "
                  f"| {1e6 * med(i[0] for i in interior):.2f}, {1e6 * med(i[1] for i in interior):.2f}, "
                  f"{1e6 * med(i[2] for i in interior):.2f} |", flush=True)


if __name__ == "__main__":
    main()
