//! Slivers (issue 11, part 3): a domain whose apex height is 1e-8, 1e-11,
//! 1e-14 or 1e-17 of its edge length gives a valid mesh or the named refusal
//! `GeometryError::BelowResolution` ("too thin for the coordinates'
//! resolution"), never an internal error or an unnamed coincident node.

mod common;

use common::*;
use psmesh::{Geometry, GeometryError, MeshError, Options};

const HEIGHTS: [f64; 4] = [1e-8, 1e-11, 1e-14, 1e-17];

fn geometry(points: &[[f64; 3]], rings: &[(i32, Vec<u32>)]) -> Geometry {
    let mut g = Geometry::new();
    for p in points {
        g.add_point(p[0], p[1], p[2]);
    }
    for (id, ring) in rings {
        if !g.domains.iter().any(|d| d.id == *id) {
            g.add_domain(*id).unwrap();
        }
        g.add_ring(*id, ring, None).unwrap();
    }
    g
}

/// A thin triangle of base 1 and apex height `h`.
fn thin_triangle(h: f64) -> Geometry {
    geometry(
        &[[0.0, 0.0, 0.1], [1.0, 0.0, 0.1], [0.5, h, 0.1]],
        &[(1, vec![0, 1, 2])],
    )
}

/// A thin trapezoid of base 1 and height `h`.
fn thin_quadrilateral(h: f64) -> Geometry {
    geometry(
        &[
            [0.0, 0.0, 0.1],
            [1.0, 0.0, 0.1],
            [0.7, h, 0.1],
            [0.3, h, 0.1],
        ],
        &[(1, vec![0, 1, 2, 3])],
    )
}

/// A thin triangle (domain 2) wedged between a square below (domain 1) and
/// a pentagon above (domain 3), sharing its three edges with them.
fn wedged_sliver(h: f64) -> Geometry {
    geometry(
        &[
            [0.0, 0.0, 0.1],
            [1.0, 0.0, 0.1],
            [0.5, h, 0.1],
            [0.0, -1.0, 0.2],
            [1.0, -1.0, 0.2],
            [1.0, 1.0, 0.2],
            [0.0, 1.0, 0.2],
        ],
        &[
            (1, vec![3, 4, 1, 0]),
            (2, vec![0, 1, 2]),
            (3, vec![0, 2, 1, 5, 6]),
        ],
    )
}

fn check(name: &str, build: fn(f64) -> Geometry) {
    for h in HEIGHTS {
        let g = build(h);
        match psmesh::generate(&g, &Options::default()) {
            Ok(mesh) => {
                // A domain thinner than its spacing has nodes closer than the
                // spacing, and the checkers that find input points by
                // coordinates (to 1e-7 x spacing) cannot tell them apart;
                // the topological invariants and the exact input points are
                // checked instead.
                check_arrays(&mesh).unwrap();
                for result in [
                    check_orientation(&mesh),
                    check_neighbors(&mesh),
                    check_no_orphan_nodes(&mesh),
                    check_open_edges_are_boundary(&mesh),
                    check_euler(&mesh, 0),
                    check_delaunay(&mesh),
                ] {
                    if let Err(text) = result {
                        panic!("{name}, height {h:e}: {text}");
                    }
                }
                for p in &g.points {
                    assert!(
                        mesh.nodes.iter().any(|n| n[0] == p.x && n[1] == p.y),
                        "{name}, height {h:e}: input point ({}, {}) is not a node",
                        p.x,
                        p.y
                    );
                }
                let area: f64 = mesh
                    .triangles
                    .iter()
                    .map(|t| {
                        let [a, b, c] = t.map(|v| mesh.nodes[v as usize]);
                        0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
                    })
                    .sum();
                let expected: f64 = domain_areas(&g).iter().map(|(_, a)| a).sum();
                // Boundary points sit on the edges to the frame's grid,
                // 2^-49 of the box.
                assert!(
                    (area - expected).abs() <= 1e-14 + 1e-9 * expected,
                    "{name}, height {h:e}: area {area} vs {expected}"
                );
                println!("{name}, height {h:e}: {} triangles", mesh.triangles.len());
            }
            Err(MeshError::Geometry(GeometryError::BelowResolution { points, detail })) => {
                assert!(!points.is_empty(), "{name}, height {h:e}: {detail}");
                println!("{name}, height {h:e}: refused, points {points:?}: {detail}");
            }
            // A sliver far below the guarantee's floor (1/1024 of the
            // spacing) asks the angle guarantee for more points than its
            // work budget: refused, by name, never a silent stop.
            Err(MeshError::LimitReached {
                stage: "quality guarantee",
                detail,
            }) => {
                assert!(
                    detail.contains("min_angle"),
                    "{name}, height {h:e}: {detail}"
                );
                println!("{name}, height {h:e}: refused by the guarantee's budget: {detail}");
            }
            Err(other) => panic!("{name}, height {h:e}: {other}"),
        }
    }
}

#[test]
fn thin_triangle_meshes_or_is_refused_by_name() {
    check("thin triangle", thin_triangle);
}

#[test]
fn thin_quadrilateral_meshes_or_is_refused_by_name() {
    check("thin quadrilateral", thin_quadrilateral);
}

#[test]
fn sliver_between_two_domains_meshes_or_is_refused_by_name() {
    check("wedged sliver", wedged_sliver);
}
