//! Tests of the checkers in `common` on tiny hand-built meshes: each checker
//! must accept a correct mesh and catch the one fault planted in a copy.
//! Included once (from `mesh_properties.rs`) so they do not run in every
//! test binary.

use psmesh::geometry::{Domain, Embedded, InputPoint, Ring};
use psmesh::{BoundaryEdge, Geometry, Mesh, NO_NEIGHBOR};

use crate::common::*;

const NO: u32 = NO_NEIGHBOR;

/// A one-domain geometry (id 1) with one outer ring over all its points.
fn one_ring(points: &[[f64; 3]], ring: &[u32]) -> Geometry {
    Geometry {
        name: "hand-made".into(),
        points: points
            .iter()
            .map(|p| InputPoint {
                x: p[0],
                y: p[1],
                spacing: p[2],
            })
            .collect(),
        domains: vec![Domain {
            id: 1,
            rings: vec![Ring {
                points: ring.to_vec(),
                curved: Vec::new(),
            }],
        }],
        embedded: Embedded::default(),
        ..Geometry::default()
    }
}

/// Boundary edges of domain 1, ring 0: (from, to, input edge).
fn ring_edges(edges: &[(u32, u32, u32)]) -> Vec<BoundaryEdge> {
    edges
        .iter()
        .map(|&(a, b, k)| BoundaryEdge {
            nodes: [a, b],
            domain: 1,
            ring: 0,
            edge: k,
        })
        .collect()
}

/// Neighbour table from the triangle list (fixture builder; checked against a
/// hand-written table in `fixture_builder_matches_hand_written_links`).
pub(crate) fn link_neighbors(triangles: &[[u32; 3]]) -> Vec<[u32; 3]> {
    let mut rows = vec![[NO; 3]; triangles.len()];
    for (t, tri) in triangles.iter().enumerate() {
        for i in 0..3 {
            let (a, b) = (tri[(i + 1) % 3], tri[(i + 2) % 3]);
            for (n, other) in triangles.iter().enumerate() {
                if (0..3).any(|j| other[(j + 1) % 3] == b && other[(j + 2) % 3] == a) {
                    rows[t][i] = n as u32;
                }
            }
        }
    }
    rows
}

fn mesh(
    nodes: &[[f64; 2]],
    spacing: f64,
    triangles: &[[u32; 3]],
    boundary: &[(u32, u32, u32)],
) -> Mesh {
    Mesh {
        nodes: nodes.to_vec(),
        node_spacing: vec![spacing; nodes.len()],
        triangles: triangles.to_vec(),
        triangle_domain: vec![1; triangles.len()],
        neighbors: link_neighbors(triangles),
        boundary_edges: ring_edges(boundary),
        ..Mesh::default()
    }
}

/// Unit square split along 0-2:
///
/// ```text
///  3 ----- 2
///  |  T1 / |
///  |   /   |
///  | / T0  |
///  0 ----- 1
/// ```
fn square() -> (Mesh, Geometry) {
    let m = mesh(
        &[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
        1.0,
        &[[0, 1, 2], [0, 2, 3]],
        &[(0, 1, 0), (1, 2, 1), (2, 3, 2), (3, 0, 3)],
    );
    let g = one_ring(
        &[
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 1.0],
            [1.0, 1.0, 1.0],
            [0.0, 1.0, 1.0],
        ],
        &[0, 1, 2, 3],
    );
    (m, g)
}

/// A flat kite 0 (0,0), 3 (1,-0.5), 1 (2,0), 2 (1,0.5), split along the long
/// diagonal 0-1 when `wrong_diagonal` (node 3 is then inside the circumcircle
/// of triangle 0-1-2, centre (1,-0.75), radius 1.25), else along 2-3.
fn kite(wrong_diagonal: bool, spacing: f64) -> (Mesh, Geometry) {
    let nodes = [[0.0, 0.0], [2.0, 0.0], [1.0, 0.5], [1.0, -0.5]];
    let triangles: &[[u32; 3]] = if wrong_diagonal {
        &[[0, 1, 2], [1, 0, 3]]
    } else {
        &[[0, 3, 2], [3, 1, 2]]
    };
    let m = mesh(
        &nodes,
        spacing,
        triangles,
        &[(0, 3, 0), (3, 1, 1), (1, 2, 2), (2, 0, 3)],
    );
    let g = one_ring(&nodes.map(|p| [p[0], p[1], spacing]), &[0, 3, 1, 2]);
    (m, g)
}

/// The square with edge 0-1 split at node 4 (0.5, 0) (moved `lift` off the edge).
fn split_square(lift: f64) -> (Mesh, Geometry) {
    let m = mesh(
        &[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, lift]],
        0.8,
        &[[0, 4, 3], [4, 1, 2], [4, 2, 3]],
        &[(0, 4, 0), (4, 1, 0), (1, 2, 1), (2, 3, 2), (3, 0, 3)],
    );
    let g = one_ring(
        &[
            [0.0, 0.0, 0.8],
            [1.0, 0.0, 0.8],
            [1.0, 1.0, 0.8],
            [0.0, 1.0, 0.8],
        ],
        &[0, 1, 2, 3],
    );
    (m, g)
}

fn expect_err(result: Result<(), String>, needle: &str) {
    match result {
        Ok(()) => panic!("checker accepted a broken mesh (expected '{needle}')"),
        Err(text) => assert!(text.contains(needle), "expected '{needle}' in:\n{text}"),
    }
}

#[test]
fn fixture_builder_matches_hand_written_links() {
    let (m, _) = square();
    assert_eq!(m.neighbors, vec![[NO, 1, NO], [NO, NO, 0]]);
    let (m, _) = split_square(0.0);
    assert_eq!(m.neighbors, vec![[2, NO, NO], [NO, 2, NO], [NO, 0, 1]]);
}

#[test]
fn correct_meshes_pass_every_check() {
    for (m, g) in [square(), kite(false, 1.0), split_square(0.0)] {
        verify_mesh(&m, &g).unwrap_or_else(|e| panic!("{e}"));
    }
    let (m, g) = square();
    assert_eq!(count_holes(&g), 0);
    check_euler(&m, 0).unwrap();
}

#[test]
fn catches_flipped_triangle() {
    let (mut m, g) = square();
    m.triangles[0] = [0, 2, 1];
    m.neighbors = vec![[NO, NO, 1], [NO, NO, 0]]; // keep the links honest
    expect_err(check_orientation(&m), "triangle 0 [0, 2, 1] is clockwise");
    assert!(verify_mesh(&m, &g).is_err());
}

#[test]
fn catches_collinear_triangle() {
    let (mut m, _) = square();
    // 0, 1, 2 all on y = x; 0, 2, 3 stays counter-clockwise.
    m.nodes[1] = [0.25, 0.25];
    m.nodes[2] = [0.5, 0.5];
    expect_err(check_orientation(&m), "is collinear");
}

#[test]
fn catches_asymmetric_neighbour() {
    let (mut m, g) = square();
    m.neighbors[1][2] = NO;
    expect_err(check_neighbors(&m), "NO_NEIGHBOR but triangle 0 shares it");
    let (mut m, _) = square();
    m.neighbors[0][0] = 1; // T1 does not run 2->1
    expect_err(check_neighbors(&m), "does not run 2->1");
    // The unlinked edge also shows up as a stray open edge.
    let (mut m, _) = square();
    m.neighbors[1][2] = NO;
    expect_err(
        check_open_edges_are_boundary(&m),
        "not a listed outer/hole edge",
    );
    assert!(verify_mesh(&m, &g).is_err());
}

#[test]
fn catches_overlapping_triangles() {
    let (mut m, _) = square();
    m.triangles.push([0, 1, 3]);
    m.triangle_domain.push(1);
    m.neighbors.push([NO; 3]);
    expect_err(check_neighbors(&m), "belongs to two triangles");
}

#[test]
fn catches_missing_boundary_edge() {
    let (mut m, g) = square();
    m.boundary_edges.retain(|e| e.edge != 2);
    expect_err(check_open_edges_are_boundary(&m), "edge 2->3");
    expect_err(check_input_edges_present(&m, &g), "(1, 0, 2)");
    assert!(verify_mesh(&m, &g).is_err());
}

#[test]
fn catches_boundary_edge_in_the_wrong_direction() {
    let (mut m, _) = square();
    m.boundary_edges[0].nodes = [1, 0];
    expect_err(
        check_open_edges_are_boundary(&m),
        "only the other way round",
    );
}

#[test]
fn catches_input_edge_not_on_its_segment() {
    let (m, g) = split_square(0.01);
    expect_err(check_input_edges_present(&m, &g), "off the segment");
    // And a broken chain: one piece of the split edge missing.
    let (mut m, g) = split_square(0.0);
    m.boundary_edges.remove(1);
    expect_err(check_input_edges_present(&m, &g), "chain stops at node 4");
}

#[test]
fn catches_non_delaunay_edge() {
    let (m, g) = kite(true, 1.0);
    check_orientation(&m).unwrap();
    check_neighbors(&m).unwrap();
    expect_err(check_delaunay(&m), "edge 0-1: node 3");
    assert!(verify_mesh(&m, &g).is_err());
    // The same edge as a constrained (listed) edge is allowed.
    let (mut m, _) = kite(true, 1.0);
    m.boundary_edges.push(BoundaryEdge {
        nodes: [0, 1],
        domain: 0,
        ring: 0,
        edge: 0,
    });
    check_delaunay(&m).unwrap();
}

#[test]
fn catches_wrong_area() {
    let (m, mut g) = square();
    g.points[2].y = 1.5; // the input says 1.25, the mesh covers 1
    expect_err(check_area(&m, &g), "total");
}

#[test]
fn catches_wrong_euler_characteristic() {
    let (m, _) = square();
    expect_err(check_euler(&m, 1), "want 0");
}

#[test]
fn catches_close_nodes_along_an_edge_and_off_the_edges() {
    let (m, _) = square();
    let m = Mesh {
        node_spacing: vec![5.0; 4],
        ..m
    };
    expect_err(check_min_node_distance(&m), "edge 0-1");
    // Kite nodes 2 and 3 are 1 apart and not joined by an edge: only the
    // grid search can find them (edges are >= 1.118 long, 0.25 x 4.4 = 1.1).
    let (m, _) = kite(true, 4.4);
    expect_err(
        check_min_node_distance(&m),
        "nodes 2 [1.0, 0.5] and 3 [1.0, -0.5]",
    );
    let text = check_min_node_distance(&m).unwrap_err();
    assert!(text.contains("1 violation"), "{text}");
}

#[test]
fn grid_search_handles_graded_spacing() {
    // A row of nodes with spacing growing 1.5x per node; gaps equal to the
    // left node's spacing, so the pair rule holds everywhere, except one pair
    // squeezed to 0.2 x the smaller spacing.
    let mut nodes = Vec::new();
    let mut spacing = Vec::new();
    let (mut x, mut s) = (0.0, 0.01);
    for _ in 0..20 {
        nodes.push([x, 0.0]);
        spacing.push(s);
        x += s;
        s *= 1.5;
    }
    let m = Mesh {
        nodes: nodes.clone(),
        node_spacing: spacing.clone(),
        ..Mesh::default()
    };
    // No triangles: only check_arrays complains, so call the search on a copy
    // with one triangle far away that uses fresh nodes.
    let far = |mut m: Mesh| {
        let n = m.nodes.len() as u32;
        m.nodes
            .extend([[1e3, 1e3], [1e3 + 1.0, 1e3], [1e3, 1e3 + 1.0]]);
        m.node_spacing.extend([1.0; 3]);
        m.triangles.push([n, n + 1, n + 2]);
        m.triangle_domain.push(1);
        m.neighbors.push([NO; 3]);
        m
    };
    check_min_node_distance(&far(m.clone())).unwrap();
    let mut squeezed = m;
    squeezed.nodes[11][0] = squeezed.nodes[10][0] + 0.2 * squeezed.node_spacing[10];
    expect_err(check_min_node_distance(&far(squeezed)), "nodes 10");
}

/// A structured mesh of the rectangle [0, nx h] x [0, ny h]: every cell split
/// along its rising diagonal, the cells [i0, i1) x [j0, j1) left out as a
/// hole, with the boundary edges of the outer ring (0..4) and of the hole
/// ring (clockwise, points 4..8) as the mesher would list them. Big enough
/// to exercise chains of many edges and the grid search.
fn grid(nx: u32, ny: u32, h: f64, hole: Option<[u32; 4]>) -> (Mesh, Geometry) {
    let id = |i: u32, j: u32| j * (nx + 1) + i;
    let in_hole = |i: u32, j: u32| {
        hole.is_some_and(|[i0, i1, j0, j1]| (i0..i1).contains(&i) && (j0..j1).contains(&j))
    };
    let mut triangles = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            if !in_hole(i, j) {
                triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
    }
    // Keep only the nodes some triangle uses, in index order.
    let mut new_index = vec![NO; ((nx + 1) * (ny + 1)) as usize];
    for tri in &triangles {
        for &v in tri {
            new_index[v as usize] = 0;
        }
    }
    let mut nodes = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            if new_index[id(i, j) as usize] == 0 {
                new_index[id(i, j) as usize] = nodes.len() as u32;
                nodes.push([i as f64 * h, j as f64 * h]);
            }
        }
    }
    for tri in &mut triangles {
        *tri = tri.map(|v| new_index[v as usize]);
    }
    // Boundary: walk each side of a ring from corner to corner.
    let mut edges = Vec::new();
    let mut side = |ring: u32, edge: u32, from: (u32, u32), to: (u32, u32)| {
        let steps = from.0.abs_diff(to.0).max(from.1.abs_diff(to.1));
        let at = |s: u32| {
            let f = |a: u32, b: u32| if b >= a { a + s } else { a - s };
            let i = if from.0 == to.0 {
                from.0
            } else {
                f(from.0, to.0)
            };
            let j = if from.1 == to.1 {
                from.1
            } else {
                f(from.1, to.1)
            };
            new_index[id(i, j) as usize]
        };
        for s in 0..steps {
            edges.push(BoundaryEdge {
                nodes: [at(s), at(s + 1)],
                domain: 1,
                ring,
                edge,
            });
        }
    };
    let outer = [(0, 0), (nx, 0), (nx, ny), (0, ny)];
    for k in 0..4 {
        side(0, k as u32, outer[k], outer[(k + 1) % 4]);
    }
    let mut points: Vec<[f64; 3]> = outer
        .iter()
        .map(|&(i, j)| [i as f64 * h, j as f64 * h, h])
        .collect();
    let mut rings = vec![Ring {
        points: vec![0, 1, 2, 3],
        curved: Vec::new(),
    }];
    if let Some([i0, i1, j0, j1]) = hole {
        let inner = [(i0, j0), (i0, j1), (i1, j1), (i1, j0)]; // clockwise
        for k in 0..4 {
            side(1, k as u32, inner[k], inner[(k + 1) % 4]);
        }
        points.extend(inner.iter().map(|&(i, j)| [i as f64 * h, j as f64 * h, h]));
        rings.push(Ring {
            points: vec![4, 5, 6, 7],
            curved: Vec::new(),
        });
    }
    let mut g = one_ring(&points, &[0, 1, 2, 3]);
    g.domains[0].rings = rings;
    let m = Mesh {
        node_spacing: vec![h; nodes.len()],
        nodes,
        triangle_domain: vec![1; triangles.len()],
        neighbors: link_neighbors(&triangles),
        triangles,
        boundary_edges: edges,
        ..Mesh::default()
    };
    (m, g)
}

#[test]
fn structured_square_and_square_with_hole_pass() {
    let (m, g) = grid(20, 20, 0.05, None);
    verify_mesh(&m, &g).unwrap_or_else(|e| panic!("{e}"));
    let (m, g) = grid(10, 10, 0.2, Some([3, 7, 4, 7]));
    assert_eq!(count_holes(&g), 1);
    verify_mesh(&m, &g).unwrap_or_else(|e| panic!("{e}"));
    // The same mesh claimed to have no hole fails Euler and area.
    let mut no_hole = g.clone();
    no_hole.domains[0].rings.truncate(1);
    let text = verify_mesh(&m, &no_hole).unwrap_err();
    assert!(text.contains("Euler"), "{text}");
    assert!(text.contains("area"), "{text}");
}

#[test]
fn structured_mesh_far_from_origin_passes() {
    let (mut m, mut g) = grid(12, 8, 0.5, Some([2, 5, 3, 6]));
    for p in &mut m.nodes {
        p[0] += 5e5;
        p[1] += 4.2e6;
    }
    for p in &mut g.points {
        p.x += 5e5;
        p.y += 4.2e6;
    }
    verify_mesh(&m, &g).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn structured_mesh_quality_figures() {
    use psmesh::quality::mesh_quality;
    let (nx, ny) = (20u32, 20u32);
    let (m, _) = grid(nx, ny, 0.05, None);
    let q = mesh_quality(&m);
    let edges = nx * (ny + 1) + ny * (nx + 1) + nx * ny;
    assert_eq!(q.edges, edges as usize);
    // Legs have l/s = 1, the nx ny diagonals l/s = sqrt 2.
    let tau = (-f64::from(nx * ny) * 0.5 * 2f64.ln() / edges as f64).exp();
    assert!(
        (q.spacing_efficiency - tau).abs() < 1e-12,
        "{} vs {tau}",
        q.spacing_efficiency
    );
    assert!((q.min_angle_deg - 45.0).abs() < 1e-9);
    assert!((q.total_area - 1.0).abs() < 1e-12);
}

#[test]
fn curved_edges_only_need_a_path_and_embedded_points_must_be_nodes() {
    // Node 4 lifted off edge 0: wrong for a straight edge, fine for a curved one.
    let (m, mut g) = split_square(0.01);
    g.domains[0].rings[0].curved = vec![true, false, false, false];
    check_input_edges_present(&m, &g).unwrap();
    // An embedded point at node 4 is found; one elsewhere is not.
    let (m, mut g) = split_square(0.0);
    g.points.push(InputPoint {
        x: 0.5,
        y: 0.0,
        spacing: 0.8,
    });
    g.embedded.points.push(4);
    check_embedded_points_are_nodes(&m, &g).unwrap();
    g.points[4].y = 0.25;
    expect_err(check_embedded_points_are_nodes(&m, &g), "embedded point 4");
}
