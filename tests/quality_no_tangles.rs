//! Smoothing never tangles (issue 8): every shared geometry, each interior
//! method, 0, 1, 5 and 50 smoothing sweeps: every invariant holds (every
//! triangle strictly counter-clockwise, no zero area) and the quality
//! report counts no inverted or degenerate triangle.

mod common;

use common::{shared_case, sharpest_corner_deg, verify_mesh_with};
use psmesh::quality::mesh_quality;
use psmesh::{InteriorMethod, Options};

#[test]
fn no_method_and_no_sweep_count_inverts_or_flattens_a_triangle() {
    let mut names: Vec<String> = std::fs::read_dir(common::shared_case_path(""))
        .expect("shared geometries")
        .filter_map(|e| {
            e.ok()?
                .file_name()
                .into_string()
                .ok()?
                .strip_suffix(".json")
                .map(str::to_owned)
        })
        .collect();
    names.sort();
    assert!(names.len() >= 8, "{names:?}");
    for name in &names {
        let geometry = shared_case(&format!("{name}.json"));
        for method in [
            InteriorMethod::Direct,
            InteriorMethod::PreTest,
            InteriorMethod::Quality,
        ] {
            for sweeps in [0, 1, 5, 50] {
                let options = Options {
                    method,
                    smoothing_iterations: sweeps,
                    ..Options::default()
                };
                let mesh = psmesh::generate(&geometry, &options)
                    .unwrap_or_else(|e| panic!("{name} {method:?} {sweeps}: {e}"));
                // The quality guarantee may refine below the field (down
                // to its floor, 1/1024 of it) where the angle needs it,
                // so the minimum node distance is the paper's methods' rule.
                let min_distance =
                    method != InteriorMethod::Quality && sharpest_corner_deg(&geometry) >= 30.0;
                verify_mesh_with(&mesh, &geometry, min_distance)
                    .unwrap_or_else(|e| panic!("{name} {method:?} {sweeps} sweeps: {e}"));
                let q = mesh_quality(&mesh);
                assert_eq!(q.inverted_triangles, 0, "{name} {method:?} {sweeps}: {q}");
                assert_eq!(q.degenerate_triangles, 0, "{name} {method:?} {sweeps}: {q}");
                println!("{name} {method:?} {sweeps} sweeps: {q}");
            }
        }
    }
}
