//! Around the per-domain stages: the expected node counts (each domain's
//! table is reserved for its own, and the interior budget is shared out by
//! them) and the change back to the user's frame.

use glam::DVec2;

use crate::boundary::Boundary;
use crate::error::MeshError;
use crate::geometry::ValidGeometry;
use crate::predicates::{orient2d, LocalFrame, Orientation};
use crate::triangulation::{Triangulation, NO_VERTEX};
use std::collections::BTreeMap;

/// Area of an equilateral triangle of side 1: sqrt(3) / 4.
const EQUILATERAL_AREA: f64 = 0.433;

/// Nodes per triangle of a large planar mesh, with a margin: Euler's formula
/// gives T = 2N - 2 - B for N nodes, T triangles and B boundary nodes, so
/// N is about T / 2; the extra 0.05 covers the boundary and the spacing
/// grading, so the tables rarely grow past the reservation.
const NODES_PER_TRIANGLE: f64 = 0.55;

/// The interior node budget of every domain: the nodes the budget leaves
/// after the boundary stage, shared out in proportion to each domain's
/// [`expected_interior_nodes`], so that a domain's budget depends only on the
/// whole model and not on which domains a run meshes.
pub(super) fn interior_budgets(
    tri: &Triangulation,
    valid: &ValidGeometry,
    max_vertices: usize,
) -> BTreeMap<i32, usize> {
    let mut expected: BTreeMap<i32, f64> = valid.domains.iter().map(|d| (d.id, 0.0)).collect();
    for t in tri.live_triangles() {
        if let Some(e) = expected.get_mut(&tri.domain(t)) {
            *e += triangle_expected_nodes(tri, t);
        }
    }
    let total: f64 = expected.values().sum();
    let room = max_vertices.saturating_sub(tri.vertex_count()) as f64;
    expected
        .into_iter()
        .map(|(id, e)| {
            let share = if total > 0.0 { room * (e / total) } else { 0.0 };
            (id, share.floor() as usize)
        })
        .collect()
}

/// The interior nodes expected in triangle `t` (see [`expected_interior_nodes`]).
fn triangle_expected_nodes(tri: &Triangulation, t: u32) -> f64 {
    let [a, b, c] = tri.corners(t);
    let v = tri.triangle(t).v;
    let s = (tri.spacing(v[0]) + tri.spacing(v[1]) + tri.spacing(v[2])) / 3.0;
    (0.5 * (b - a).perp_dot(c - a) / (EQUILATERAL_AREA * s * s) * NODES_PER_TRIANGLE).max(0.0)
}

/// The number of interior nodes the direct method is expected to add: each
/// triangle of the recovered table, of area A and mean corner spacing s, is
/// to be filled with triangles of about the equilateral area
/// [`EQUILATERAL_AREA`] s^2, at [`NODES_PER_TRIANGLE`] nodes each. Used only
/// to reserve the tables once, never as a limit.
pub(super) fn expected_interior_nodes(tri: &Triangulation) -> usize {
    let nodes: f64 = tri
        .live_triangles()
        .map(|t| triangle_expected_nodes(tri, t))
        .sum();
    nodes as usize
}

/// Moves every vertex of `tri` into the user's frame (see `generate_valid`)
/// and checks that every triangle is still counter-clockwise there.
pub(super) fn to_user_frame(
    tri: &mut Triangulation,
    local_of_global: &[u32],
    boundary: &Boundary,
    valid: &ValidGeometry,
    frame: &LocalFrame,
) -> Result<(), MeshError> {
    for v in 0..tri.vertex_count() as u32 {
        tri.set_position(v, DVec2::from(frame.to_user(tri.point(v))));
    }
    for (i, &v) in boundary.vertex_of_input.iter().enumerate() {
        let local = local_of_global
            .get(v as usize)
            .copied()
            .unwrap_or(NO_VERTEX);
        if v != NO_VERTEX && local != NO_VERTEX {
            let p = valid.points[i];
            tri.set_position(local, DVec2::new(p.x, p.y));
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
