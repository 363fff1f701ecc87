"""meshio reads a psmesh .vtu or .msh file: node and cell counts and domain tags.

usage: check_meshio.py FILE NODES TRIANGLES DOMAINS LINES
DOMAINS is 'id:triangles,...'; LINES the number of line cells (boundary edges).
"""
import sys

from common import fail, parse_domains, require

meshio = require("meshio")
np = require("numpy")

path, nodes, triangles, domains, lines = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), parse_domains(sys.argv[4]), int(sys.argv[5])
mesh = meshio.read(path)
if len(mesh.points) != nodes:
    fail(f"{path}: meshio found {len(mesh.points)} points, psmesh wrote {nodes}")
tag = "domain" if path.endswith(".vtu") else "gmsh:physical"
if tag not in mesh.cell_data:
    fail(f"{path}: no cell data {tag!r}; meshio found {list(mesh.cell_data)}")
counts = {}
found_triangles = found_lines = 0
for block, values in zip(mesh.cells, mesh.cell_data[tag]):
    if block.type == "triangle":
        found_triangles += len(block.data)
        for value, count in zip(*np.unique(np.asarray(values), return_counts=True)):
            counts[int(value)] = counts.get(int(value), 0) + int(count)
    elif block.type == "line":
        found_lines += len(block.data)
    else:
        fail(f"{path}: unexpected cell type {block.type}")
if found_triangles != triangles:
    fail(f"{path}: meshio found {found_triangles} triangles, psmesh wrote {triangles}")
if found_lines != lines:
    fail(f"{path}: meshio found {found_lines} line cells, psmesh wrote {lines}")
if counts != domains:
    fail(f"{path}: triangles per {tag} {counts}, psmesh wrote {domains}")
if path.endswith(".vtu"):
    spacing = mesh.point_data.get("spacing")
    if spacing is None or len(spacing) != nodes or not np.all(np.asarray(spacing) > 0):
        fail(f"{path}: point data 'spacing' missing or not positive")
    if "MaterialIDs" not in mesh.cell_data:
        fail(f"{path}: no MaterialIDs cell data")
print(f"meshio {meshio.__version__}: {path}: {nodes} points, {triangles} triangles, {lines} lines, {tag} {counts}")
