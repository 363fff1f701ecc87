//! Around the per-domain stages: the expected node count (checked against
//! the budget before any large allocation, shared out as each domain's
//! interior budget, and the size each table is reserved for), the frame the
//! mesh is made in, the change back to the user's frame, and the mesh
//! edges along the boundary's curves (for element order 2).

use glam::DVec2;

use crate::boundary::Boundary;
use crate::error::MeshError;
use crate::geometry::ValidGeometry;
use crate::predicates::{orient2d, LocalFrame, Orientation};
use crate::spacing::SpacingField;
use crate::triangulation::{Triangulation, NO_VERTEX, RECTANGLE_VERTICES};
use std::collections::BTreeMap;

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

/// A lower bound of the nodes of the finished mesh, from the recovered
/// table alone (before the field, which only lowers spacings): its
/// vertices plus the integral of 1/h^2 over its triangles, h linear
/// between their corners, times 2 / sqrt(3).
pub(super) fn expected_nodes_of_table(tri: &Triangulation) -> f64 {
    let interior: f64 = tri
        .live_triangles()
        .filter(|&t| tri.domain(t) != 0)
        .map(|t| {
            let [a, b, c] = tri.corners(t);
            let v = tri.triangle(t).v;
            let area = 0.5 * (b - a).perp_dot(c - a);
            crate::spacing::inverse_square_integral(area, v.map(|v| tri.spacing(v)))
        })
        .sum();
    let present = tri.vertex_count() - RECTANGLE_VERTICES as usize;
    present as f64 + 2.0 / 3f64.sqrt() * interior
}

/// The expected number of nodes of the finished mesh: the recovered
/// table's vertices plus half the field's ideal triangle count over every
/// domain (an ideal mesh has two triangles per node).
pub(super) fn expected_nodes(tri: &Triangulation, field: &SpacingField) -> f64 {
    let present = tri.vertex_count() - RECTANGLE_VERTICES as usize;
    present as f64 + 0.5 * field.ideal_triangles(&[])
}

/// The interior node budget of every domain: the nodes the budget leaves
/// after the boundary stage, shared out in proportion to the nodes each
/// domain is expected to need (the field's ideal count in it), so that a
/// domain's budget depends only on the whole model and not on which
/// domains a run meshes.
pub(super) fn interior_budgets(
    tri: &Triangulation,
    field: &SpacingField,
    valid: &ValidGeometry,
    max_vertices: usize,
) -> BTreeMap<i32, usize> {
    let expected: BTreeMap<i32, f64> = valid
        .domains
        .iter()
        .map(|d| (d.id, field.ideal_triangles(&[d.id])))
        .collect();
    let total: f64 = expected.values().sum();
    let room = max_vertices.saturating_sub(tri.vertex_count()) as f64;
    expected
        .into_iter()
        .map(|(id, e)| {
            let share = if total > 0.0 && total.is_finite() {
                room * (e / total)
            } else {
                0.0
            };
            (id, share.floor() as usize)
        })
        .collect()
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
    local_of_global: &[u32],
    boundary: &Boundary,
    valid: &ValidGeometry,
    frame: &LocalFrame,
    field: &SpacingField,
) -> Result<(), MeshError> {
    for v in 0..tri.vertex_count() as u32 {
        let [x, y] = frame.to_user(tri.point(v));
        tri.set_position(v, DVec2::new(x, y) * frame.user_scale);
    }
    for (i, &v) in boundary.vertex_of_input.iter().enumerate() {
        let local = local_of_global
            .get(v as usize)
            .copied()
            .unwrap_or(NO_VERTEX);
        if v != NO_VERTEX && local != NO_VERTEX {
            let p = valid.points[i];
            tri.set_position(local, DVec2::new(p.x, p.y) * frame.user_scale);
        }
    }
    // A spacing equal to an input's local spacing (an input point whose
    // spacing no limit lowered, a constant field) gets the user's value back
    // exactly (the frame keeps a spacing to SPACING_BITS bits).
    for v in 0..tri.vertex_count() as u32 {
        let user = field.to_user_spacing(tri.spacing(v));
        tri.set_spacing(v, user);
    }
    for t in tri.live_triangles() {
        let [a, b, c] = tri.corners(t);
        let orientation = orient2d(a, b, c);
        if orientation != Orientation::CounterClockwise {
            return Err(turned_by_rounding(
                tri,
                t,
                orientation,
                local_of_global,
                boundary,
                valid,
                frame,
            ));
        }
    }
    Ok(())
}

/// The error for triangle `t`, counter-clockwise in the local frame but
/// not in the user's: the change of frame is exact up to rounding (a scale
/// and a shift), so only rounding turned it, to the user's coordinates and
/// to the input points' exact ones: the geometry has a feature (a well or
/// a corner a fraction of the local grid from an edge, say) finer than the
/// coordinates can hold. A typed [`GeometryError::BelowResolution`], naming
/// the input points at or nearest to the triangle's corners, not an
/// internal error.
///
/// [`GeometryError::BelowResolution`]: crate::geometry::GeometryError::BelowResolution
fn turned_by_rounding(
    tri: &Triangulation,
    t: u32,
    orientation: Orientation,
    local_of_global: &[u32],
    boundary: &Boundary,
    valid: &ValidGeometry,
    frame: &LocalFrame,
) -> MeshError {
    let corners = tri.triangle(t).v;
    let user = |v: u32| tri.point(v) / frame.user_scale;
    let input_at = |v: u32| {
        boundary
            .vertex_of_input
            .iter()
            .position(|&g| g != NO_VERTEX && local_of_global.get(g as usize).copied() == Some(v))
    };
    let nearest_input = |p: DVec2| {
        (0..valid.points.len())
            .filter(|&i| boundary.vertex_of_input[i] != NO_VERTEX)
            .min_by(|&i, &j| {
                let d =
                    |k: usize| p.distance_squared(DVec2::new(valid.points[k].x, valid.points[k].y));
                d(i).total_cmp(&d(j)).then(i.cmp(&j))
            })
    };
    let mut points: Vec<u32> = corners
        .iter()
        .filter_map(|&v| input_at(v).or_else(|| nearest_input(user(v))))
        .map(|i| i as u32)
        .collect();
    points.sort_unstable();
    points.dedup();
    let shown: Vec<String> = corners
        .iter()
        .map(|&v| {
            let p = user(v);
            format!("({:?}, {:?})", p.x, p.y)
        })
        .collect();
    let what = if orientation == Orientation::Collinear {
        "flattens"
    } else {
        "turns over"
    };
    MeshError::Geometry(crate::geometry::GeometryError::BelowResolution {
        points,
        detail: format!(
            "the mesh triangle {} there {what} when its corners are rounded to the \
             user's coordinates",
            shown.join(", ")
        ),
    })
}

/// The mesh edges along the boundary's curves, with their ends' parameters
/// (edges whose nodes no domain meshed uses are left out); a piece the
/// quality guarantee split (`curve_splits`) gives one edge per part.
pub(super) fn curved_edges(
    boundary: &Boundary,
    node_of_vertex: &[u32],
    curve_splits: &crate::domains::CurveSplits,
) -> Vec<crate::fe::order2::CurvedEdge> {
    let node = |v: u32| node_of_vertex.get(v as usize).copied().unwrap_or(NO_VERTEX);
    let mut edges = Vec::new();
    for chain in &boundary.chains {
        let Some((curve, parameters)) = &chain.curve else {
            continue;
        };
        for (w, u) in chain.vertices.windows(2).zip(parameters.windows(2)) {
            let nodes = [node(w[0]), node(w[1])];
            if nodes.contains(&NO_VERTEX) {
                continue;
            }
            // The piece's nodes from w[0] to w[1], with their parameters.
            let mut along = vec![(nodes[0], u[0])];
            if let Some(list) = curve_splits.get(&[w[0].min(w[1]), w[0].max(w[1])]) {
                let inner = list.iter().map(|&(_, parameter, n)| (n, parameter));
                if w[0] < w[1] {
                    along.extend(inner);
                } else {
                    along.extend(inner.rev());
                }
            }
            along.push((nodes[1], u[1]));
            for pair in along.windows(2) {
                edges.push(crate::fe::order2::CurvedEdge {
                    nodes: [pair[0].0, pair[1].0],
                    curve: *curve,
                    parameters: [pair[0].1, pair[1].1],
                });
            }
        }
    }
    edges
}
