//! From the triangle table to the user's [`Mesh`]: the expected node count
//! (checked against the budget before any large allocation, and the size
//! the tables are reserved for), the change back to the user's frame, and
//! the flat output arrays.

use glam::DVec2;

use crate::boundary::Boundary;
use crate::error::MeshError;
use crate::geometry::{EdgeKind, ValidGeometry};
use crate::mesh::{BoundaryEdge, Mesh};
use crate::predicates::{orient2d, LocalFrame, Orientation};
use crate::triangulation::{TableParts, Triangulation, NO_VERTEX, RECTANGLE_VERTICES};

/// Nodes per unit of the integral of 1/h^2 over a domain: an equilateral
/// mesh of edge h has 2 / (sqrt(3) h^2) nodes per unit area (each node
/// carries two triangles of area sqrt(3) h^2 / 4). psmesh's direct method
/// with the default alpha comes within a few per cent of it (on the unit
/// square with spacing 0.01: 11,5xx nodes predicted, see the tests).
pub const NODES_PER_INVERSE_SQUARE_SPACING: f64 = 1.154_700_538_379_251_5;

/// The integral of 1/h^2 over a triangle of area `area` on which h is linear
/// between the corner values `h`: by the Hermite-Genocchi formula it is
/// 2 `area` times the second divided difference of -ln at the corner
/// values (finite and only logarithmic when a corner value goes to 0, as
/// for a spacing graded to a point). Infinite when a spacing is not positive.
pub fn inverse_square_integral(area: f64, h: [f64; 3]) -> f64 {
    let mut h = h;
    if !h.iter().all(|&x| x > 0.0) {
        return f64::INFINITY;
    }
    h.sort_by(f64::total_cmp);
    let [a, b, c] = h;
    // First divided difference of -ln: -ln(y / x) / (y - x), computed with
    // ln_1p so that close values do not cancel.
    let first = |x: f64, y: f64| {
        let d = y - x;
        if d <= 0.0 {
            -1.0 / x
        } else {
            -(d / x).ln_1p() / d
        }
    };
    let second = if c - a <= 1e-6 * a {
        // Nearly constant: -ln'' = 1 / h^2, halved by the divided difference.
        0.5 / (a * c)
    } else {
        (first(b, c) - first(a, b)) / (c - a)
    };
    (2.0 * area.abs() * second).max(0.0)
}

/// The expected number of nodes on the boundary, before any point is placed:
/// for every edge of the global edge graph the integral of 1/h along its
/// chord, h linear between its ends' spacings (local units, `spacing_factor`
/// applied). Eq. (5) halves an edge until its pieces are between h and 2h
/// long, so this is an upper estimate of the boundary points; curved edges
/// count their chord.
pub(super) fn expected_boundary_nodes(
    valid: &ValidGeometry,
    frame: &LocalFrame,
    spacing_factor: f64,
) -> f64 {
    let local = |i: u32| {
        let p = valid.points[i as usize];
        (
            frame.to_local(p.x, p.y),
            frame.length_to_local(p.spacing * spacing_factor),
        )
    };
    let along: f64 = valid
        .edges
        .iter()
        .map(|edge| {
            let ((a, ha), (b, hb)) = (local(edge.a), local(edge.b));
            let length = a.distance(b);
            if !(ha > 0.0 && hb > 0.0) {
                return f64::INFINITY;
            }
            let (lo, hi) = (ha.min(hb), ha.max(hb));
            if hi - lo <= 1e-9 * lo {
                length / lo
            } else {
                length * (hi / lo).ln() / (hi - lo)
            }
        })
        .sum();
    along + valid.points.len() as f64
}

/// The expected number of nodes of the finished mesh, from the recovered
/// table: its vertices, plus for every triangle of a domain the integral of
/// 1/h^2 over it (h linear between its corners' spacings, which is how eq.
/// (11) spreads the spacing inside) times
/// [`NODES_PER_INVERSE_SQUARE_SPACING`].
pub(super) fn expected_nodes(tri: &Triangulation) -> f64 {
    let interior: f64 = tri
        .live_triangles()
        .filter(|&t| tri.domain(t) != 0)
        .map(|t| {
            let [a, b, c] = tri.corners(t);
            let v = tri.triangle(t).v;
            let area = 0.5 * (b - a).perp_dot(c - a);
            inverse_square_integral(area, v.map(|v| tri.spacing(v)))
        })
        .sum();
    let present = tri.vertex_count() - RECTANGLE_VERTICES as usize;
    present as f64 + NODES_PER_INVERSE_SQUARE_SPACING * interior
}

/// Refuses the run at once, with the prediction in the message, when
/// `predicted` nodes exceed the budget `max_nodes`.
pub(super) fn check_node_budget(
    predicted: f64,
    max_nodes: usize,
    stage: &'static str,
) -> Result<(), MeshError> {
    if predicted.is_nan() || predicted > max_nodes as f64 {
        return Err(MeshError::LimitReached {
            stage,
            detail: format!(
                "the spacing asks for about {predicted:.3e} nodes (predicted from the integral of 1/h^2 over the domains and of 1/h along the boundary), more than max_nodes = {max_nodes}; raise max_nodes or the spacing"
            ),
        });
    }
    Ok(())
}

/// The frame the mesh is made in: a function of the validated bounding box
/// alone, so every stage and the output agree on it.
pub(super) fn frame_of(valid: &ValidGeometry) -> LocalFrame {
    LocalFrame::centred(valid.min, valid.max)
}

/// Moves every vertex of `tri` into the user's frame (see `generate_valid`)
/// times the frame's power-of-two `user_scale` (untranslated: exact, and
/// free of overflow and underflow in the predicates at any scale of the
/// input), scales every spacing back to user units, and checks that every
/// triangle is still counter-clockwise there. [`build_output`] divides by
/// `user_scale`, exactly, so the flips made in between are the user frame's.
pub(super) fn to_user_frame(
    tri: &mut Triangulation,
    boundary: &Boundary,
    valid: &ValidGeometry,
    frame: &LocalFrame,
) -> Result<(), MeshError> {
    for v in 0..tri.vertex_count() as u32 {
        let [x, y] = frame.to_user(tri.point(v));
        tri.set_position(v, DVec2::new(x, y) * frame.user_scale);
    }
    for (i, &v) in boundary.vertex_of_input.iter().enumerate() {
        if v != NO_VERTEX {
            let p = valid.points[i];
            tri.set_position(v, DVec2::new(p.x, p.y) * frame.user_scale);
        }
    }
    tri.scale_spacing(frame.length);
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
/// table; `tri` is already in the user's frame times the frame's
/// `user_scale` (see [`to_user_frame`]). Input points get their exact input
/// coordinates.
pub(super) fn build_output(
    tri: Triangulation,
    boundary: &Boundary,
    valid: &ValidGeometry,
) -> Result<Mesh, MeshError> {
    // The table is consumed array by array, so the output and the table are
    // never both whole in memory.
    let frame = frame_of(valid);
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
            mesh.nodes.push((points[v] / frame.user_scale).to_array());
            mesh.node_spacing.push(spacing[v]);
        }
    }
    for (i, &v) in boundary.vertex_of_input.iter().enumerate() {
        if v != NO_VERTEX && node_of_vertex[v as usize] != NO_VERTEX {
            let p = valid.points[i];
            mesh.nodes[node_of_vertex[v as usize] as usize] = [p.x, p.y];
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
