//! Adaptive remeshing with a background mesh: on the unit square, the
//! function u = tanh((r - 0.5) / 0.01), r the distance to the corner (0, 0),
//! a circular front of width 0.01. Each round meshes, computes the P1
//! interpolation error of u per element, sets the spacing per node so that
//! the error would be equidistributed (h_new = h (target / error)^(1/2),
//! clamped to [h / 4, 2 h]) and remeshes with that as the background mesh.
//! The table gives every round's nodes, L2 interpolation error and time, and
//! the L2 error of a uniform mesh with the node count of the last round.
//!
//! `cargo run --release --example adapt`
//!
//! `tests/adapt.rs` runs the same loop and asserts its bar (the adapted
//! error at most a third of the uniform mesh's, the last round's node
//! count within 10 % of the round before).

use std::time::Instant;

use psmesh::{generate, BackgroundMesh, Geometry, Mesh, Options};

/// Width of the front.
pub const WIDTH: f64 = 0.01;

/// The function the loop adapts to.
pub fn u(x: f64, y: f64) -> f64 {
    (((x * x + y * y).sqrt() - 0.5) / WIDTH).tanh()
}

/// The unit square with spacing `h` at its corners.
pub fn unit_square(h: f64) -> Geometry {
    let mut g = Geometry::new();
    for (x, y) in [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)] {
        g.add_point(x, y, h);
    }
    g.add_domain(1).expect("domain 1");
    g.add_ring(1, &[0, 1, 2, 3], None).expect("the square");
    g
}

/// Points of a triangle for the error of the P1 interpolant: barycentric
/// weights of a 4 x 4 subdivision's sub-triangle centroids (16 points, each
/// weighing 1/16 of the area).
fn sample_weights() -> Vec<[f64; 3]> {
    let n = 4;
    let mut out = Vec::new();
    for i in 0..n {
        for j in 0..n - i {
            // Upward sub-triangle (i, j), (i + 1, j), (i, j + 1).
            let (a, b) = (i as f64 + 1.0 / 3.0, j as f64 + 1.0 / 3.0);
            out.push([a / n as f64, b / n as f64]);
            if i + j + 1 < n {
                // Downward sub-triangle (i + 1, j), (i, j + 1), (i + 1, j + 1).
                let (a, b) = (i as f64 + 2.0 / 3.0, j as f64 + 2.0 / 3.0);
                out.push([a / n as f64, b / n as f64]);
            }
        }
    }
    out.into_iter().map(|[s, t]| [1.0 - s - t, s, t]).collect()
}

/// Per element: the largest |u - I u| at the sample points, and the
/// integral of (u - I u)^2 over it.
pub fn element_errors(mesh: &Mesh) -> (Vec<f64>, Vec<f64>) {
    let weights = sample_weights();
    let values: Vec<f64> = mesh.nodes.iter().map(|p| u(p[0], p[1])).collect();
    let mut max = Vec::with_capacity(mesh.triangles.len());
    let mut squared = Vec::with_capacity(mesh.triangles.len());
    for t in &mesh.triangles {
        let p = t.map(|v| mesh.nodes[v as usize]);
        let f = t.map(|v| values[v as usize]);
        let area = 0.5
            * ((p[1][0] - p[0][0]) * (p[2][1] - p[0][1])
                - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]));
        let (mut worst, mut sum) = (0.0f64, 0.0);
        for w in &weights {
            let x = w[0] * p[0][0] + w[1] * p[1][0] + w[2] * p[2][0];
            let y = w[0] * p[0][1] + w[1] * p[1][1] + w[2] * p[2][1];
            let e = u(x, y) - (w[0] * f[0] + w[1] * f[1] + w[2] * f[2]);
            worst = worst.max(e.abs());
            sum += e * e;
        }
        max.push(worst);
        squared.push(sum * area / weights.len() as f64);
    }
    (max, squared)
}

/// The L2 norm of u - I u over the mesh.
pub fn l2_error(mesh: &Mesh) -> f64 {
    element_errors(mesh).1.iter().sum::<f64>().sqrt()
}

/// The next background mesh: every node's spacing times
/// (target / error)^(1/2), the error the largest of its elements',
/// clamped to [h / 4, 2 h].
pub fn next_background(mesh: &Mesh, target: f64) -> BackgroundMesh {
    let (max, _) = element_errors(mesh);
    let mut node_error = vec![0.0f64; mesh.nodes.len()];
    for (t, e) in mesh.triangles.iter().zip(&max) {
        for &v in t {
            node_error[v as usize] = node_error[v as usize].max(*e);
        }
    }
    let spacing = mesh
        .node_spacing
        .iter()
        .zip(&node_error)
        .map(|(&h, &e)| {
            let factor = (target / e.max(f64::MIN_POSITIVE)).sqrt();
            (h * factor).clamp(h / 4.0, 2.0 * h)
        })
        .collect();
    BackgroundMesh {
        nodes: mesh.nodes.clone(),
        triangles: mesh.triangles.clone(),
        spacing,
    }
}

/// One round of the loop.
#[derive(Debug, Clone, Copy)]
pub struct Round {
    /// Nodes of the round's mesh.
    pub nodes: usize,
    /// L2 interpolation error of u on it.
    pub l2: f64,
    /// Seconds the mesher took.
    pub seconds: f64,
}

/// The settings of the loop.
pub struct Settings {
    /// Spacing of the first (uniform) mesh.
    pub initial: f64,
    /// Spacing of the square's corners: the coarsest the field gets.
    pub coarsest: f64,
    /// The largest interpolation error per element wanted.
    pub target: f64,
    /// Adaptive rounds after the first mesh.
    pub rounds: usize,
}

/// The default settings of the example and its test.
pub const SETTINGS: Settings = Settings {
    initial: 0.02,
    coarsest: 0.1,
    target: 2e-3,
    rounds: 4,
};

/// Runs the loop: round 0 is the uniform mesh, each further round the mesh
/// with the background mesh of the round before.
pub fn run(settings: &Settings) -> Vec<Round> {
    let options = Options::default();
    let mut geometry = unit_square(settings.initial);
    let started = Instant::now();
    let mut mesh = generate(&geometry, &options).expect("the first mesh");
    let mut rounds = vec![Round {
        nodes: mesh.nodes.len(),
        l2: l2_error(&mesh),
        seconds: started.elapsed().as_secs_f64(),
    }];
    for _ in 0..settings.rounds {
        let background = next_background(&mesh, settings.target);
        geometry = unit_square(settings.coarsest);
        geometry.set_background_mesh(background);
        let started = Instant::now();
        mesh = generate(&geometry, &options).expect("an adapted mesh");
        rounds.push(Round {
            nodes: mesh.nodes.len(),
            l2: l2_error(&mesh),
            seconds: started.elapsed().as_secs_f64(),
        });
    }
    rounds
}

/// A uniform mesh of about `nodes` nodes (its spacing corrected once by the
/// count it gave): (nodes, L2 error).
pub fn uniform_with_nodes(nodes: usize) -> (usize, f64) {
    let mut h = (2.0 / (3f64.sqrt() * nodes as f64)).sqrt();
    let mut mesh = generate(&unit_square(h), &Options::default()).expect("uniform");
    for _ in 0..2 {
        h *= (mesh.nodes.len() as f64 / nodes as f64).sqrt();
        mesh = generate(&unit_square(h), &Options::default()).expect("uniform");
    }
    (mesh.nodes.len(), l2_error(&mesh))
}

#[allow(dead_code)]
fn main() {
    let rounds = run(&SETTINGS);
    println!("round   nodes   L2 error   time (s)");
    for (k, r) in rounds.iter().enumerate() {
        println!("{k:>5} {:>7} {:>10.3e} {:>10.3}", r.nodes, r.l2, r.seconds);
    }
    let last = rounds[rounds.len() - 1];
    let before = rounds[rounds.len() - 2];
    let (nodes, l2) = uniform_with_nodes(last.nodes);
    println!("uniform {nodes:>7} {l2:>10.3e}");
    println!(
        "adapted / uniform L2 error: {:.3}; last round's nodes / the round before: {:.3}",
        last.l2 / l2,
        last.nodes as f64 / before.nodes as f64
    );
}
