//! The measurement behind the default of `Options::alpha`: meshes the shared
//! `square` case (spacing 0.05) for a range of alpha and prints the triangle
//! count, the spacing efficiency tau and the smallest angle.
//!
//! ```sh
//! cargo run --release --example alpha_study
//! ```

use psmesh::quality::mesh_quality;
use psmesh::{generate, Geometry, Options};
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/geometries/square.json"
    );
    let geometry = Geometry::from_json_file(Path::new(path))?;
    // An equilateral mesh of side 0.05 on the unit square has 1 / (0.433 * 0.05^2) triangles.
    println!(
        "ideal equilateral triangle count: {:.0}",
        1.0 / (0.75f64.sqrt() / 2.0 * 0.05 * 0.05)
    );
    println!(
        "{:>6} {:>10} {:>8} {:>10} {:>12}",
        "alpha", "triangles", "tau", "min angle", "mean ratio"
    );
    for alpha in [0.5, 0.7, 0.85, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.7, 2.0] {
        let options = Options {
            alpha,
            ..Options::default()
        };
        let mesh = generate(&geometry, &options)?;
        let q = mesh_quality(&mesh);
        println!(
            "{alpha:>6.2} {:>10} {:>8.4} {:>10.2} {:>12.4}",
            mesh.triangles.len(),
            q.spacing_efficiency,
            q.min_angle_deg,
            q.mean_radius_ratio
        );
    }
    Ok(())
}
