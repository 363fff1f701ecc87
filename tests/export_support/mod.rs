//! Helpers of the export tests: the three shared cases meshed once per test
//! binary, the mesh's own boundary area, and running the Python checks.
#![allow(dead_code)] // each test binary uses a different subset

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use psmesh::{Mesh, Options};

/// The shared cases every writer is tested on.
pub const CASES: [&str; 3] = ["nested_three.json", "flange.json", "aquifer_utm.json"];

/// The mesh of a shared case with the default options, made once.
pub fn mesh(case: &str) -> &'static Mesh {
    static MESHES: OnceLock<Vec<Mesh>> = OnceLock::new();
    let meshes = MESHES.get_or_init(|| {
        CASES
            .iter()
            .map(|c| {
                let geometry = crate::common::shared_case(c);
                psmesh::generate(&geometry, &Options::default())
                    .unwrap_or_else(|e| panic!("{c}: {e}"))
            })
            .collect()
    });
    let index = CASES
        .iter()
        .position(|c| *c == case)
        .unwrap_or_else(|| panic!("{case} is not one of {CASES:?}"));
    &meshes[index]
}

/// Area enclosed by the mesh's own boundary: half the sum of cross products
/// over the ring edges (domain on the left; an edge shared by two domains
/// appears once per side and cancels), from differences to the first node so
/// UTM coordinates keep their digits. With curved edges meshed as chords this
/// is the area the mesh covers, not the true curved area.
pub fn boundary_area(mesh: &Mesh) -> f64 {
    let o = mesh.nodes[0];
    let mut twice = 0.0;
    for e in mesh.boundary_edges.iter().filter(|e| e.domain != 0) {
        let [a, b] = e.nodes.map(|v| mesh.nodes[v as usize]);
        twice += (a[0] - o[0]) * (b[1] - o[1]) - (b[0] - o[0]) * (a[1] - o[1]);
    }
    0.5 * twice
}

/// Perimeter of the mesh: the ring edges with a triangle on one side only.
pub fn boundary_length(mesh: &Mesh) -> f64 {
    let mut directed = std::collections::HashSet::new();
    for t in &mesh.triangles {
        for i in 0..3 {
            directed.insert((t[i], t[(i + 1) % 3]));
        }
    }
    let mut seen = std::collections::HashSet::new();
    mesh.boundary_edges
        .iter()
        .filter(|e| e.domain != 0)
        .filter(|e| !directed.contains(&(e.nodes[1], e.nodes[0])))
        .filter(|e| seen.insert(e.nodes))
        .map(|e| {
            let [a, b] = e.nodes.map(|v| mesh.nodes[v as usize]);
            (b[0] - a[0]).hypot(b[1] - a[1])
        })
        .sum()
}

/// Triangles per domain as `id:count,...` (what the Python checks take).
pub fn domain_counts(mesh: &Mesh) -> String {
    let mut counts: BTreeMap<i32, usize> = BTreeMap::new();
    for &d in &mesh.triangle_domain {
        *counts.entry(d).or_default() += 1;
    }
    counts
        .iter()
        .map(|(d, n)| format!("{d}:{n}"))
        .collect::<Vec<_>>()
        .join(",")
}

/// Runs `python3 tests/python/<script> args...` and panics with its output
/// unless it exits 0. A missing Python package is a failure that says so
/// (exit status 3 from `common.require`), never a skip.
pub fn python(script: &str, args: &[&str]) -> String {
    let scripts = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python");
    let output = Command::new("python3")
        .arg(scripts.join(script))
        .args(args)
        .current_dir(&scripts)
        .output()
        .unwrap_or_else(|e| {
            panic!("cannot run python3 ({e}): install Python 3 (./run-tests.sh checks for it)")
        });
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    match output.status.code() {
        Some(0) => {
            print!("{stdout}");
            stdout
        }
        Some(3) => panic!(
            "{script}: a Python package is missing, so this check cannot run (it is \
             never skipped): {stderr}"
        ),
        _ => panic!(
            "{script} {args:?} failed ({}):\n--- stdout\n{stdout}\n--- stderr\n{stderr}",
            output.status
        ),
    }
}

/// A path inside `dir` as &str.
pub fn path_in(dir: &Path, name: &str) -> PathBuf {
    dir.join(name)
}
