#!/usr/bin/env python3
"""psmesh's default method against Gmsh's Frontal-Delaunay on the shared cases.

For each of the eight shared geometries (../shared/geometries relative to the
project root, or the folder given with --geometries) this script meshes the
case twice, with the same point sizes, and measures both meshes with the same
code:

* Gmsh (the `gmsh` Python module, 4.15): the geometry is given to Gmsh's
  built-in kernel (`gmsh.model.geo`; `--kernel occ` for OpenCASCADE) as it
  is written in the JSON file.  Every data point is a point whose mesh size
  is the point's spacing (times --spacing-factor).  The rings' edges are
  joined into one global edge graph (an edge shared by two domains is one
  curve, used by both surfaces).  A straight edge is a line; a run of
  consecutive curved edges is one interpolating spline through its data
  points (`addSpline`: Catmull-Rom in the built-in kernel, a C2 B-spline
  in OpenCASCADE; closed for a curved ring), ending where a straight edge
  begins or at a point where three or more edges meet, as the psmesh
  format defines a curved segment (psmesh's own curve is the cubic
  interpolating B-spline through the same points, so curved boundaries
  differ slightly).  Each domain is a plane surface of its rings' curve
  loops; embedded points and the straight segments of embedded lines are
  embedded in the surface that contains them.  Meshed with
  Mesh.Algorithm = 6 (Frontal-Delaunay), every other option at Gmsh's
  default (sizes from the points, extended from the boundary, no size from
  curvature, no recombining; Gmsh's default mesh optimisation on).
* psmesh: `target/release/psmesh mesh CASE.json -o OUT.node` with the default
  options (the quality method), read back from Triangle's .node/.ele/.poly
  files.

Measured on both meshes (all in this script): the smallest angle over the
triangles the angle bar applies to (psmesh's `quality::excused_triangles`:
not touching a sharp corner, a boundary node where one domain's triangles
meet at less than 60 degrees, nor lying with all three nodes on the boundary
chains that leave such a corner up to the next data point), the smallest
angle over all triangles, the mean radius ratio 2r/R over all triangles, and
the triangle count.

Usage: python3 benches/gmsh_quality.py [--geometries DIR] [--psmesh BIN]
       [--spacing-factor F] [--kernel geo|occ] [--sizes points|field]
       [--json OUT.json] [CASE ...]
With --sizes field, Gmsh takes its sizes from psmesh's spacing field (a size
callback interpolating the spacing per node of psmesh's mesh of the case)
instead of from the data points: Gmsh's splines take no size from their
interior data points, so on curved cases the point sizes are not the same
sizes.
Build the binary first: cargo build --release --features cli
"""

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

CASES = [
    "square",
    "concave_slots",
    "flange",
    "nine_domains",
    "aquifer_utm",
    "nested_three",
    "curved_two_domains",
    "disk",
]

SHARP_CORNER_DEG = 60.0


# ---------------------------------------------------------------- geometry


def edge_graph(geom):
    """The undirected edges of every ring and embedded line: {(a, b): curved}
    with a < b, and each point's degree."""
    edges = {}
    for d in geom["domains"]:
        for ring in d["rings"]:
            pts = ring["points"]
            curved = set(ring.get("curved", []))
            for k in range(len(pts)):
                a, b = pts[k], pts[(k + 1) % len(pts)]
                key = (min(a, b), max(a, b))
                edges[key] = edges.get(key, False) or (k in curved)
    for line in geom.get("embedded", {}).get("lines", []):
        for a, b in zip(line, line[1:]):
            key = (min(a, b), max(a, b))
            edges.setdefault(key, False)
    degree = {}
    for a, b in edges:
        degree[a] = degree.get(a, 0) + 1
        degree[b] = degree.get(b, 0) + 1
    return edges, degree


def ring_runs(ring, degree):
    """Split a ring into its curves: a list of (point list, curved) in the
    ring's order; a curved run ends where a straight edge begins or at a
    point of degree >= 3.  A ring all curved with no such point is one
    closed run (first point repeated at the end)."""
    pts = ring["points"]
    n = len(pts)
    curved = set(ring.get("curved", []))
    if len(curved) == n and all(degree[p] < 3 for p in pts):
        return [(pts + [pts[0]], True)]
    # Start at a break: a point where a run must end.
    def is_break(k):
        prev_c = ((k - 1) % n) in curved
        next_c = k in curved
        return (not prev_c) or (not next_c) or degree[pts[k]] >= 3

    start = next(k for k in range(n) if is_break(k))
    runs = []
    k = start
    count = 0
    while count < n:
        if k % n not in curved:
            runs.append(([pts[k % n], pts[(k + 1) % n]], False))
            k += 1
            count += 1
            continue
        run = [pts[k % n]]
        while True:
            run.append(pts[(k + 1) % n])
            k += 1
            count += 1
            if count >= n or is_break(k % n):
                break
        runs.append((run, True))
    return runs


def point_in_polygon(x, y, poly):
    inside = False
    n = len(poly)
    for i in range(n):
        x1, y1 = poly[i]
        x2, y2 = poly[(i + 1) % n]
        if (y1 > y) != (y2 > y):
            xc = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
            if xc > x:
                inside = not inside
    return inside


def containing_domain(geom, x, y):
    """The index of the domain whose region (outer ring less inner rings,
    by the data points' polygons) holds (x, y)."""
    P = geom["points"]
    best = None
    for i, d in enumerate(geom["domains"]):
        rings = [[(P[p][0], P[p][1]) for p in r["points"]] for r in d["rings"]]
        if point_in_polygon(x, y, rings[0]) and not any(
            point_in_polygon(x, y, r) for r in rings[1:]
        ):
            best = i
    return best


class MeshField:
    """The linear interpolation of a spacing per node over a triangle mesh
    (psmesh's field, read from its .node file), for Gmsh's size callback:
    triangles bucketed on a uniform grid; a point outside every triangle
    takes the nearest node's spacing."""

    def __init__(self, nodes, tris, spacing):
        self.nodes, self.tris, self.spacing = nodes, tris, spacing
        self.lo = nodes.min(axis=0)
        extent = float((nodes.max(axis=0) - self.lo).max()) or 1.0
        self.n = max(1, int(math.sqrt(len(tris))))
        self.cell = extent / self.n * (1 + 1e-9)
        corners = nodes[tris]
        a = np.floor((corners.min(axis=1) - self.lo) / self.cell).astype(int)
        b = np.floor((corners.max(axis=1) - self.lo) / self.cell).astype(int)
        self.cells = {}
        for t in range(len(tris)):
            for i in range(a[t, 0], b[t, 0] + 1):
                for j in range(a[t, 1], b[t, 1] + 1):
                    self.cells.setdefault((i, j), []).append(t)

    def __call__(self, x, y):
        key = tuple(np.floor((np.array([x, y]) - self.lo) / self.cell).astype(int))
        for t in self.cells.get(key, ()):
            p0, p1, p2 = self.nodes[self.tris[t]]
            d = (p1[0] - p0[0]) * (p2[1] - p0[1]) - (p1[1] - p0[1]) * (p2[0] - p0[0])
            l1 = ((x - p0[0]) * (p2[1] - p0[1]) - (y - p0[1]) * (p2[0] - p0[0])) / d
            l2 = ((p1[0] - p0[0]) * (y - p0[1]) - (p1[1] - p0[1]) * (x - p0[0])) / d
            if l1 >= -1e-9 and l2 >= -1e-9 and l1 + l2 <= 1 + 1e-9:
                h = self.spacing[self.tris[t]]
                return float((1 - l1 - l2) * h[0] + l1 * h[1] + l2 * h[2])
        k = int(np.argmin(np.hypot(self.nodes[:, 0] - x, self.nodes[:, 1] - y)))
        return float(self.spacing[k])


def gmsh_mesh(geom, factor, kernel="geo", field=None):
    """Mesh `geom` with Gmsh's Frontal-Delaunay, in Gmsh's built-in kernel
    (`geo`) or OpenCASCADE (`occ`); returns the common mesh form (nodes,
    triangles, domain per triangle, constraint edges, data point nodes).
    With `field` (a callable of x, y), Gmsh takes its sizes from it alone
    (a size callback; no sizes from the points or the boundary)."""
    import gmsh

    gmsh.initialize(["-noenv"])
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.Verbosity", 1)
        gmsh.model.add(geom.get("name", "case"))
        occ = gmsh.model.geo if kernel == "geo" else gmsh.model.occ
        P = geom["points"]
        edges, degree = edge_graph(geom)
        used = set()
        for a, b in edges:
            used.add(a)
            used.add(b)
        used.update(geom.get("embedded", {}).get("points", []))
        ptag = {}
        for i in sorted(used):
            x, y, h = P[i]
            ptag[i] = occ.addPoint(x, y, 0.0, h * factor)
        curve_of = {}  # frozenset-less key: tuple of point ids (canonical) -> tag

        def curve(run, curved):
            key = tuple(run)
            rkey = tuple(reversed(run))
            if key in curve_of:
                return curve_of[key]
            if rkey in curve_of:
                return -curve_of[rkey]
            if curved:
                tag = occ.addSpline([ptag[p] for p in run])
            else:
                tag = occ.addLine(ptag[run[0]], ptag[run[1]])
            curve_of[key] = tag
            return tag

        surfaces = []
        for d in geom["domains"]:
            loops = []
            for ring in d["rings"]:
                tags = [curve(run, c) for run, c in ring_runs(ring, degree)]
                loops.append(occ.addCurveLoop(tags))
            surfaces.append((d["id"], occ.addPlaneSurface(loops)))
        emb_pts = {}
        emb_curves = {}
        for p in geom.get("embedded", {}).get("points", []):
            i = containing_domain(geom, P[p][0], P[p][1])
            emb_pts.setdefault(i, []).append(ptag[p])
        for line in geom.get("embedded", {}).get("lines", []):
            for a, b in zip(line, line[1:]):
                mx, my = 0.5 * (P[a][0] + P[b][0]), 0.5 * (P[a][1] + P[b][1])
                i = containing_domain(geom, mx, my)
                emb_curves.setdefault(i, []).append(curve([a, b], False))
        occ.synchronize()
        for i, tags in emb_pts.items():
            gmsh.model.mesh.embed(0, tags, 2, surfaces[i][1])
        for i, tags in emb_curves.items():
            gmsh.model.mesh.embed(1, [abs(t) for t in tags], 2, surfaces[i][1])
        gmsh.option.setNumber("Mesh.Algorithm", 6)
        if field is not None:
            gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
            gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
            gmsh.model.mesh.setSizeCallback(lambda dim, tag, x, y, z, lc: field(x, y))
        t0 = time.perf_counter()
        gmsh.model.mesh.generate(2)
        seconds = time.perf_counter() - t0
        tags, coords, _ = gmsh.model.mesh.getNodes()
        index = {int(t): k for k, t in enumerate(tags)}
        nodes = np.asarray(coords).reshape(-1, 3)[:, :2]
        tris, doms = [], []
        for dom_id, s in surfaces:
            etypes, _, enodes = gmsh.model.mesh.getElements(2, s)
            for et, en in zip(etypes, enodes):
                if et != 2:
                    raise RuntimeError(f"element type {et} in surface {s}")
                for k in range(0, len(en), 3):
                    tris.append([index[int(en[k + j])] for j in range(3)])
                    doms.append(dom_id)
        segs = []
        for _, c in gmsh.model.getEntities(1):
            etypes, _, enodes = gmsh.model.mesh.getElements(1, c)
            for et, en in zip(etypes, enodes):
                for k in range(0, len(en), 2):
                    segs.append((index[int(en[k])], index[int(en[k + 1])]))
        data_nodes = set()
        for _, p in gmsh.model.getEntities(0):
            _, _, enodes = gmsh.model.mesh.getElements(0, p)
            for en in enodes:
                data_nodes.update(index[int(v)] for v in en)
        return {
            "nodes": nodes,
            "triangles": np.asarray(tris, dtype=np.int64),
            "domains": np.asarray(doms),
            "segments": segs,
            "data_nodes": data_nodes,
            "seconds": seconds,
        }
    finally:
        gmsh.finalize()


# ------------------------------------------------------------------ psmesh


def read_table(path):
    rows = []
    with open(path) as f:
        for line in f:
            line = line.split("#", 1)[0].split()
            if line:
                rows.append(line)
    return rows


def psmesh_mesh(binary, case_path, factor, geom):
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "mesh.node")
        cmd = [binary, "mesh", case_path, "-o", out, "--quiet"]
        if factor != 1.0:
            cmd += ["--spacing-factor", repr(factor)]
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        seconds = time.perf_counter() - t0
        node_rows = read_table(os.path.join(tmp, "mesh.node"))
        n, _, _, _ = (int(v) for v in node_rows[0][:4])
        first = int(node_rows[1][0])
        nodes = np.array([[float(r[1]), float(r[2])] for r in node_rows[1 : 1 + n]])
        spacing = np.array([float(r[3]) for r in node_rows[1 : 1 + n]])
        ele_rows = read_table(os.path.join(tmp, "mesh.ele"))
        ne, per, attrs = (int(v) for v in ele_rows[0][:3])
        tris = np.array(
            [[int(r[1 + j]) - first for j in range(3)] for r in ele_rows[1 : 1 + ne]],
            dtype=np.int64,
        )
        doms = (
            np.array([int(float(r[4])) for r in ele_rows[1 : 1 + ne]])
            if attrs > 0
            else np.ones(ne, dtype=np.int64)
        )
        poly_rows = read_table(os.path.join(tmp, "mesh.poly"))
        # The .poly's node section is empty (nodes in the .node file).
        pn = int(poly_rows[0][0])
        at = 1 + pn
        ns = int(poly_rows[at][0])
        segs = [
            (int(r[1]) - first, int(r[2]) - first) for r in poly_rows[at + 1 : at + 1 + ns]
        ]
    # The data points' nodes: the nodes at the data points' coordinates.
    P = np.array([[p[0], p[1]] for p in geom["points"]])
    data_nodes = set()
    for p in P:
        d = np.abs(nodes - p).max(axis=1)
        k = int(np.argmin(d))
        if d[k] <= 1e-9 * max(1.0, float(np.abs(p).max())):
            data_nodes.add(k)
    return {
        "nodes": nodes,
        "triangles": tris,
        "domains": doms,
        "segments": segs,
        "data_nodes": data_nodes,
        "seconds": seconds,
        "spacing": spacing,
    }


# ----------------------------------------------------------------- measure


def angles_and_ratio(nodes, tris):
    """Per triangle: the three angles (degrees, at corners 0, 1, 2) and the
    radius ratio 2r/R = 16 A^2 / (perimeter l0 l1 l2)."""
    a, b, c = nodes[tris[:, 0]], nodes[tris[:, 1]], nodes[tris[:, 2]]
    # Local differences (the UTM case sits far from the origin).
    ab, bc, ca = b - a, c - b, a - c
    twice = np.abs(ab[:, 0] * (-ca[:, 1]) - ab[:, 1] * (-ca[:, 0]))

    def ang(u, v):
        return np.degrees(np.arctan2(twice, (u * v).sum(axis=1)))

    angles = np.stack([ang(ab, -ca), ang(bc, -ab), ang(ca, -bc)], axis=1)
    l0 = np.hypot(*ab.T)
    l1 = np.hypot(*bc.T)
    l2 = np.hypot(*ca.T)
    ratio = 4.0 * twice * twice / ((l0 + l1 + l2) * l0 * l1 * l2)
    return angles, np.minimum(ratio, 1.0)


def excused(mesh, angles):
    """psmesh's quality::excused_triangles on the common form: triangles
    touching a sharp corner, or with all three nodes on the constraint
    chains that leave one (up to the next data point)."""
    tris, doms = mesh["triangles"], mesh["domains"]
    on_boundary = set()
    adj = {}
    for a, b in mesh["segments"]:
        on_boundary.update((a, b))
        adj.setdefault(a, []).append(b)
        adj.setdefault(b, []).append(a)
    sums = {}
    for t in range(len(tris)):
        for k in range(3):
            v = int(tris[t, k])
            if v in on_boundary:
                key = (v, int(doms[t]))
                sums[key] = sums.get(key, 0.0) + angles[t, k]
    sharp = {v for (v, _), s in sums.items() if s < SHARP_CORNER_DEG}
    wedge = {}
    for c in sharp:
        for first in adj.get(c, []):
            prev, v = c, first
            chain = [c]
            for _ in range(len(mesh["nodes"])):
                chain.append(v)
                if v in mesh["data_nodes"] or len(adj.get(v, [])) != 2:
                    break
                nxt = [u for u in adj[v] if u != prev]
                prev, v = v, nxt[0]
            for u in chain:
                wedge.setdefault(u, set()).add(c)
    out = np.zeros(len(tris), dtype=bool)
    for t in range(len(tris)):
        vs = [int(v) for v in tris[t]]
        if any(v in sharp for v in vs):
            out[t] = True
            continue
        common = None
        for v in vs:
            w = wedge.get(v, set())
            common = w if common is None else (common & w)
        out[t] = bool(common)
    return out, len(sharp)


def measure(mesh):
    angles, ratio = angles_and_ratio(mesh["nodes"], mesh["triangles"])
    mins = angles.min(axis=1)
    ex, sharp = excused(mesh, angles)
    kept = mins[~ex]
    return {
        "triangles": int(len(mesh["triangles"])),
        "min_angle_deg": float(kept.min()) if len(kept) else float("nan"),
        "min_angle_all_deg": float(mins.min()),
        "mean_radius_ratio": float(ratio.mean()),
        "excused": int(ex.sum()),
        "sharp_corners": sharp,
        "seconds": mesh["seconds"],
    }


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(here)
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--geometries",
        default=os.path.join(os.path.dirname(root), "shared", "geometries"),
    )
    ap.add_argument("--psmesh", default=os.path.join(root, "target", "release", "psmesh"))
    ap.add_argument("--spacing-factor", type=float, default=1.0)
    ap.add_argument("--kernel", choices=["geo", "occ"], default="geo")
    ap.add_argument(
        "--sizes",
        choices=["points", "field"],
        default="points",
        help="Gmsh's sizes: from the data points (its default extension), or "
        "psmesh's spacing field (interpolated over psmesh's mesh of the case, "
        "from the .node file's spacing per node)",
    )
    ap.add_argument("--json", help="also write the figures to this file")
    ap.add_argument("cases", nargs="*", default=CASES)
    args = ap.parse_args()
    if not os.path.exists(args.psmesh):
        sys.exit(f"{args.psmesh} not found: cargo build --release --features cli")
    rows = []
    header = (
        f"{'case':<20} {'min angle gmsh':>14} {'psmesh':>8} {'mean 2r/R gmsh':>15} "
        f"{'psmesh':>8} {'triangles gmsh':>14} {'psmesh':>8}"
    )
    print(header)
    print("-" * len(header))
    for case in args.cases:
        path = os.path.join(args.geometries, case + ".json")
        with open(path) as f:
            geom = json.load(f)
        pm = psmesh_mesh(args.psmesh, path, args.spacing_factor, geom)
        field = (
            MeshField(pm["nodes"], pm["triangles"], pm["spacing"])
            if args.sizes == "field"
            else None
        )
        g = measure(gmsh_mesh(geom, args.spacing_factor, args.kernel, field))
        p = measure(pm)
        rows.append({"case": case, "gmsh": g, "psmesh": p})
        flag = lambda a, b: " " if a >= b else "<"  # noqa: E731
        print(
            f"{case:<20} {g['min_angle_deg']:>14.2f} {p['min_angle_deg']:>7.2f}"
            f"{flag(p['min_angle_deg'], g['min_angle_deg'])} "
            f"{g['mean_radius_ratio']:>15.4f} {p['mean_radius_ratio']:>7.4f}"
            f"{flag(p['mean_radius_ratio'], g['mean_radius_ratio'])} "
            f"{g['triangles']:>14} {p['triangles']:>8}",
            flush=True,
        )
    print(
        "\nmin angle: smallest angle, degrees, over the triangles not excused at "
        "sharp corners (psmesh's rule, applied to both); '<' marks psmesh below Gmsh."
    )
    for r in rows:
        g, p = r["gmsh"], r["psmesh"]
        if g["excused"] or p["excused"]:
            print(
                f"  {r['case']}: excused gmsh {g['excused']} ({g['sharp_corners']} sharp "
                f"corners, all-triangle min {g['min_angle_all_deg']:.2f}), psmesh "
                f"{p['excused']} ({p['sharp_corners']}, {p['min_angle_all_deg']:.2f})"
            )
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
