//! Any scale (issue 11, part 1): a geometry and the same geometry scaled by
//! 10^k, |k| <= 250, give the same connectivity (triangles, neighbours,
//! domains, boundary edges) and the same quality; input points keep their
//! exact input coordinates; spacings come back in the user's units.

mod common;

use common::*;
use psmesh::quality::mesh_quality;
use psmesh::{Geometry, Mesh};

const EXPONENTS: [i32; 9] = [-250, -150, -80, -20, 0, 20, 80, 150, 250];

/// `geometry` with every coordinate and spacing multiplied by 10^k (10^k
/// itself the double nearest to it, so the scaled input is rounded as a user
/// typing `1.5e80` would get it).
fn scaled(geometry: &Geometry, k: i32) -> Geometry {
    let factor: f64 = format!("1e{k}").parse().unwrap();
    let mut g = geometry.clone();
    for p in &mut g.points {
        p.x *= factor;
        p.y *= factor;
        p.spacing *= factor;
    }
    g.name = format!("{} x 1e{k}", geometry.name);
    g
}

/// The mesh with nodes and spacings divided by 10^k, for the quality measures
/// (which take products of coordinates).
fn unscaled(mesh: &Mesh, k: i32) -> Mesh {
    let factor: f64 = format!("1e{k}").parse().unwrap();
    let mut m = mesh.clone();
    for p in &mut m.nodes {
        *p = [p[0] / factor, p[1] / factor];
    }
    for s in &mut m.node_spacing {
        *s /= factor;
    }
    m
}

fn check_case(file: &str) {
    let base = shared_case(file);
    let reference = mesh_default(&base);
    let reference_quality = mesh_quality(&reference);
    for k in EXPONENTS {
        let g = scaled(&base, k);
        let mesh = psmesh::generate(&g, &psmesh::Options::default())
            .unwrap_or_else(|e| panic!("{}: {e}", g.name));
        if let Some(why) = connectivity_difference(&reference, &mesh) {
            panic!("{}: connectivity differs from k = 0: {why}", g.name);
        }
        // Input points keep their exact (scaled) input coordinates.
        for p in &g.points {
            assert!(
                mesh.nodes.iter().any(|n| n[0] == p.x && n[1] == p.y),
                "{}: input point ({}, {}) is not a node",
                g.name,
                p.x,
                p.y
            );
        }
        // Spacings in the user's units, node positions the scaled ones.
        let factor: f64 = format!("1e{k}").parse().unwrap();
        for (n, (s, r)) in mesh
            .node_spacing
            .iter()
            .zip(&reference.node_spacing)
            .enumerate()
        {
            let relative = (s / factor - r).abs() / r;
            assert!(relative < 1e-12, "{}: node {n}: spacing {s} vs {r}", g.name);
        }
        let back = unscaled(&mesh, k);
        for (n, (p, q)) in back.nodes.iter().zip(&reference.nodes).enumerate() {
            let off = (p[0] - q[0]).abs().max((p[1] - q[1]).abs());
            assert!(
                off <= 1e-9 * reference.node_spacing[n],
                "{}: node {n} at {p:?} (unscaled) vs {q:?}",
                g.name
            );
        }
        let quality = mesh_quality(&back);
        for (name, a, b) in [
            (
                "min angle",
                quality.min_angle_deg,
                reference_quality.min_angle_deg,
            ),
            (
                "mean radius ratio",
                quality.mean_radius_ratio,
                reference_quality.mean_radius_ratio,
            ),
            (
                "spacing efficiency",
                quality.spacing_efficiency,
                reference_quality.spacing_efficiency,
            ),
        ] {
            assert!(
                (a - b).abs() <= 1e-9 * b.abs(),
                "{}: {name} {a} vs {b}",
                g.name
            );
        }
        // The quality report of the scaled mesh itself, in its own units.
        let own = mesh_quality(&mesh);
        for (name, a, b) in [
            (
                "min angle",
                own.min_angle_deg,
                reference_quality.min_angle_deg,
            ),
            (
                "mean radius ratio",
                own.mean_radius_ratio,
                reference_quality.mean_radius_ratio,
            ),
            (
                "spacing efficiency",
                own.spacing_efficiency,
                reference_quality.spacing_efficiency,
            ),
        ] {
            assert!(
                (a - b).abs() <= 1e-9 * b.abs(),
                "{} (own units): {name} {a} vs {b}",
                g.name
            );
        }
        assert_eq!(own.degenerate_triangles, 0, "{}", g.name);
        if let Err(text) = verify_mesh(&back, &base) {
            panic!("{}: {text}", g.name);
        }
    }
}

#[test]
fn square_at_any_scale() {
    check_case("square.json");
}

#[test]
fn concave_slots_at_any_scale() {
    check_case("concave_slots.json");
}

#[test]
fn nested_three_at_any_scale() {
    check_case("nested_three.json");
}
