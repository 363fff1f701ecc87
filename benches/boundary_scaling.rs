//! Scaling of validation and of the boundary stage (issue 11, part 4) on a
//! wavy thin strip: N data points on a sinusoidal strip whose width is 1e-3
//! of its length, each with the spacing of its edge, so eq. (5) adds no
//! point between them and the boundary stage inserts exactly the data.
//!
//! Prints, for N = 25k, 50k, 100k and 200k (`PSMESH_BENCH_POINTS=...`
//! picks others), the validation time and the time from the validated
//! geometry to the end of boundary recovery (the run is stopped there by a
//! node budget below the interior's expected count, so the interior stage
//! never runs), and the ratio of each to the previous size; for an
//! O(n log n) stage the ratio per doubling is a little above 2. Asserts
//! nothing.

use std::time::Instant;

use psmesh::{Geometry, MeshError, Options};

/// The strip: bottom edge y = A sin(2 pi x / lambda) from x = 0 to 1, top
/// edge the same shifted up by the width, `n` points in all.
fn wavy_strip(n: usize) -> Geometry {
    let per_side = n / 2;
    let (amplitude, wavelength, width) = (0.01, 0.1, 1e-3);
    let y = |x: f64| amplitude * (std::f64::consts::TAU * x / wavelength).sin();
    let mut xy = Vec::with_capacity(n);
    for i in 0..per_side {
        let x = i as f64 / (per_side - 1) as f64;
        xy.push([x, y(x)]);
    }
    for i in (0..per_side).rev() {
        let x = i as f64 / (per_side - 1) as f64;
        xy.push([x, y(x) + width]);
    }
    let mut g = Geometry::new();
    let count = xy.len();
    for k in 0..count {
        let (p, q) = (xy[k], xy[(k + 1) % count]);
        let edge = (q[0] - p[0]).hypot(q[1] - p[1]);
        let before = xy[(k + count - 1) % count];
        let previous = (p[0] - before[0]).hypot(p[1] - before[1]);
        g.add_point(p[0], p[1], edge.min(previous));
    }
    g.add_domain(1).expect("domain");
    let ring: Vec<u32> = (0..count as u32).collect();
    g.add_ring(1, &ring, None).expect("ring");
    g
}

fn main() {
    let sizes: Vec<usize> = std::env::var("PSMESH_BENCH_POINTS")
        .ok()
        .map(|s| s.split(',').filter_map(|t| t.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![25_000, 50_000, 100_000, 200_000]);
    println!("wavy thin strip (width 1e-3 x length), spacing = edge length");
    println!(
        "{:>8} {:>12} {:>7} {:>22} {:>7} {:>10}",
        "points", "validation s", "ratio", "boundary+recovery s", "ratio", "nodes"
    );
    let mut previous: Option<(f64, f64)> = None;
    for n in sizes {
        let geometry = wavy_strip(n);
        let started = Instant::now();
        let valid = geometry.validate().expect("valid strip");
        let validation = started.elapsed().as_secs_f64();
        // A budget above the boundary's nodes and below the interior's
        // expected count: the run ends after boundary recovery.
        let options = Options {
            max_nodes: 3 * n,
            ..Options::default()
        };
        let started = Instant::now();
        let result = psmesh::generate_valid(&valid, &options);
        let boundary = started.elapsed().as_secs_f64();
        let nodes = match result {
            Err(MeshError::LimitReached {
                stage: "interior points",
                ..
            }) => n,
            Ok(mesh) => mesh.nodes.len(),
            Err(e) => panic!("{n} points: {e}"),
        };
        let ratio = |now: f64, before: Option<f64>| {
            before.map_or("-".to_string(), |b| format!("{:.2}", now / b))
        };
        println!(
            "{:>8} {:>12.4} {:>7} {:>22.4} {:>7} {:>10}",
            n,
            validation,
            ratio(validation, previous.map(|p| p.0)),
            boundary,
            ratio(boundary, previous.map(|p| p.1)),
            nodes
        );
        previous = Some((validation, boundary));
    }
}
