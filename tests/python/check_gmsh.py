"""The gmsh Python API opens a psmesh .msh file without error and sees its content.

usage: check_gmsh.py FILE NODES TRIANGLES DOMAINS
"""
import sys

from common import fail, parse_domains, require

gmsh = require("gmsh")

path, nodes, triangles, domains = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), parse_domains(sys.argv[4])
gmsh.initialize(readConfigFiles=False)
gmsh.option.setNumber("General.Terminal", 0)
gmsh.logger.start()
try:
    gmsh.open(path)
except Exception as error:
    fail(f"gmsh could not open {path}: {error}; log: {gmsh.logger.get()}")
errors = [line for line in gmsh.logger.get() if line.startswith("Error")]
if errors:
    fail(f"gmsh reported errors opening {path}: {errors}")
node_tags = gmsh.model.mesh.getNodes()[0]
if len(node_tags) != nodes:
    fail(f"{path}: gmsh found {len(node_tags)} nodes, psmesh wrote {nodes}")
types, tags, _ = gmsh.model.mesh.getElements(2)
found = sum(len(t) for kind, t in zip(types, tags) if kind == 2)
if found != triangles:
    fail(f"{path}: gmsh found {found} triangles, psmesh wrote {triangles}")
counts = {}
for dim, tag in gmsh.model.getPhysicalGroups(2):
    name = gmsh.model.getPhysicalName(dim, tag)
    if name != f"domain_{tag}":
        fail(f"{path}: physical group {tag} is named {name!r}")
    total = 0
    for entity in gmsh.model.getEntitiesForPhysicalGroup(dim, tag):
        kinds, element_tags, _ = gmsh.model.mesh.getElements(dim, entity)
        total += sum(len(t) for t in element_tags)
    counts[tag] = total
if counts != domains:
    fail(f"{path}: triangles per physical group {counts}, psmesh wrote {domains}")
lines = len(gmsh.model.getPhysicalGroups(1))
gmsh.finalize()
print(f"gmsh {gmsh.__version__}: {path}: {nodes} nodes, {triangles} triangles, physical groups {counts}, {lines} ring groups")
