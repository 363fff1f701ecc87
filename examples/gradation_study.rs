//! The measurement behind the default of `Options::gradation`: meshes the
//! shared `aquifer_utm` (wells of 10 m, 400 m elsewhere) and
//! `nine_domains` cases with g = 0 (off), 0.2, 0.3 and 0.5, by the direct
//! and the quality method, and prints the node count, the smallest angle,
//! the mean radius ratio, tau (against the graded spacing) and the largest
//! size jump between neighbouring triangles (sqrt of their area ratio).
//!
//! ```sh
//! cargo run --release --example gradation_study
//! ```

use psmesh::quality::mesh_quality;
use psmesh::{generate, Geometry, InteriorMethod, Mesh, Options, NO_NEIGHBOR};
use std::path::Path;

/// The largest sqrt(area ratio) of two triangles across an edge.
fn largest_jump(mesh: &Mesh) -> f64 {
    let area = |t: &[u32; 3]| {
        let [a, b, c] = t.map(|v| mesh.nodes[v as usize]);
        0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])).abs()
    };
    let mut worst: f64 = 1.0;
    for (t, n) in mesh.triangles.iter().zip(&mesh.neighbors) {
        for &u in n {
            if u != NO_NEIGHBOR {
                let r = area(t) / area(&mesh.triangles[u as usize]);
                worst = worst.max(r.sqrt());
            }
        }
    }
    worst
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!(
        "{:>14} {:>8} {:>5} {:>8} {:>10} {:>12} {:>8} {:>8}",
        "case", "method", "g", "nodes", "min angle", "mean ratio", "tau", "jump"
    );
    for case in ["aquifer_utm", "nine_domains"] {
        let path = format!(
            "{}/../shared/geometries/{case}.json",
            env!("CARGO_MANIFEST_DIR")
        );
        let geometry = Geometry::from_json_file(Path::new(&path))?;
        for method in [InteriorMethod::Direct, InteriorMethod::Quality] {
            for gradation in [0.0, 0.2, 0.3, 0.5] {
                let options = Options {
                    method,
                    gradation,
                    ..Options::default()
                };
                let mesh = generate(&geometry, &options)?;
                let q = mesh_quality(&mesh);
                println!(
                    "{case:>14} {:>8} {gradation:>5.1} {:>8} {:>10.2} {:>12.4} {:>8.4} {:>8.2}",
                    method.name(),
                    mesh.nodes.len(),
                    q.min_angle_deg,
                    q.mean_radius_ratio,
                    q.spacing_efficiency,
                    largest_jump(&mesh)
                );
            }
        }
    }
    Ok(())
}
