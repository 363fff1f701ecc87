//! Boundary points by point spacing (III.C, eq. (5) and eq. (6)), on
//! straight edges and on curved segments.
//!
//! Every edge of the global edge graph is discretised exactly once, so an
//! edge shared by two rings yields the same nodes for both. Each edge becomes
//! a [`Chain`] of vertices from its end `a` to its end `b`. A curved edge is
//! a piece of its segment's interpolating B-spline ([`bspline`], eq. (2),
//! eq. (3) and eq. (4)); its boundary points are placed by recursive midpoint
//! insertion in parameter space, and the chain keeps each vertex's
//! parameter so that pseudo-points (III.E) go on the curve too.
//!
//! The stage first plans every chain, then (when there are curves) checks
//! that the discretised boundary still obeys the rules of the format, and
//! only then inserts the points into the triangle table, edge by edge.

pub mod bspline;
mod curves;
mod equidistribute;

use std::cell::Cell;

use crate::error::MeshError;
use crate::geometry::{EdgeKind, ValidGeometry};
use crate::predicates::LocalFrame;
use crate::spacing::{FieldAtTable, NodesAlong, SpacingField};
use crate::triangulation::{
    Triangulation, VertexKind, CONSTRAINED, NO_VERTEX, RECTANGLE_VERTICES, TRANSPARENT,
};
use bspline::BSpline;
pub(crate) use curves::curve_reaches;
use curves::{build_curves, check_discretised, curvature_cap, edge_parameters, CurvePoint};
use glam::DVec2;

/// Stage name in errors.
const STAGE: &str = "boundary points";

/// How boundary points are placed along each edge (III.C).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum BoundaryMethod {
    /// The paper's recursive midpoint insertion, eq. (5) and eq. (6): pieces
    /// of L / 2^k, between 1 and 2 times the spacing.
    Halving,
    /// Equidistribution in the spacing metric: the whole number of pieces
    /// nearest to the integral of 1 / h along the edge, at equal steps of
    /// that integral, so pieces match the spacing (the default).
    #[default]
    Equidistributed,
}

/// What the boundary stage needs of the options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundarySettings {
    /// How points are placed along each edge.
    pub method: BoundaryMethod,
    /// Multiplies every input spacing (user units; the frame then takes
    /// them to local units).
    pub spacing_factor: f64,
    /// Degree of the interpolating B-splines (3: cubic).
    pub spline_degree: usize,
    /// Curvature option: the spacing on a curve is capped at 2 pi R / N for
    /// this N (0: off).
    pub min_points_per_turn: f64,
    /// Vertex budget of the table, rectangle corners included.
    pub max_vertices: usize,
}

/// A piece of a curved boundary edge between two boundary nodes: the curve
/// (index into [`Boundary::curves`]) and the parameters of the piece's
/// lower-id end and higher-id end on it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvePiece {
    /// Index of the curve in [`Boundary::curves`].
    pub curve: u32,
    /// Parameters at the ends, lower boundary-stage id first.
    pub parameters: [f64; 2],
}

/// Constrained segments by their ends' boundary-stage ids (lower first),
/// with the curve of a curved one: a domain's own segments, which the
/// quality guarantee may split (`domains::own_segments`).
pub type OwnSegments = std::collections::HashMap<(u32, u32), Option<CurvePiece>>;

/// A vertex a domain put on one of its own segments (the quality
/// guarantee's segment splits, `DomainTable::segment_nodes`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentNode {
    /// The vertex, in the domain's table.
    pub vertex: u32,
    /// The segment's ends, boundary-stage ids, lower first.
    pub ends: [u32; 2],
    /// Where the vertex lies along the segment, 0 at `ends[0]`, 1 at
    /// `ends[1]`.
    pub at: f64,
    /// Its parameter on the segment's curve (NaN on a straight segment).
    pub parameter: f64,
}

/// The vertices of one edge of the global edge graph, from `a` to `b`.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// Index of the edge in [`ValidGeometry::edges`].
    pub edge: u32,
    /// Vertex ids from the edge's end `a` to its end `b`.
    pub vertices: Vec<u32>,
    /// Flags every segment of the chain carries in the triangle table.
    pub flags: u8,
    /// For a curved edge: its curve (index into [`Boundary::curves`]) and
    /// the parameter of every vertex, in step with `vertices`.
    pub curve: Option<(u32, Vec<f64>)>,
}

/// Result of the boundary stage.
#[derive(Debug, Clone)]
pub struct Boundary {
    /// Vertex id of every input point (NO_VERTEX for points no ring or feature uses).
    pub vertex_of_input: Vec<u32>,
    /// One chain per graph edge, same order as [`ValidGeometry::edges`].
    pub chains: Vec<Chain>,
    /// The interpolating B-spline of every curved segment (local frame),
    /// same order as the segmentation's curved segments.
    pub curves: Vec<BSpline>,
    /// Points added on edges by eq. (5) and eq. (6).
    pub boundary_points: usize,
}

/// Checks the boundary again as boundary recovery left it, when recovery
/// put pseudo-points on a curve: the boundary stage checked the chords of
/// the planned points, and a pseudo-point on the curve moves the chain
/// towards the curve, which may leave a well outside, or touch another
/// boundary, where the chords did not. The same rules and errors as the
/// boundary stage's check; nothing to do (and no cost) otherwise.
pub fn check_recovered_curves(
    valid: &ValidGeometry,
    frame: &LocalFrame,
    boundary: &Boundary,
    tri: &Triangulation,
) -> Result<(), MeshError> {
    let moved = boundary.chains.iter().any(|c| {
        c.curve.is_some()
            && c.vertices
                .iter()
                .any(|&v| tri.kind(v) == VertexKind::Pseudo)
    });
    if !moved {
        return Ok(());
    }
    // The positions strictly between the chain's ends.
    let inner = |c: &Chain| -> Vec<DVec2> {
        match c.vertices.len() {
            0..=2 => Vec::new(),
            n => c.vertices[1..n - 1].iter().map(|&v| tri.point(v)).collect(),
        }
    };
    let positions: Vec<Vec<DVec2>> = boundary.chains.iter().map(inner).collect();
    check_discretised(valid, frame, &positions)
}

/// Appends to `out` the points eq. (5) and eq. (6) places strictly between `a` and `b`,
/// in order from `a` to `b`, each with its spacing.
///
/// The midpoint m of an edge is accepted when its practical spacing
/// ps'(m) = (|am| + |mb|) / 2 (eq. (5)) exceeds min(ps(a), ps(b)); it then gets
/// ps(m) = (ps(a)|mb| + ps(b)|am|) / (|am| + |mb|) (eq. (6)) and both halves are
/// treated the same way. Recursion depth is bounded by `max_depth` and the
/// length of `out` by `max_points`; either bound makes it return false.
pub fn subdivide_straight(
    a: DVec2,
    spacing_a: f64,
    b: DVec2,
    spacing_b: f64,
    max_depth: u32,
    max_points: usize,
    out: &mut Vec<(DVec2, f64)>,
) -> bool {
    if max_depth == 0 || out.len() >= max_points {
        return false;
    }
    let m = 0.5 * (a + b);
    let am = a.distance(m);
    let mb = m.distance(b);
    let practical = 0.5 * (am + mb); // eq. (5)
    if practical <= spacing_a.min(spacing_b) || am + mb == 0.0 {
        return true;
    }
    let spacing_m = (spacing_a * mb + spacing_b * am) / (am + mb); // eq. (6)
    if !subdivide_straight(a, spacing_a, m, spacing_m, max_depth - 1, max_points, out) {
        return false;
    }
    out.push((m, spacing_m));
    subdivide_straight(m, spacing_m, b, spacing_b, max_depth - 1, max_points, out)
}

/// Recursion bound of eq. (5) and eq. (6): 2^60 pieces per edge is far beyond any budget.
const MAX_SUBDIVISION_DEPTH: u32 = 60;

/// The spacing field a boundary is placed again with (its passes, see
/// `mesher::field`), with what is known of it exactly from the pass
/// before: its value at each input point, and along each straight edge,
/// where the field is linear along each segment of the edge's chain (the
/// background's sides: the field between their ends), the chain's nodes
/// and the field's nodes the refinement put on them, with the field's
/// value at each. An edge's cap is then read off its chain, not queried
/// point by point of the edge's sampling.
pub struct FieldCaps<'a> {
    /// The field.
    pub field: &'a SpacingField,
    /// Per input point, the field's value there (NaN: not known).
    pub inputs: Vec<f64>,
    /// Per graph edge, the position and field value of every node of its
    /// chain, from its end `a` to its end `b`; `None` for a curved edge
    /// (whose chain is a polygon of chords, not the curve) and where a
    /// value is not known.
    pub chains: Vec<Option<NodesAlong>>,
}

impl<'a> FieldCaps<'a> {
    /// The caps of `field`, built on the table `tri` of the stage that
    /// placed `boundary`, with what the build knows of it there (`known`).
    /// With `sides_exact` false (a caller's field, whose nodes may lie on a
    /// chain's segment off its sides) no chain is used: every edge queries
    /// the field.
    pub fn new(
        field: &'a SpacingField,
        boundary: &Boundary,
        tri: &Triangulation,
        known: &FieldAtTable,
        sides_exact: bool,
    ) -> Self {
        let value = |v: u32| known.at_vertex.get(v as usize).copied().unwrap_or(f64::NAN);
        let inputs = boundary
            .vertex_of_input
            .iter()
            .map(|&v| if v == NO_VERTEX { f64::NAN } else { value(v) })
            .collect();
        let chain_nodes = |c: &Chain| -> Option<NodesAlong> {
            if !sides_exact || c.curve.is_some() {
                return None;
            }
            let mut nodes = Vec::with_capacity(c.vertices.len());
            for w in c.vertices.windows(2) {
                nodes.push((tri.point(w[0]), value(w[0])));
                match known.inside_segment.get(&(w[0].min(w[1]), w[0].max(w[1]))) {
                    None => {}
                    Some(None) => return None,
                    Some(Some(inside)) if w[0] < w[1] => nodes.extend_from_slice(inside),
                    Some(Some(inside)) => nodes.extend(inside.iter().rev()),
                }
            }
            let last = *c.vertices.last()?;
            nodes.push((tri.point(last), value(last)));
            nodes.iter().all(|&(_, h)| h > 0.0).then_some(nodes)
        };
        let chains = boundary.chains.iter().map(chain_nodes).collect();
        Self {
            field,
            inputs,
            chains,
        }
    }
}

/// The field along a straight edge at distance `s` from its first end,
/// read off the nodes of the edge's chain of the pass before (`along`:
/// each node's distance from that end, increasing, and value, from
/// [`chain_distances`]): linear between the two nodes around `s`, exactly a
/// node's value at it and exactly the common value between two equal ones;
/// the end values beyond the ends.
pub(crate) fn along_chain(along: &[(f64, f64)], s: f64) -> f64 {
    let k = along.partition_point(|&(d, _)| d <= s);
    if k == 0 {
        return along[0].1;
    }
    if k == along.len() {
        return along[k - 1].1;
    }
    let ((d0, h0), (d1, h1)) = (along[k - 1], along[k]);
    if d0 == s || h0.to_bits() == h1.to_bits() {
        return h0;
    }
    h0 + (h1 - h0) * ((s - d0) / (d1 - d0))
}

/// The distances from `pa` along the edge to `pb` of a chain's nodes, with
/// their values, in increasing order; `None` when they do not increase
/// strictly (the chain then gives no cap).
pub(crate) fn chain_distances(
    nodes: &[(DVec2, f64)],
    pa: DVec2,
    pb: DVec2,
) -> Option<Vec<(f64, f64)>> {
    let direction = pb - pa;
    let length = direction.length();
    if !(length > 0.0 && length.is_finite()) {
        return None;
    }
    let mut along: Vec<(f64, f64)> = nodes
        .iter()
        .map(|&(p, h)| ((p - pa).dot(direction) / length, h))
        .collect();
    if along.len() > 1 && along[0].0 > along[along.len() - 1].0 {
        along.reverse();
    }
    along.windows(2).all(|w| w[0].0 < w[1].0).then_some(along)
}

/// The planned points of one graph edge, strictly between its ends.
struct PlannedChain {
    /// Position, spacing and (on a curve) parameter of each point.
    points: Vec<(DVec2, f64, f64)>,
    /// The edge's curve and the parameters of its ends there.
    ends: Option<(u32, f64, f64)>,
}

/// Creates the vertices of all input points and boundary points and inserts
/// them into the triangle table (III.D), edge by edge; with `caps` (the
/// boundary placed again) no spacing exceeds the field's.
pub fn insert_boundary_points(
    valid: &ValidGeometry,
    frame: &LocalFrame,
    settings: &BoundarySettings,
    tri: &mut Triangulation,
    caps: Option<&FieldCaps<'_>>,
) -> Result<Boundary, MeshError> {
    let field = caps.map(|c| c.field);
    // The field's cap at a point (infinite without a field); one walk hint
    // for the whole stage.
    let hint = Cell::new(u32::MAX);
    let field_at = |p: DVec2| -> f64 {
        field.map_or(f64::INFINITY, |f| {
            let mut h = hint.get();
            let value = f.at(p, &mut h);
            hint.set(h);
            value
        })
    };
    let curves = build_curves(valid, frame, settings.spline_degree)?;
    let segmentation = &valid.segmentation;
    let per_turn = settings.min_points_per_turn;
    // The spacing of every input point, capped by the curvature of the
    // curves through it when the curvature option is on.
    let mut input_spacing: Vec<f64> = valid
        .points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let own = frame.length_to_local(p.spacing * settings.spacing_factor);
            let known = caps.and_then(|c| c.inputs.get(i).copied());
            match known {
                Some(h) if !h.is_nan() => own.min(h),
                _ => own.min(field_at(frame.to_local(p.x, p.y))),
            }
        })
        .collect();
    if per_turn > 0.0 {
        for (segment, curve) in segmentation.curved.iter().zip(&curves) {
            for (k, &point) in segment.points.iter().enumerate() {
                let cap = curvature_cap(curve, curve.parameters()[k], per_turn);
                let slot = &mut input_spacing[point as usize];
                *slot = slot.min(cap);
            }
        }
    }

    // Plan every chain, counting vertices in the order they will be made.
    let mut planned: Vec<PlannedChain> = Vec::with_capacity(valid.edges.len());
    let mut seen = vec![false; valid.points.len()];
    let mut vertices = tri.vertex_count();
    let mut curved_chains = false;
    for edge in &valid.edges {
        for end in [edge.a, edge.b] {
            if !std::mem::replace(&mut seen[end as usize], true) {
                vertices += 1;
            }
        }
        let local = |i: u32| {
            let p = valid.points[i as usize];
            frame.to_local(p.x, p.y)
        };
        let (sa, sb) = (
            input_spacing[edge.a as usize],
            input_spacing[edge.b as usize],
        );
        let room = settings.max_vertices.saturating_sub(vertices);
        let mut points = Vec::new();
        let mut ends = None;
        let segment = segmentation
            .segment_of_edge
            .get(planned.len())
            .copied()
            .flatten();
        let fits = match (segment, settings.method) {
            (Some((s, k)), method) => {
                curved_chains = true;
                let curve = &curves[s as usize];
                let segment = &segmentation.curved[s as usize];
                let (ua, ub) = edge_parameters(curve, segment, k as usize);
                ends = Some((s, ua, ub));
                // A curved edge is discretised in its segment's direction
                // (which does not depend on the input's order; see
                // `geometry::segments`), whichever way the rings run it.
                let backwards = !segment.edges[k as usize].1;
                let (a, b) = if backwards {
                    (
                        CurvePoint { u: ub, spacing: sb },
                        CurvePoint { u: ua, spacing: sa },
                    )
                } else {
                    (
                        CurvePoint { u: ua, spacing: sa },
                        CurvePoint { u: ub, spacing: sb },
                    )
                };
                let fits = match method {
                    BoundaryMethod::Halving => curves::subdivide_curved(
                        curve,
                        a,
                        b,
                        per_turn,
                        MAX_SUBDIVISION_DEPTH,
                        room,
                        &mut points,
                    ),
                    BoundaryMethod::Equidistributed => curves::equidistribute_curved(
                        curve,
                        a,
                        b,
                        per_turn,
                        field.map(|_| &field_at as &dyn Fn(DVec2) -> f64),
                        room,
                        &mut points,
                    ),
                };
                if backwards {
                    points.reverse();
                }
                fits
            }
            (None, method) => {
                // A straight edge is discretised from its end that comes
                // first in the order of the coordinates, whichever way the
                // rings run it: an edge shared by two domains gets the same
                // points to the last bit whatever order the domains and
                // rings are listed in.
                let (mut pa, mut pb) = (local(edge.a), local(edge.b));
                let (mut sa, mut sb) = (sa, sb);
                let backwards = pb.x.total_cmp(&pa.x).then(pb.y.total_cmp(&pa.y)).is_lt();
                if backwards {
                    std::mem::swap(&mut pa, &mut pb);
                    std::mem::swap(&mut sa, &mut sb);
                }
                let fits = match method {
                    BoundaryMethod::Halving => {
                        let mut straight = Vec::new();
                        let fits = subdivide_straight(
                            pa,
                            sa,
                            pb,
                            sb,
                            MAX_SUBDIVISION_DEPTH,
                            room,
                            &mut straight,
                        );
                        points.extend(straight.into_iter().map(|(p, s)| (p, s, 0.0)));
                        fits
                    }
                    BoundaryMethod::Equidistributed => {
                        let length = pa.distance(pb);
                        let along = caps
                            .and_then(|c| c.chains.get(planned.len()))
                            .and_then(|nodes| nodes.as_deref())
                            .and_then(|nodes| chain_distances(nodes, pa, pb));
                        let cap = |s: f64| match &along {
                            Some(along) => along_chain(along, s),
                            None => field_at(pa + (pb - pa) * (s / length)),
                        };
                        let capped: Option<&dyn Fn(f64) -> f64> =
                            field.map(|_| &cap as &dyn Fn(f64) -> f64);
                        match equidistribute::equidistribute(length, sa, sb, capped, room) {
                            Some(along) => {
                                points.extend(
                                    along
                                        .into_iter()
                                        .map(|(s, h)| (pa + (pb - pa) * (s / length), h, 0.0)),
                                );
                                true
                            }
                            None => false,
                        }
                    }
                };
                if backwards {
                    points.reverse();
                }
                fits
            }
        };
        if !fits {
            return Err(MeshError::LimitReached {
                stage: STAGE,
                detail: format!(
                    "edge between input points {} and {}: more than max_nodes = {} nodes on the boundary alone (spacing too small for the budget)",
                    edge.a,
                    edge.b,
                    settings.max_vertices.saturating_sub(RECTANGLE_VERTICES as usize)
                ),
            });
        }
        vertices += points.len();
        planned.push(PlannedChain { points, ends });
    }
    if curved_chains {
        let positions: Vec<Vec<DVec2>> = planned
            .iter()
            .map(|c| c.points.iter().map(|&(p, _, _)| p).collect())
            .collect();
        check_discretised(valid, frame, &positions)?;
        enclose_curves(valid, frame, &positions, tri);
    }

    // Insert, edge by edge.
    // Vertices are made here in chain order and inserted all at once below,
    // in the table's spatial order (see `Triangulation::insert_all_for_stage`).
    let first_new = tri.vertex_count() as u32;
    let mut vertex_of_input = vec![NO_VERTEX; valid.points.len()];
    let mut chains = Vec::with_capacity(valid.edges.len());
    let mut boundary_points = 0usize;
    let mut add_input = |tri: &mut Triangulation, index: u32| -> Result<u32, MeshError> {
        let slot = &mut vertex_of_input[index as usize];
        if *slot != NO_VERTEX {
            return Ok(*slot);
        }
        let p = valid.points[index as usize];
        let v = tri.push_vertex(
            frame.to_local(p.x, p.y),
            input_spacing[index as usize],
            VertexKind::Input,
        );
        *slot = v;
        Ok(v)
    };
    for (e, (edge, plan)) in valid.edges.iter().zip(&planned).enumerate() {
        let va = add_input(tri, edge.a)?;
        let vb = add_input(tri, edge.b)?;
        let mut vertices = Vec::with_capacity(plan.points.len() + 2);
        vertices.push(va);
        for &(p, s, _) in &plan.points {
            let v = tri.push_vertex(p, s, VertexKind::Boundary);
            vertices.push(v);
        }
        vertices.push(vb);
        boundary_points += plan.points.len();
        let flags = match edge.kind {
            EdgeKind::Ring => CONSTRAINED,
            EdgeKind::Embedded { .. } => CONSTRAINED | TRANSPARENT,
        };
        let curve = plan.ends.map(|(s, ua, ub)| {
            let mut parameters = Vec::with_capacity(vertices.len());
            parameters.push(ua);
            parameters.extend(plan.points.iter().map(|&(_, _, u)| u));
            parameters.push(ub);
            (s, parameters)
        });
        chains.push(Chain {
            edge: e as u32,
            vertices,
            flags,
            curve,
        });
    }
    for &p in &valid.embedded_points {
        add_input(tri, p)?;
    }
    tri.insert_all_for_stage(first_new..tri.vertex_count() as u32, STAGE)?;
    Ok(Boundary {
        vertex_of_input,
        chains,
        curves,
        boundary_points,
    })
}

/// III.B's rectangle must enclose every boundary point, but it is sized by
/// the data points' box: a curve that bulges out of that box by more than
/// the rectangle's margin (a spline of high degree through a thin outline)
/// would put boundary points outside it. The table holds nothing but its
/// rectangle yet, so it is made again around the box and every planned
/// point, only then (every other geometry keeps its rectangle).
fn enclose_curves(
    valid: &ValidGeometry,
    frame: &LocalFrame,
    chains: &[Vec<DVec2>],
    tri: &mut Triangulation,
) {
    let (corner_lo, corner_hi) = (tri.point(0), tri.point(2));
    let inside = |p: &DVec2| p.cmpgt(corner_lo).all() && p.cmplt(corner_hi).all();
    if chains.iter().flatten().all(inside) || tri.vertex_count() != RECTANGLE_VERTICES as usize {
        return;
    }
    let mut lo = frame.to_local(valid.min[0], valid.min[1]);
    let mut hi = frame.to_local(valid.max[0], valid.max[1]);
    for &p in chains.iter().flatten() {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    *tri = Triangulation::with_bounds(lo, hi);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_spacing_halves_until_met() {
        let mut out = Vec::new();
        assert!(subdivide_straight(
            DVec2::ZERO,
            0.05,
            DVec2::X,
            0.05,
            60,
            1000,
            &mut out
        ));
        // 1 -> 0.5 -> ... -> 0.0625: 16 pieces (ps' = 0.03125 <= 0.05 stops)
        assert_eq!(out.len(), 15);
        for w in out.windows(2) {
            assert!((w[1].0.x - w[0].0.x - 0.0625).abs() < 1e-15);
        }
    }

    #[test]
    fn graded_spacing_interpolates_by_length() {
        let mut out = Vec::new();
        assert!(subdivide_straight(
            DVec2::ZERO,
            0.01,
            DVec2::X,
            0.5,
            60,
            1000,
            &mut out
        ));
        // denser near a
        assert!(out[0].0.x < 0.05);
        for w in out.windows(2) {
            assert!(w[1].0.x > w[0].0.x);
            assert!(w[1].1 >= w[0].1);
        }
        let mid = out.iter().find(|(p, _)| (p.x - 0.5).abs() < 1e-12).unwrap();
        assert!((mid.1 - 0.255).abs() < 1e-12);
    }
}
