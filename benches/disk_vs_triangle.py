#!/usr/bin/env python3
"""psmesh beside Triangle and spade on the unit disk (disk.json) at about
100k, 1M and 4M triangles; writes BENCHMARKS.md.

    python3 benches/disk_vs_triangle.py            # 3 repeats, medians
    PSMESH_BENCH_REPEATS=5 python3 benches/disk_vs_triangle.py

psmesh: `target/release/psmesh mesh disk.json --spacing-factor F --method M
--json` for the default method (`quality`) and for the paper's `direct`;
time = `seconds_meshing` (meshing alone), peak memory = the whole process's maximum resident set (getrusage of
the child). Triangle: the `triangle` package from PyPI (Shewchuk's Triangle
1.6 compiled as a Python extension), installed here into a virtualenv under
target/, called as `triangle.triangulate({'vertices', 'segments'}, 'pq30a<A>')`
with the same boundary (the circle cut into the same number of equal chords
psmesh's boundary has) and A = sqrt(3)/4 s^2; time = the call alone, in a
child process of its own, peak memory that child's maximum resident set
minus the interpreter's and numpy's baseline. spade: `cargo bench --bench
spade_disk`, a bulk load of psmesh's nodes. The machine has 2 cores and is
shared, so every figure is the median of the repeats. The script also runs
`cargo bench --bench domains_parallel` (1 against 2 worker threads on
several domains) and copies its table, and meshes the graded jobs and every
shared case with the default options, each run paired with a run of the 1M
disk and one of the disk at the job's own triangle count: the ratios of time
per triangle are taken within each pair.
"""
import json, math, os, resource, statistics, subprocess, sys, venv

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DISK = os.path.join(ROOT, "..", "shared", "geometries", "disk.json")
VENV = os.path.join(ROOT, "target", "bench-venv")
REPEATS = int(os.environ.get("PSMESH_BENCH_REPEATS", "3"))
SIZES = [("100k", 0.427), ("1M", 0.135), ("4M", 0.0675)]
SPACING = 0.02  # disk.json's uniform spacing

TRIANGLE_CHILD = r'''
import json, math, resource, sys, time
import numpy as np, triangle
s, n = float(sys.argv[1]), int(sys.argv[2])
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
t = 2 * np.pi * np.arange(n) / n
v = np.stack([np.cos(t), np.sin(t)], axis=1)
seg = np.stack([np.arange(n), (np.arange(n) + 1) % n], axis=1)
area = math.sqrt(3) / 4 * s * s
started = time.perf_counter()
out = triangle.triangulate({"vertices": v, "segments": seg}, "pq30a%.15f" % area)
seconds = time.perf_counter() - started
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
p, tri = out["vertices"], out["triangles"]
a, b, c = p[tri[:, 0]], p[tri[:, 1]], p[tri[:, 2]]
la, lb, lc = np.linalg.norm(b - c, axis=1), np.linalg.norm(c - a, axis=1), np.linalg.norm(a - b, axis=1)
twice = np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])
def ang(x, y, z):
    return np.degrees(np.arccos(np.clip((y * y + z * z - x * x) / (2 * y * z), -1, 1)))
mins = np.minimum(np.minimum(ang(la, lb, lc), ang(lb, lc, la)), ang(lc, la, lb))
ratio = 4 * twice * twice / ((la + lb + lc) * la * lb * lc)
e = np.sort(np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1)
e = np.unique(e, axis=0)
l = np.linalg.norm(p[e[:, 0]] - p[e[:, 1]], axis=1) / s
tau = float(np.exp(np.mean(-np.abs(np.log(l)))))
band = float(np.mean((l >= 0.7) & (l <= 1.4)))
print(json.dumps({"seconds": seconds, "triangles": int(len(tri)), "peak_kb": peak, "base_kb": base,
                  "min_angle": float(mins.min()), "mean_ratio": float(ratio.mean()),
                  "tau": tau, "band": band, "below30": int((mins < 30).sum())}))
'''


def venv_python():
    py = os.path.join(VENV, "bin", "python")
    if not os.path.exists(py):
        venv.create(VENV, with_pip=True)
    try:
        subprocess.run([py, "-c", "import triangle, numpy"], check=True, capture_output=True)
    except subprocess.CalledProcessError:
        subprocess.run([py, "-m", "pip", "install", "-q", "triangle", "numpy"], check=True)
    return py


def child_peak_kb(cmd, env=None):
    """Runs cmd, returns (stdout, peak RSS of the child in kB)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    out = subprocess.run(cmd, check=True, capture_output=True, text=True, env=env).stdout
    after = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    # ru_maxrss of children is the largest child so far: run big sizes last.
    return out, max(after, before)


METHODS = ["quality", "direct"]
LABELS = {"quality": "quality, the default", "direct": "direct, the paper's"}


def psmesh_run(factor, method):
    exe = os.path.join(ROOT, "target", "release", "psmesh")
    cmd = ["/usr/bin/time", "-f", "%M", exe, "mesh", DISK, "--spacing-factor", str(factor),
           "--method", method, "--json"]
    proc = subprocess.run(cmd, check=True, capture_output=True, text=True)
    peak_kb = int(proc.stderr.strip().splitlines()[-1])
    return json.loads(proc.stdout), peak_kb


# Graded jobs (about 500,000 triangles each) and every shared case with the
# default options: time per triangle against the uniform disk's, measured in
# pairs (each run of a job is followed by a run of the 1M disk and one of the
# disk at the job's own triangle count, and each ratio is taken within its
# pair), so that a slow spell of the shared machine falls on both sides of a
# ratio. The same-size disk tells the cost of the grading from the cost of
# the job's size: a small job spends a larger share on its boundary and its
# field.
GRADED = [("aquifer_utm", 0.2), ("flange", 0.2)]
SHARED = os.path.join(ROOT, "..", "shared", "geometries")
DISK_1M_FACTOR = dict(SIZES)["1M"]


def case_run(name, factor):
    exe = os.path.join(ROOT, "target", "release", "psmesh")
    cmd = [exe, "mesh", os.path.join(SHARED, name + ".json"), "--spacing-factor", str(factor), "--json"]
    proc = subprocess.run(cmd, check=True, capture_output=True, text=True)
    return json.loads(proc.stdout)


def per_triangle(run):
    return run["seconds_meshing"] / run["triangles"]


def cases():
    names = sorted(n[:-5] for n in os.listdir(SHARED) if n.endswith(".json"))
    jobs = [(n, f) for n, f in GRADED] + [(n, 1.0) for n in names if n != "disk"]
    disk_at_one = case_run("disk", 1.0)["triangles"]
    out = []
    for name, factor in jobs:
        first = case_run(name, factor)
        # The disk's count goes as 1 / factor^2.
        same_factor = math.sqrt(disk_at_one / first["triangles"])
        runs, to_1m, to_same, same_triangles = [], [], [], 0
        for _ in range(REPEATS):
            run = case_run(name, factor)
            disk_1m = case_run("disk", DISK_1M_FACTOR)
            disk_same = case_run("disk", same_factor)
            runs.append(run)
            to_1m.append(per_triangle(run) / per_triangle(disk_1m))
            to_same.append(per_triangle(run) / per_triangle(disk_same))
            same_triangles = disk_same["triangles"]
        t = statistics.median(r["seconds_meshing"] for r in runs)
        q = runs[0]["quality_summaries"]
        out.append(dict(name=name, factor=factor, triangles=runs[0]["triangles"], t=t,
                        to_1m=statistics.median(to_1m), to_1m_range=(min(to_1m), max(to_1m)),
                        to_same=statistics.median(to_same),
                        to_same_range=(min(to_same), max(to_same)), same_triangles=same_triangles,
                        min_away=min(s.get("min_angle_away_from_sharp_corners_deg", float("nan")) for s in q),
                        below=sum(s.get("triangles_below_bar_away_from_sharp_corners", 0) for s in q)))
        print(name, factor, t, file=sys.stderr)
    return out


def main():
    subprocess.run(["cargo", "build", "--release", "--bin", "psmesh"], cwd=ROOT, check=True)
    py = venv_python()
    rows = []
    for label, factor in SIZES:
        s = SPACING * factor
        methods = {}
        for method in METHODS:
            runs = [psmesh_run(factor, method) for _ in range(REPEATS)]
            summary, _ = runs[0]
            methods[method] = dict(
                ps=summary, q=summary["quality_summaries"][0],
                t_ps=statistics.median(r[0]["seconds_meshing"] for r in runs),
                mem_ps=statistics.median(r[1] for r in runs) * 1024 / summary["triangles"])
        summary = methods["quality"]["ps"]
        boundary_chords = summary["input_points"] + summary["boundary_points"]
        tri_runs = []
        for _ in range(REPEATS):
            out = subprocess.run([py, "-c", TRIANGLE_CHILD, repr(s), str(boundary_chords)],
                                 check=True, capture_output=True, text=True).stdout
            tri_runs.append(json.loads(out))
        env = dict(os.environ, PSMESH_SPACING_FACTOR=str(factor))
        spade = json.loads(subprocess.run(
            ["cargo", "bench", "-q", "--bench", "spade_disk"], cwd=ROOT, env=env,
            check=True, capture_output=True, text=True).stdout.strip().splitlines()[-1])
        t_tr = statistics.median(r["seconds"] for r in tri_runs)
        tr = tri_runs[0]
        mem_tr = statistics.median((r["peak_kb"] - r["base_kb"]) for r in tri_runs) * 1024 / tr["triangles"]
        rows.append(dict(label=label, factor=factor, s=s, methods=methods,
                         tr=tr, t_tr=t_tr, mem_tr=mem_tr, spade=spade))
        print(label, {m: v["t_ps"] for m, v in methods.items()}, "triangle", t_tr, file=sys.stderr)
    parallel = subprocess.run(["cargo", "bench", "-q", "--bench", "domains_parallel"], cwd=ROOT,
                              check=True, capture_output=True, text=True).stdout
    caller = subprocess.run(["cargo", "bench", "-q", "--bench", "caller_field"], cwd=ROOT,
                            check=True, capture_output=True, text=True).stdout
    write(rows, parallel, cases(), caller)


def write(rows, parallel, graded, caller=""):
    lines = ["# Benchmarks", "",
             "Generated by `python3 benches/disk_vs_triangle.py` (see its docstring for how each",
             "mesher is built and called). Unit disk (`disk.json`, uniform spacing 0.02) scaled by the",
             f"spacing factor; medians of {REPEATS} runs on a shared 2-core machine.", "",
             "| size | factor | mesher | triangles | time s | triangles/s | bytes/triangle | min angle | mean 2r/R | tau | edges in [0.7,1.4] s | below 30 deg |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        for method, v in r["methods"].items():
            m, q = v["ps"]["quality"], v["q"]
            n = v["ps"]["triangles"]
            lines.append(f"| {r['label']} | {r['factor']} | psmesh ({LABELS[method]}) | {n} | {v['t_ps']:.3f} | {n / v['t_ps']:.0f} | "
                         f"{v['mem_ps']:.0f} (whole process) | {m['min_angle_deg']:.2f} | {m['mean_radius_ratio']:.4f} | "
                         f"{m['spacing_efficiency']:.4f} | {100 * q['edges_within_band']:.1f} % | {q['triangles_below_bar']} |")
        t = r["tr"]
        lines.append(f"| {r['label']} | {r['factor']} | Triangle -pq30a | {t['triangles']} | {r['t_tr']:.3f} | "
                     f"{t['triangles'] / r['t_tr']:.0f} | {r['mem_tr']:.0f} (above interpreter) | {t['min_angle']:.2f} | "
                     f"{t['mean_ratio']:.4f} | {t['tau']:.4f} | {100 * t['band']:.1f} % | {t['below30']} |")
        sp = r["spade"]
        lines.append(f"| {r['label']} | {r['factor']} | spade bulk load of psmesh's nodes | {sp['spade_triangles']} | "
                     f"{sp['spade_seconds_min']:.3f} (best of 3) | {sp['spade_triangles'] / sp['spade_seconds_min']:.0f} | - | - | - | - | - | - |")
    by = {r["label"]: r for r in rows}
    if "1M" in by and "4M" in by:
        for method in METHODS:
            t1, t4 = by["1M"]["methods"][method]["t_ps"], by["4M"]["methods"][method]["t_ps"]
            lines += ["", f"psmesh ({LABELS[method]}): t(4M)/t(1M) {t4 / t1:.2f}; psmesh / Triangle time at 1M "
                          f"{t1 / by['1M']['t_tr']:.2f}."]
        lines += ["", f"Triangle: t(4M)/t(1M) {by['4M']['t_tr'] / by['1M']['t_tr']:.2f}."]
    lines += ["", "## Graded jobs and the shared cases (default options)", "",
              "Time per triangle against the uniform disk's, each ratio within a pair of runs "
              "made one after the other (`seconds_meshing`), the median of the "
              f"{REPEATS} pairs and their range: against the 1M disk, and against the disk "
              "meshed to the job's own triangle count.", "",
              "| case | factor | triangles | time s | triangles/s | per triangle / 1M disk's | range | "
              "same-size disk, triangles | per triangle / its | range | min angle away from sharp corners | below 30 there |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for g in graded:
        lines.append(f"| {g['name']} | {g['factor']} | {g['triangles']} | {g['t']:.3f} | {g['triangles'] / g['t']:.0f} | "
                     f"{g['to_1m']:.2f} | {g['to_1m_range'][0]:.2f}-{g['to_1m_range'][1]:.2f} | "
                     f"{g['same_triangles']} | {g['to_same']:.2f} | "
                     f"{g['to_same_range'][0]:.2f}-{g['to_same_range'][1]:.2f} | {g['min_away']:.2f} | {g['below']} |")
    lines += ["", "## Domains in parallel", "",
              "`cargo bench --bench domains_parallel` (run by this script):", ""]
    lines += [l for l in parallel.splitlines() if l.startswith("|")]
    lines += ["", "## A background mesh as the spacing field", "",
              "`cargo bench --bench caller_field` (run by this script): the unit square graded from a",
              "corner (spacing h / 8 there, h elsewhere) meshed with the geometry's field alone, and",
              "with that mesh as the caller's background mesh (`Geometry::set_background_mesh`, its",
              "`spacing` per node); medians of 5 runs each.", ""]
    lines += [l for l in caller.splitlines() if l.startswith("|")]
    lines.append("")
    with open(os.path.join(ROOT, "BENCHMARKS.md"), "w") as f:
        f.write("\n".join(lines))


if __name__ == "__main__":
    main()
