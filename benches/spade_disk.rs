//! spade's Delaunay bulk load of the nodes psmesh makes on `disk.json`, for
//! `benches/disk_vs_triangle.py` (which calls it and writes BENCHMARKS.md).
//!
//! ```text
//! PSMESH_SPACING_FACTOR=0.135 cargo bench --bench spade_disk
//! ```
//!
//! Prints one JSON line: the spacing factor, psmesh's triangle count, and
//! spade's triangle count and seconds for a bulk load of psmesh's nodes
//! (unconstrained: a lower bound on any Delaunay mesher's time for that
//! node set). A report, not a timed test.

use std::path::Path;
use std::time::Instant;

use psmesh::{Geometry, Options};
use spade::{DelaunayTriangulation, Point2, Triangulation};

fn main() {
    let factor: f64 = std::env::var("PSMESH_SPACING_FACTOR")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0.135);
    let path = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/geometries/disk.json"
    ));
    let geometry = Geometry::from_json_file(path).expect("disk.json");
    let options = Options {
        spacing_factor: factor,
        ..Options::default()
    };
    let mesh = psmesh::generate(&geometry, &options).expect("psmesh mesh");
    let vertices: Vec<Point2<f64>> = mesh.nodes.iter().map(|p| Point2::new(p[0], p[1])).collect();
    let mut best = f64::INFINITY;
    let mut triangles = 0;
    for _ in 0..3 {
        let started = Instant::now();
        let dt = DelaunayTriangulation::<Point2<f64>>::bulk_load(vertices.clone())
            .expect("spade bulk load");
        best = best.min(started.elapsed().as_secs_f64());
        triangles = dt.num_inner_faces();
    }
    println!(
        "{{\"factor\": {factor}, \"psmesh_triangles\": {}, \"spade_triangles\": {triangles}, \"spade_seconds_min\": {best}}}",
        mesh.triangles.len()
    );
}
