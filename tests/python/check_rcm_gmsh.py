"""Gmsh's reverse Cuthill-McKee (RCMK) on a psmesh .msh file, against psmesh's RCM.

usage: check_rcm_gmsh.py FILE PSMESH_BANDWIDTH RATIO

Loads the mesh, asks gmsh.model.mesh.computeRenumbering(method="RCMK") for a
node numbering, measures the bandwidth (max |i - j| over the nodes of an
element) and profile (sum over rows i of i - the smallest j adjacent to i)
of the element pattern under it, and fails unless psmesh's bandwidth is at
most RATIO times Gmsh's. Prints `gmsh_rcmk BANDWIDTH PROFILE`.
"""
import sys

from common import fail, require

gmsh = require("gmsh")

path, ours, ratio = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
gmsh.initialize(readConfigFiles=False)
gmsh.option.setNumber("General.Terminal", 0)
try:
    gmsh.open(path)
except Exception as error:
    fail(f"gmsh could not open {path}: {error}")
old, new = gmsh.model.mesh.computeRenumbering(method="RCMK")
number = {int(o): int(n) for o, n in zip(old, new)}
if len(set(number.values())) != len(number):
    fail(f"{path}: Gmsh's RCMK numbering is not one to one")
smallest = {n: n for n in number.values()}
bandwidth = 0
types, _, element_nodes = gmsh.model.mesh.getElements(2)
for kind, nodes in zip(types, element_nodes):
    per = gmsh.model.mesh.getElementProperties(kind)[3]
    for k in range(0, len(nodes), per):
        ids = [number[int(v)] for v in nodes[k : k + per]]
        lo, hi = min(ids), max(ids)
        bandwidth = max(bandwidth, hi - lo)
        for v in ids:
            if lo < smallest[v]:
                smallest[v] = lo
profile = sum(v - s for v, s in smallest.items())
gmsh.finalize()
print(f"gmsh_rcmk {bandwidth} {profile}")
if ours > ratio * bandwidth:
    fail(f"{path}: psmesh's RCM bandwidth {ours} exceeds {ratio} x Gmsh's RCMK bandwidth {bandwidth}")
