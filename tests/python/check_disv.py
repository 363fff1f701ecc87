"""FloPy loads a psmesh MODFLOW 6 DISV file into a VertexGrid; the cells are valid.

usage: check_disv.py FILE CELLS AREA [EXPECTED]
       check_disv.py (FILE CELLS AREA EXPECTED)...  (several files, one FloPy import)

Checks: the grid is a VertexGrid with CELLS cells; every cell's area is
positive by MODFLOW 6's rule (vertices clockwise); the areas sum to AREA
(the mesh's own boundary polygon) within 1e-9 relative; every cell centre
lies inside its cell or on its boundary.

EXPECTED (written by the Rust test from psmesh's own grid): a first line
`nlay N active K` (K the active cells of each layer, -1 without IDOMAIN),
then one line `area xc yc top botm1 botm2 ...` per cell. FloPy's layer
count, IDOMAIN, and each cell's top and bottoms must match exactly; each
cell's area (from FloPy's vertices, and FloPy's own
`VertexGrid.area` within the rounding of its shoelace sum on absolute
coordinates) and centre must agree with psmesh's to 1e-12 relative.
"""
import os
import shutil
import sys
import tempfile

from common import fail, require

flopy = require("flopy")

NAME_FILE = """BEGIN OPTIONS
END OPTIONS
BEGIN TIMING
  TDIS6 sim.tdis
END TIMING
BEGIN MODELS
  GWF6 model.nam model
END MODELS
BEGIN EXCHANGES
END EXCHANGES
BEGIN SOLUTIONGROUP 1
  IMS6 model.ims model
END SOLUTIONGROUP
"""
TDIS = "BEGIN OPTIONS\nEND OPTIONS\nBEGIN DIMENSIONS\n  NPER 1\nEND DIMENSIONS\nBEGIN PERIODDATA\n  1.0 1 1.0\nEND PERIODDATA\n"
MODEL = "BEGIN OPTIONS\nEND OPTIONS\nBEGIN PACKAGES\n  DISV6 model.disv disv\nEND PACKAGES\n"

def check(path, cells, area, expected_path):
    expected = None
    if expected_path is not None:
        with open(expected_path) as f:
            header = f.readline().split()
            expected_nlay, expected_active = int(header[1]), int(header[3])
            expected = [tuple(float(v) for v in line.split()) for line in f if line.strip()]
    workspace = tempfile.mkdtemp(prefix="psmesh-disv-")
    try:
        shutil.copy(path, os.path.join(workspace, "model.disv"))
        for name, text in [("mfsim.nam", NAME_FILE), ("sim.tdis", TDIS), ("model.nam", MODEL),
                           ("model.ims", "BEGIN OPTIONS\nEND OPTIONS\n")]:
            with open(os.path.join(workspace, name), "w") as f:
                f.write(text)
        sim = flopy.mf6.MFSimulation.load(sim_ws=workspace, verbosity_level=0)
        grid = sim.get_model("model").modelgrid
        flopy_areas = grid.area
    finally:
        shutil.rmtree(workspace, ignore_errors=True)

    if type(grid).__name__ != "VertexGrid":
        fail(f"{path}: FloPy made a {type(grid).__name__}, not a VertexGrid")
    if grid.ncpl != cells:
        fail(f"{path}: FloPy found {grid.ncpl} cells, psmesh wrote {cells}")

    xc, yc = grid.xcellcenters, grid.ycellcenters
    total = 0.0
    for c in range(grid.ncpl):
        ring = [tuple(v) for v in grid.get_cell_vertices(c)]
        if len(ring) > 1 and ring[0] == ring[-1]:
            ring.pop()
        x0, y0 = ring[0]
        # MODFLOW 6's rule: clockwise vertices give a positive area. From
        # differences to the first vertex, so UTM coordinates keep their digits.
        twice = 0.0
        for k in range(1, len(ring) - 1):
            ax, ay = ring[k][0] - x0, ring[k][1] - y0
            bx, by = ring[k + 1][0] - x0, ring[k + 1][1] - y0
            twice += ax * by - bx * ay
        cell_area = -0.5 * twice
        if expected is not None:
            want_area, want_x, want_y = expected[c][:3]
            if abs(cell_area - want_area) > 1e-12 * want_area:
                fail(f"{path}: cell {c + 1}: area {cell_area!r} from FloPy's vertices, psmesh's {want_area!r}")
            # FloPy's own shoelace sums products of absolute coordinates: its rounding.
            terms = sum(abs(ring[k - 1][0] * ring[k][1]) + abs(ring[k - 1][1] * ring[k][0]) for k in range(len(ring)))
            if abs(flopy_areas[c] - want_area) > max(1e-12 * want_area, 4 * len(ring) * 2.2e-16 * terms):
                fail(f"{path}: cell {c + 1}: VertexGrid.area {flopy_areas[c]!r}, psmesh's {want_area!r}")
            scale = max(abs(want_x), abs(want_y), 1.0)
            if abs(xc[c] - want_x) > 1e-12 * scale or abs(yc[c] - want_y) > 1e-12 * scale:
                fail(f"{path}: cell {c + 1}: centre ({xc[c]!r}, {yc[c]!r}), psmesh's ({want_x!r}, {want_y!r})")
        if not cell_area > 0.0:
            fail(f"{path}: cell {c + 1} has area {cell_area} by MODFLOW 6's clockwise rule: {ring}")
        total += cell_area
        # The centre inside the cell or on its boundary (winding number, boundary inclusive).
        px, py = xc[c] - x0, yc[c] - y0
        scale = max(abs(v[0] - x0) + abs(v[1] - y0) for v in ring)
        inside, on_boundary = False, False
        for k in range(len(ring)):
            ax, ay = ring[k][0] - x0, ring[k][1] - y0
            bx, by = ring[(k + 1) % len(ring)][0] - x0, ring[(k + 1) % len(ring)][1] - y0
            cross = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
            if abs(cross) <= 1e-12 * scale * scale and min(ax, bx) - 1e-12 * scale <= px <= max(ax, bx) + 1e-12 * scale \
                    and min(ay, by) - 1e-12 * scale <= py <= max(ay, by) + 1e-12 * scale:
                on_boundary = True
            if (ay > py) != (by > py) and px < ax + (bx - ax) * (py - ay) / (by - ay):
                inside = not inside
        if not (inside or on_boundary):
            fail(f"{path}: the centre ({xc[c]}, {yc[c]}) of cell {c + 1} is outside it: {ring}")
    if expected is not None:
        if grid.nlay != expected_nlay:
            fail(f"{path}: FloPy found {grid.nlay} layers, psmesh wrote {expected_nlay}")
        top, botm = grid.top, grid.botm
        for c in range(grid.ncpl):
            want = expected[c][3:]
            if len(want) != 1 + grid.nlay:
                fail(f"{path}: cell {c + 1}: {len(want)} expected elevations for {grid.nlay} layers")
            if float(top[c]) != want[0]:
                fail(f"{path}: cell {c + 1}: FloPy's top {float(top[c])!r}, psmesh wrote {want[0]!r}")
            for layer in range(grid.nlay):
                if float(botm[layer][c]) != want[1 + layer]:
                    fail(f"{path}: cell {c + 1}: FloPy's layer {layer + 1} bottom {float(botm[layer][c])!r}, psmesh wrote {want[1 + layer]!r}")
        if expected_active >= 0:
            idomain = grid.idomain
            for layer in range(grid.nlay):
                active = int((idomain[layer] > 0).sum())
                if active != expected_active:
                    fail(f"{path}: layer {layer + 1} has {active} active cells in FloPy's IDOMAIN, psmesh wrote {expected_active}")
    if abs(total - area) > 1e-9 * abs(area):
        fail(f"{path}: cell areas sum to {total!r}, the domain area is {area!r} (relative {abs(total - area) / area:e})")
    print(f"flopy {flopy.__version__}: {path}: VertexGrid of {grid.ncpl} cells, {grid.nvert} vertices, area {float(total)!r} (domain {area!r})")


arguments = sys.argv[1:]
if len(arguments) == 3:
    check(arguments[0], int(arguments[1]), float(arguments[2]), None)
elif arguments and len(arguments) % 4 == 0:
    for k in range(0, len(arguments), 4):
        check(arguments[k], int(arguments[k + 1]), float(arguments[k + 2]), arguments[k + 3])
else:
    fail(f"usage: check_disv.py FILE CELLS AREA [EXPECTED], got {arguments}")
