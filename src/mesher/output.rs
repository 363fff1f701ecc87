//! From the triangle table to the user's [`Mesh`]: the expected node count
//! the tables are reserved for, the change back to the user's frame, and the
//! flat output arrays.

use glam::DVec2;

use crate::boundary::Boundary;
use crate::error::MeshError;
use crate::geometry::{EdgeKind, ValidGeometry};
use crate::mesh::{BoundaryEdge, Mesh};
use crate::predicates::{orient2d, LocalFrame, Orientation};
use crate::triangulation::{TableParts, Triangulation, NO_VERTEX};

/// Area of an equilateral triangle of side 1: sqrt(3) / 4.
const EQUILATERAL_AREA: f64 = 0.433;

/// Nodes per triangle of a large planar mesh, with a margin: Euler's formula
/// gives T = 2N - 2 - B for N nodes, T triangles and B boundary nodes, so
/// N is about T / 2; the extra 0.05 covers the boundary and the spacing
/// grading, so the tables rarely grow past the reservation.
const NODES_PER_TRIANGLE: f64 = 0.55;

/// The number of interior nodes the direct method is expected to add: each
/// triangle of the recovered table, of area A and mean corner spacing s, is
/// to be filled with triangles of about the equilateral area
/// [`EQUILATERAL_AREA`] s^2, at [`NODES_PER_TRIANGLE`] nodes each. Used only
/// to reserve the tables once, never as a limit.
pub(super) fn expected_interior_nodes(tri: &Triangulation) -> usize {
    let nodes: f64 = tri
        .live_triangles()
        .map(|t| {
            let [a, b, c] = tri.corners(t);
            let v = tri.triangle(t).v;
            let s = (tri.spacing(v[0]) + tri.spacing(v[1]) + tri.spacing(v[2])) / 3.0;
            0.5 * (b - a).perp_dot(c - a) / (EQUILATERAL_AREA * s * s) * NODES_PER_TRIANGLE
        })
        .sum();
    nodes.max(0.0) as usize
}

/// Moves every vertex of `tri` into the user's frame (see `generate_valid`)
/// and checks that every triangle is still counter-clockwise there.
pub(super) fn to_user_frame(
    tri: &mut Triangulation,
    boundary: &Boundary,
    valid: &ValidGeometry,
    frame: &LocalFrame,
) -> Result<(), MeshError> {
    for v in 0..tri.vertex_count() as u32 {
        tri.set_position(v, DVec2::from(frame.to_user(tri.point(v))));
    }
    for (i, &v) in boundary.vertex_of_input.iter().enumerate() {
        if v != NO_VERTEX {
            let p = valid.points[i];
            tri.set_position(v, DVec2::new(p.x, p.y));
        }
    }
    for t in tri.live_triangles() {
        let [a, b, c] = tri.corners(t);
        if orient2d(a, b, c) != Orientation::CounterClockwise {
            return Err(MeshError::Internal {
                stage: "output",
                detail: format!(
                    "triangle {t} is not counter-clockwise after translation to the user frame"
                ),
            });
        }
    }
    Ok(())
}

/// Builds the flat output arrays: nodes renumbered densely in vertex order
/// (rectangle corners and removed vertices left out), triangles as in the
/// table; `tri` is already in the user's frame.
pub(super) fn build_output(
    tri: Triangulation,
    boundary: &Boundary,
    valid: &ValidGeometry,
) -> Result<Mesh, MeshError> {
    // The table is consumed array by array, so the output and the table are
    // never both whole in memory.
    let TableParts {
        points,
        spacing,
        triangles,
        domain,
    } = tri.into_parts();
    let mut node_of_vertex = vec![NO_VERTEX; points.len()];
    for t in &triangles {
        for &v in &t.v {
            node_of_vertex[v as usize] = 0;
        }
    }
    let used = node_of_vertex.iter().filter(|&&n| n == 0).count();
    let mut mesh = Mesh {
        nodes: Vec::with_capacity(used),
        node_spacing: Vec::with_capacity(used),
        ..Mesh::default()
    };
    for (v, slot) in node_of_vertex.iter_mut().enumerate() {
        if *slot == 0 {
            *slot = mesh.nodes.len() as u32;
            mesh.nodes.push(points[v].to_array());
            mesh.node_spacing.push(spacing[v]);
        }
    }
    drop(points);
    drop(spacing);
    if let Some(t) = (0..triangles.len()).find(|&t| !triangles[t].is_alive() || domain[t] == 0) {
        return Err(MeshError::Internal {
            stage: "output",
            detail: format!("triangle slot {t} is dead or has no domain"),
        });
    }
    mesh.triangles = triangles
        .iter()
        .map(|tr| tr.v.map(|v| node_of_vertex[v as usize]))
        .collect();
    mesh.neighbors = triangles.iter().map(|tr| tr.n).collect();
    drop(triangles);
    mesh.triangle_domain = domain;
    mesh.triangle_domain.shrink_to_fit();
    let node = |v: u32| node_of_vertex[v as usize];
    let mut embedded = Vec::new();
    for chain in &boundary.chains {
        let edge = &valid.edges[chain.edge as usize];
        for u in &edge.uses {
            let mut push = |a: u32, b: u32| {
                mesh.boundary_edges.push(BoundaryEdge {
                    nodes: [node(a), node(b)],
                    domain: u.domain,
                    ring: u.ring,
                    edge: u.edge,
                })
            };
            if u.forward {
                chain.vertices.windows(2).for_each(|w| push(w[0], w[1]));
            } else {
                chain
                    .vertices
                    .windows(2)
                    .rev()
                    .for_each(|w| push(w[1], w[0]));
            }
        }
        if let EdgeKind::Embedded { line, segment } = edge.kind {
            for w in chain.vertices.windows(2) {
                embedded.push(BoundaryEdge {
                    nodes: [node(w[0]), node(w[1])],
                    domain: 0,
                    ring: line,
                    edge: segment,
                });
            }
        }
    }
    mesh.boundary_edges.extend(embedded);
    Ok(mesh)
}
