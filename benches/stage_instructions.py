#!/usr/bin/env python3
"""Instructions per triangle of each meshing stage, for every shared case and
for the unit disk meshed to the same triangle count, counted by
valgrind's callgrind (`psmesh mesh CASE --threads 1 --json`, nothing written;
the summary's quality figures are computed after the stages, outside them).

    python3 benches/stage_instructions.py                 # every shared case
    python3 benches/stage_instructions.py ratio_ortho flange:0.2

Instruction counts do not depend on what else the machine is doing, so two
builds, or a case and the disk, compare to the percent on a shared machine
where times vary by half from run to run. They are not times: a stage that
misses the cache or mispredicts its branches costs more time per
instruction (measured on a 2-core EPYC: a job's time ratio to the same-size
disk runs from 0.7 to 1.7 times its instruction ratio, the 400k-700k
triangle graded jobs at the top). A case is
`NAME` or `NAME:FACTOR` (the spacing factor). Needs valgrind
(`apt-get install valgrind`); asserts nothing.
"""
import json, math, os, re, shutil, subprocess, sys, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.path.join(ROOT, "..", "shared", "geometries")
EXE = os.path.join(ROOT, "target", "release", "psmesh")

# The stages, by the function whose inclusive count is the stage's.
STAGES = [
    ("meshing", "psmesh::mesher::run_stages"),
    ("boundary", "psmesh::mesher::boundary_stage"),
    ("field", "psmesh::mesher::field::build"),
    ("interior", "psmesh::mesher::per_domain::interior_points"),
    ("smoothing", "psmesh::mesher::per_domain::smoothing"),
    ("of it: optimize_angles", "psmesh::smooth::optimize_angles"),
    ("of it: smooth_worst", "psmesh::smooth::smooth_worst"),
]


def triangles(name, factor):
    out = subprocess.run([EXE, "mesh", os.path.join(SHARED, name + ".json"), "--spacing-factor",
                          str(factor), "--threads", "1", "--json"],
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out)["triangles"]


def counts(name, factor, work):
    """The job's triangle count (from the run's own summary) and each stage's instructions."""
    out = os.path.join(work, f"{name}-{factor}.callgrind")
    run = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", EXE, "mesh",
                          os.path.join(SHARED, name + ".json"), "--spacing-factor", str(factor),
                          "--threads", "1", "--json"], check=True, capture_output=True, text=True)
    triangles_made = json.loads(run.stdout)["triangles"]
    text = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", out], check=True,
                          capture_output=True, text=True).stdout
    found = {}
    for label, function in STAGES:
        # A stage function may appear in several rows (inlined copies): the largest is its own.
        rows = re.findall(r"^\s*([\d,]+) \([^)]*\)\s+\S*:" + re.escape(function) + r"(?: \[|$)", text, re.M)
        found[label] = max((int(r.replace(",", "")) for r in rows), default=None)
    return triangles_made, found


def main():
    if shutil.which("valgrind") is None or shutil.which("callgrind_annotate") is None:
        sys.exit("stage_instructions.py needs valgrind and callgrind_annotate: apt-get install valgrind")
    subprocess.run(["cargo", "build", "--release", "--features", "cli", "--bin", "psmesh"],
                   cwd=ROOT, check=True)
    jobs = []
    for arg in sys.argv[1:] or sorted(n[:-5] for n in os.listdir(SHARED) if n.endswith(".json")):
        name, _, factor = arg.partition(":")
        jobs.append((name, float(factor or 1.0)))
    disk_at_one = triangles("disk", 1.0)
    header = "| job | triangles | " + " | ".join(l for l, _ in STAGES) + " |"
    print("Thousands of instructions per triangle (callgrind, one thread); each job, then the disk "
          "at its triangle count.\n")
    print(header)
    print("|" + " --- |" * (len(STAGES) + 2))
    with tempfile.TemporaryDirectory() as work:
        for name, factor in jobs:
            n, found = counts(name, factor, work)
            rows = [(f"{name} x{factor:g}", n, found)]
            if name != "disk":
                disk_factor = math.sqrt(disk_at_one / n)
                rows.append((f"disk x{disk_factor:.4f}", *counts("disk", disk_factor, work)))
            for label, count, found in rows:
                cells = ["-" if found[l] is None else f"{found[l] / count / 1000:.2f}" for l, _ in STAGES]
                print(f"| {label} | {count} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
