//! The caller's background mesh as a spacing field, at scale: the unit
//! square with a field graded from a fine corner (a data point of spacing
//! h / 8 at the corner (0, 0), h elsewhere) meshed to about 1,000,000
//! triangles with the geometry's field alone, then the same job with that
//! mesh (about 1,000,000 triangles, its `spacing` per node) as the
//! background mesh; medians of `PSMESH_BENCH_REPEATS` (5) runs each and
//! their ratio (the bar: at most 1.5), as a table. It asserts nothing.
//!
//! `cargo bench --bench caller_field`; `PSMESH_BENCH_TRIANGLES=200000`
//! picks another size.

use std::time::Instant;

use psmesh::{BackgroundMesh, Geometry, Mesh, Options};

/// The unit square, spacing `h` but `h / 8` at the corner (0, 0).
fn graded_square(h: f64) -> Geometry {
    let mut g = Geometry::new();
    g.add_point(0.0, 0.0, h / 8.0);
    for (x, y) in [(1.0, 0.0), (1.0, 1.0), (0.0, 1.0)] {
        g.add_point(x, y, h);
    }
    g.add_domain(1).unwrap();
    g.add_ring(1, &[0, 1, 2, 3], None).unwrap();
    g
}

fn run(geometry: &Geometry) -> (f64, Mesh) {
    let started = Instant::now();
    let mesh = psmesh::generate(geometry, &Options::default()).expect("benchmark mesh");
    (started.elapsed().as_secs_f64(), mesh)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let target: f64 = std::env::var("PSMESH_BENCH_TRIANGLES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1_000_000.0);
    let repeats: usize = std::env::var("PSMESH_BENCH_REPEATS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(5);
    // Calibrate h on a small run (triangles grow as 1 / h^2).
    let (_, probe) = run(&graded_square(0.02));
    let h = 0.02 * (probe.triangles.len() as f64 / target).sqrt();
    let geometry = graded_square(h);
    let (_, first) = run(&geometry);
    let mut with_background = geometry.clone();
    with_background.set_background_mesh(BackgroundMesh {
        nodes: first.nodes.clone(),
        triangles: first.triangles.clone(),
        spacing: first.node_spacing.clone(),
    });
    let mut alone = Vec::new();
    let mut caller = Vec::new();
    let mut counts = (0, 0);
    for _ in 0..repeats {
        let (t, m) = run(&geometry);
        alone.push(t);
        counts.0 = m.triangles.len();
        let (t, m) = run(&with_background);
        caller.push(t);
        counts.1 = m.triangles.len();
    }
    let (a, c) = (median(alone), median(caller));
    println!(
        "| background mesh triangles | triangles, geometry's field alone | time (s) | \
         triangles, with the background mesh | time (s) | ratio |"
    );
    println!("| --- | --- | --- | --- | --- | --- |");
    println!(
        "| {} | {} | {a:.3} | {} | {c:.3} | {:.3} |",
        first.triangles.len(),
        counts.0,
        counts.1,
        c / a
    );
}
