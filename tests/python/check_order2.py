"""Gmsh and meshio read psmesh's order-2 files as quadratic triangles.

usage: check_order2.py FILE NODES TRIANGLES

A .msh file (4.1 or 2.2) is opened with the gmsh Python API: its surface
elements must all be of one type whose getElementProperties gives order 2
and 6 nodes (type 9), TRIANGLES of them, and NODES nodes. A .vtu file is
read with meshio: TRIANGLES cells of type triangle6 and NODES points.
"""
import sys

from common import fail, require

path, nodes, triangles = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
if path.endswith(".msh"):
    gmsh = require("gmsh")
    gmsh.initialize(readConfigFiles=False)
    gmsh.option.setNumber("General.Terminal", 0)
    try:
        gmsh.open(path)
    except Exception as error:
        fail(f"gmsh could not open {path}: {error}")
    found = len(gmsh.model.mesh.getNodes()[0])
    if found != nodes:
        fail(f"{path}: gmsh found {found} nodes, psmesh wrote {nodes}")
    types, tags, _ = gmsh.model.mesh.getElements(2)
    if len(types) != 1:
        fail(f"{path}: surface element types {list(types)}, expected one")
    name, dim, order, per, _, _ = gmsh.model.mesh.getElementProperties(types[0])[:6]
    if (dim, order, per) != (2, 2, 6):
        fail(f"{path}: element {name} has dimension {dim}, order {order}, {per} nodes")
    count = sum(len(t) for t in tags)
    if count != triangles:
        fail(f"{path}: gmsh found {count} elements, psmesh wrote {triangles}")
    line_types, _, _ = gmsh.model.mesh.getElements(1)
    line_orders = [gmsh.model.mesh.getElementProperties(t)[2] for t in line_types]
    gmsh.finalize()
    print(f"gmsh: {path}: {count} x {name} (order {order}), lines of order {line_orders}")
else:
    meshio = require("meshio")
    mesh = meshio.read(path)
    if len(mesh.points) != nodes:
        fail(f"{path}: meshio found {len(mesh.points)} points, psmesh wrote {nodes}")
    cells = sum(len(block.data) for block in mesh.cells if block.type == "triangle6")
    other = [block.type for block in mesh.cells if block.type not in ("triangle6", "line")]
    if cells != triangles or other:
        fail(f"{path}: {cells} triangle6 cells (expected {triangles}), other cell types {other}")
    print(f"meshio: {path}: {cells} triangle6 cells")
