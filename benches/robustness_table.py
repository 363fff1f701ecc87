#!/usr/bin/env python3
"""The robustness catalogue through the command-line program: every case of
the large, awkward and hostile inputs, with its outcome, exit status, time and
peak memory (the process's maximum resident set, from /usr/bin/time).

    cargo build --release --features cli
    python3 benches/robustness_table.py            # prints a Markdown table

Each case is a small geometry written to a temporary folder (the shared cases
are read in place from ../shared/geometries); `psmesh mesh CASE --json` runs
with the default options unless a case names others. Exit status 0 is a mesh;
a geometry, an option or a budget that is refused exits with the CLI's status
for it (README) and its message, quoted here. Nothing here asserts: the tests
do (tests/robust_*.rs, tests/cli.rs, tests/fuzz_regressions.rs).
"""
import json, math, os, subprocess, sys, tempfile, time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.path.join(ROOT, "..", "shared", "geometries")
EXE = os.path.join(ROOT, "target", "release", "psmesh")


def geometry(points, rings, name, embedded=None, extra_domains=()):
    domains = [{"id": 1, "rings": [{"points": r} for r in rings]}]
    domains += list(extra_domains)
    g = {"format": "psmesh-geometry", "version": 1, "name": name,
         "points": points, "domains": domains}
    if embedded:
        g["embedded"] = embedded
    return g


def square(scale=1.0, spacing=0.1):
    s = scale
    return geometry([[0, 0, spacing * s], [s, 0, spacing * s], [s, s, spacing * s], [0, s, spacing * s]],
                    [[0, 1, 2, 3]], f"square x {scale:g}")


def scaled(g, k):
    f = float(f"1e{k}")
    out = json.loads(json.dumps(g))
    out["points"] = [[x * f, y * f, h * f] for x, y, h in out["points"]]
    out["name"] = f"{g['name']} x 1e{k}"
    return out


def wavy_strip(n):
    # As benches/boundary_scaling.rs: a sinusoidal strip of width 1e-3 of its
    # length, each point with the spacing of its shorter edge.
    per_side = n // 2
    y = lambda x: 0.01 * math.sin(2 * math.pi * x / 0.1)
    xy = [(i / (per_side - 1), y(i / (per_side - 1))) for i in range(per_side)]
    xy += [(i / (per_side - 1), y(i / (per_side - 1)) + 1e-3) for i in reversed(range(per_side))]
    count = len(xy)
    pts = []
    for k in range(count):
        p, q, before = xy[k], xy[(k + 1) % count], xy[k - 1]
        edge = math.hypot(q[0] - p[0], q[1] - p[1])
        previous = math.hypot(p[0] - before[0], p[1] - before[1])
        pts.append([p[0], p[1], min(edge, previous)])
    return geometry(pts, [list(range(count))], f"wavy strip {n}")


def circle(n):
    pts = [[math.cos(2 * math.pi * i / n), math.sin(2 * math.pi * i / n), 2 * math.pi / n] for i in range(n)]
    return geometry(pts, [list(range(n))], f"circle of {n} points")


def sliver(height):
    return geometry([[0, 0, 0.1], [1, 0, 0.1], [0.5, height, 0.1]], [[0, 1, 2]], f"sliver 1e{round(math.log10(height))}")


def two_squares_t_junction():
    # Domain 1 is [0,4]x[0,4]; domains 2 and 3 sit on its right, split at y = 2:
    # their shared vertex (4, 2) lies in the middle of domain 1's right edge.
    pts = [[0, 0, 0.5], [4, 0, 0.5], [4, 4, 0.5], [0, 4, 0.5], [4, 2, 0.5],
           [8, 0, 0.5], [8, 2, 0.5], [8, 4, 0.5]]
    return geometry(pts, [[0, 1, 2, 3]], "T-junction", extra_domains=[
        {"id": 2, "rings": [{"points": [1, 5, 6, 4]}]},
        {"id": 3, "rings": [{"points": [4, 6, 7, 2]}]}])


def two_domains():
    pts = [[0, 0, 0.4], [4, 0, 0.4], [4, 4, 0.4], [0, 4, 0.4], [8, 0, 0.4], [8, 4, 0.4]]
    return pts, [{"id": 2, "rings": [{"points": [1, 4, 5, 2]}]}]


def river_across_interface():
    pts, extra = two_domains()
    pts += [[2, 1, 0.2], [6, 3, 0.2]]
    return geometry(pts, [[0, 1, 2, 3]], "river crossing the interface",
                    embedded={"lines": [[6, 7]]}, extra_domains=extra)


def river_to_boundary():
    pts = [[0, 0, 0.4], [4, 0, 0.4], [4, 4, 0.4], [0, 4, 0.4], [1, 1, 0.2], [4, 3, 0.2]]
    return geometry(pts, [[0, 1, 2, 3]], "river ending on the boundary", embedded={"lines": [[4, 5]]})


def rivers_crossing():
    pts = [[0, 0, 0.4], [4, 0, 0.4], [4, 4, 0.4], [0, 4, 0.4],
           [1, 1, 0.2], [3, 3, 0.2], [1, 3, 0.2], [3, 1, 0.2]]
    return geometry(pts, [[0, 1, 2, 3]], "two rivers crossing", embedded={"lines": [[4, 5], [6, 7]]})


def river_leaving():
    pts = [[0, 0, 0.4], [4, 0, 0.4], [4, 4, 0.4], [0, 4, 0.4], [2, 2, 0.2], [6, 2, 0.2]]
    return geometry(pts, [[0, 1, 2, 3]], "river leaving the domain", embedded={"lines": [[4, 5]]})


def well_on_boundary():
    pts = [[0, 0, 0.4], [4, 0, 0.4], [4, 4, 0.4], [0, 4, 0.4], [4, 1.5, 0.1]]
    return geometry(pts, [[0, 1, 2, 3]], "well on the boundary", embedded={"points": [4]})


def crossing_rings():
    pts = [[0, 0, 0.4], [4, 4, 0.4], [4, 0, 0.4], [0, 4, 0.4]]
    return geometry(pts, [[0, 1, 2, 3]], "bow-tie ring")


def ulp_apart():
    a = -10846.774642989145
    b = -10846.774642989143
    text = ('{"format": "psmesh-geometry", "version": 1, "name": "1 ulp apart",'
            f' "points": [[{a!r}, 0, 1], [{b!r}, 0, 1], [-10840, 0, 1], [-10840, 6, 1], [-10846.774642989145, 6, 1]],'
            ' "domains": [{"id": 1, "rings": [{"points": [0, 1, 2, 3, 4]}]}]}')
    return text


def cases(folder):
    """(label, file, extra CLI arguments)."""
    out = []

    def put(label, g, args=()):
        path = os.path.join(folder, f"case{len(out)}.json")
        with open(path, "w", encoding="utf-8") as f:
            f.write(g if isinstance(g, str) else json.dumps(g))
        out.append((label, path, list(args)))

    base = json.load(open(os.path.join(SHARED, "square.json")))
    for k in (-250, -150, -80, -20, 0, 20, 80, 150, 250):
        put(f"square.json x 1e{k}", scaled(base, k))
    put("spacing 1e-12 on the unit square", square(1.0, 1e-12))
    put("spacing 1e-4 on the unit square", square(1.0, 1e-4))
    put("circle of 200,000 points, spacing = edge", circle(200_000))
    # The whole mesh of the strip grows as the square of its points (1.2M
    # triangles at 50k); its boundary stage at 25k to 200k points is
    # `cargo bench --bench boundary_scaling`.
    for n in (25_000, 50_000):
        put(f"wavy strip, {n} points", wavy_strip(n))
    put("T-junction between domains", two_squares_t_junction())
    put("well on the boundary", well_on_boundary())
    put("river ending on the boundary", river_to_boundary())
    put("river crossing the interface", river_across_interface())
    put("two rivers crossing", rivers_crossing())
    put("river leaving the domain", river_leaving())
    put("bow-tie ring (crossing edges)", crossing_rings())
    put("two x 1 ulp apart (17 digits)", ulp_apart())
    for e in (-8, -11, -14, -17):
        put(f"sliver, apex 1e{e}", sliver(10.0 ** e))
    put("UTF-8 byte-order mark", "\ufeff" + json.dumps(square()))
    put("--smooth -1", square(), ["--smooth", "-1"])
    put("--spacing-factor 1e300", square(), ["--spacing-factor", "1e300"])
    out.append(("well exactly on a river (tests/data)", os.path.join(ROOT, "tests", "data", "well_on_river.json"), []))
    out.append(("drawn topology (tests/data)", os.path.join(ROOT, "tests", "data", "drawn_topology.json"), []))
    return out


def run(path, args):
    cmd = ["/usr/bin/time", "-f", "%M", EXE, "mesh", path, "--json"] + args
    started = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    seconds = time.perf_counter() - started
    lines = proc.stderr.strip().splitlines()
    peak_kb = int(lines[-1]) if lines and lines[-1].isdigit() else -1
    message = " ".join(l for l in lines[:-1] if l.strip())
    outcome = ""
    if proc.returncode == 0:
        d = json.loads(proc.stdout)
        q = d["quality_summaries"][0]
        repairs = [f"{k} {d[k]}" for k in ("line_splits", "ring_splits", "crossing_nodes", "clipped_pieces") if d.get(k)]
        outcome = (f"mesh: {d['triangles']} triangles, min angle {q['min_angle_away_from_sharp_corners_deg']:.1f}"
                   + (", " + ", ".join(repairs) if repairs else ""))
    else:
        outcome = message.replace("|", "/")[:220]
    return outcome, proc.returncode, seconds, peak_kb


def main():
    if not os.path.exists(EXE):
        sys.exit("build first: cargo build --release --features cli")
    print("| case | outcome | exit status | time s | peak RSS MB |")
    print("| --- | --- | --- | --- | --- |")
    with tempfile.TemporaryDirectory() as folder:
        for label, path, args in cases(folder):
            outcome, status, seconds, peak_kb = run(path, args)
            print(f"| {label} | {outcome} | {status} | {seconds:.3f} | {peak_kb / 1024:.1f} |", flush=True)


if __name__ == "__main__":
    main()
