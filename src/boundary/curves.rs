//! Curved segments (II.B, III.C): one interpolating B-spline per curved
//! segment of the segmentation, boundary points placed on it in parameter
//! space, and the check that the discretised curves still obey the rules of
//! the geometry format.

use glam::DVec2;

use super::bspline::BSpline;
use crate::error::MeshError;
use crate::geometry::{
    CrossingPlace, CurvedSegment, EdgeKind, Geometry, GeometryError, ValidGeometry,
};
use crate::predicates::LocalFrame;

/// The interpolating B-spline of every curved segment, in the local frame,
/// same order as [`crate::geometry::Segmentation::curved`].
pub(super) fn build_curves(
    valid: &ValidGeometry,
    frame: &LocalFrame,
    degree: usize,
) -> Result<Vec<BSpline>, MeshError> {
    valid
        .segmentation
        .curved
        .iter()
        .map(|segment| {
            let points: Vec<DVec2> = segment
                .points
                .iter()
                .map(|&i| {
                    let p = valid.points[i as usize];
                    frame.to_local(p.x, p.y)
                })
                .collect();
            let spline = if segment.closed {
                BSpline::interpolate_closed(&points, degree)
            } else {
                BSpline::interpolate_open(&points, degree)
            };
            spline.map_err(|error| {
                MeshError::Geometry(GeometryError::CurveCrosses {
                    points: segment.points.clone(),
                    breaks: format!("has no interpolating B-spline ({error})"),
                })
            })
        })
        .collect()
}

/// Spacing cap of the curvature option at parameter `u`: 2 pi R / N with R
/// the radius of curvature (no cap where the curve is straight or N is 0).
pub(super) fn curvature_cap(curve: &BSpline, u: f64, points_per_turn: f64) -> f64 {
    if points_per_turn <= 0.0 {
        return f64::INFINITY;
    }
    let kappa = curve.curvature(u).abs();
    if !(kappa.is_finite() && kappa > 0.0) {
        return f64::INFINITY;
    }
    std::f64::consts::TAU / (kappa * points_per_turn)
}

/// One end of a piece of curve being subdivided.
#[derive(Debug, Clone, Copy)]
pub(super) struct CurvePoint {
    /// Parameter on the curve.
    pub u: f64,
    /// Point spacing there.
    pub spacing: f64,
}

/// Appends to `out` the points recursive midpoint insertion places strictly
/// between `a` and `b` on `curve`, in order from `a` to `b`: the midpoint in
/// parameter space u_m = (u_a + u_b) / 2 is accepted when its practical
/// spacing, eq. (5) on the distances along the curve, exceeds the smaller
/// spacing of the ends (and the curvature cap there); it then gets the
/// spacing of eq. (6) interpolated in arc length, capped by the curvature.
/// Returns false when `max_depth` or `max_points` runs out.
#[allow(clippy::too_many_arguments)]
pub(super) fn subdivide_curved(
    curve: &BSpline,
    a: CurvePoint,
    b: CurvePoint,
    points_per_turn: f64,
    max_depth: u32,
    max_points: usize,
    out: &mut Vec<(DVec2, f64, f64)>,
) -> bool {
    if max_depth == 0 || out.len() >= max_points {
        return false;
    }
    let um = 0.5 * (a.u + b.u);
    let am = curve.arc_length(a.u.min(um), a.u.max(um));
    let mb = curve.arc_length(um.min(b.u), um.max(b.u));
    let practical = 0.5 * (am + mb); // eq. (5), along the curve
    let cap = curvature_cap(curve, um, points_per_turn);
    if practical <= a.spacing.min(b.spacing).min(cap) || am + mb == 0.0 || um == a.u || um == b.u {
        return true;
    }
    let spacing = ((a.spacing * mb + b.spacing * am) / (am + mb)).min(cap); // eq. (6)
    let m = CurvePoint { u: um, spacing };
    if !subdivide_curved(curve, a, m, points_per_turn, max_depth - 1, max_points, out) {
        return false;
    }
    out.push((curve.point(um), spacing, um));
    subdivide_curved(curve, m, b, points_per_turn, max_depth - 1, max_points, out)
}

/// Appends to `out` the points equidistributed in the spacing metric
/// strictly between `a` and `b` on `curve` (see `equidistribute`): distances
/// along the curve, the spacing linear in arc length between the ends as
/// eq. (6) gives it, capped by the curvature option. Returns false when
/// more than `max_points` points would be needed.
pub(super) fn equidistribute_curved(
    curve: &BSpline,
    a: CurvePoint,
    b: CurvePoint,
    points_per_turn: f64,
    field: Option<&dyn Fn(DVec2) -> f64>,
    max_points: usize,
    out: &mut Vec<(DVec2, f64, f64)>,
) -> bool {
    let length = curve.arc_length(a.u, b.u).abs();
    // The parameter at distance s from a along the curve, measured from the
    // end with the lower parameter so the inversion always runs forward.
    let (from, position) = if a.u <= b.u {
        (a.u, curve.arc_position(a.u))
    } else {
        (b.u, curve.arc_position(b.u))
    };
    let at = |s: f64| {
        if a.u <= b.u {
            curve.parameter_at_arc_length_from(from, position, s)
        } else {
            curve.parameter_at_arc_length_from(from, position, length - s)
        }
    };
    let cap = |s: f64| {
        let u = at(s);
        let curvature = if points_per_turn > 0.0 {
            curvature_cap(curve, u, points_per_turn)
        } else {
            f64::INFINITY
        };
        curvature.min(field.map_or(f64::INFINITY, |f| f(curve.point(u))))
    };
    let capped: Option<&dyn Fn(f64) -> f64> = if points_per_turn > 0.0 || field.is_some() {
        Some(&cap)
    } else {
        None
    };
    match super::equidistribute::equidistribute(length, a.spacing, b.spacing, capped, max_points) {
        Some(along) => {
            out.extend(along.into_iter().map(|(s, h)| {
                let u = at(s);
                (curve.point(u), h, u)
            }));
            true
        }
        None => false,
    }
}

/// The parameters of the ends of graph edge `k` of `segment` on its curve,
/// in the direction of the graph edge (from its `a` to its `b`).
pub(super) fn edge_parameters(curve: &BSpline, segment: &CurvedSegment, k: usize) -> (f64, f64) {
    let parameters = curve.parameters();
    let (from, to) = (parameters[k], parameters[k + 1]);
    if segment.edges[k].1 {
        (from, to)
    } else {
        (to, from)
    }
}

/// How an error names graph edge `e`: its curve, embedded line segment or
/// ring edge.
fn describe_edge(valid: &ValidGeometry, e: u32) -> String {
    let edge = &valid.edges[e as usize];
    if let Some((s, _)) = valid.segmentation.segment_of_edge[e as usize] {
        return format!(
            "the curve through points {:?}",
            valid.segmentation.curved[s as usize].points
        );
    }
    match (edge.kind, edge.uses.first()) {
        (EdgeKind::Embedded { line, segment }, _) => {
            format!("embedded line {line}, segment {segment}")
        }
        (EdgeKind::Ring, Some(u)) => format!(
            "domain {}, ring {}, edge {} (points {} to {})",
            u.domain, u.ring, u.edge, edge.a, edge.b
        ),
        (EdgeKind::Ring, None) => format!("the edge from point {} to {}", edge.a, edge.b),
    }
}

/// The error for curved segment `curve` found, while its boundary is
/// recovered, to reach graph edge `other` (None: not known) between its
/// boundary points, where the chords the boundary stage checked do not go.
pub(crate) fn curve_reaches(valid: &ValidGeometry, curve: u32, other: Option<u32>) -> MeshError {
    let what = other.map_or_else(
        || "another boundary".to_owned(),
        |e| describe_edge(valid, e),
    );
    let same = other
        .and_then(|e| valid.segmentation.segment_of_edge[e as usize])
        .is_some_and(|(s, _)| s == curve);
    let what = if same { "itself".to_owned() } else { what };
    MeshError::Geometry(GeometryError::CurveCrosses {
        points: valid.segmentation.curved[curve as usize].points.clone(),
        breaks: format!("reaches {what} between its boundary points"),
    })
}

/// Checks that the discretised boundary obeys the rules of the geometry
/// format (no crossing, no touching, no overlap), exactly, in the local
/// frame the mesh is made in: `chains[e]` holds the positions strictly
/// between the ends of graph edge `e`, from its `a` to its `b`. A violation
/// is reported as [`GeometryError::CurveCrosses`] naming the curve.
pub(super) fn check_discretised(
    valid: &ValidGeometry,
    frame: &LocalFrame,
    chains: &[Vec<DVec2>],
) -> Result<(), MeshError> {
    let mut synthetic = Geometry::new();
    for p in &valid.points {
        let q = frame.to_local(p.x, p.y);
        synthetic.add_point(q.x, q.y, p.spacing);
    }
    // Synthetic index of every chain position, and the graph edge of every
    // synthetic point beyond the input points.
    let mut first_of_chain = Vec::with_capacity(chains.len());
    let mut edge_of_point = Vec::new();
    for (e, chain) in chains.iter().enumerate() {
        first_of_chain.push(synthetic.points.len() as u32);
        for q in chain {
            synthetic.add_point(q.x, q.y, 1.0);
            edge_of_point.push(e as u32);
        }
    }
    let walk = |e: u32, forward: bool, out: &mut Vec<u32>, edges_out: &mut Vec<u32>| {
        let edge = &valid.edges[e as usize];
        let first = first_of_chain[e as usize];
        let n = chains[e as usize].len() as u32;
        let inner: Vec<u32> = if forward {
            (first..first + n).collect()
        } else {
            (first..first + n).rev().collect()
        };
        out.push(if forward { edge.a } else { edge.b });
        out.extend(inner);
        edges_out.extend(std::iter::repeat_n(e, n as usize + 1));
    };
    // Rings in canonical order, so synthetic ring k of a domain is
    // `valid.domains[d].rings[k]`; the edge map names the graph edge of every
    // synthetic ring edge.
    let mut ring_edges: Vec<Vec<Vec<u32>>> = Vec::new();
    for domain in &valid.domains {
        synthetic
            .add_domain(domain.id)
            .map_err(MeshError::Geometry)?;
        let mut edges_of_rings = Vec::new();
        for ring in &domain.rings {
            let mut points = Vec::new();
            let mut edges = Vec::new();
            for &(e, forward) in &ring.edges {
                walk(e, forward, &mut points, &mut edges);
            }
            synthetic
                .add_ring(domain.id, &points, None)
                .map_err(MeshError::Geometry)?;
            edges_of_rings.push(edges);
        }
        ring_edges.push(edges_of_rings);
    }
    let mut line_edges: Vec<Vec<u32>> = Vec::new();
    let mut lines: Vec<Vec<u32>> = Vec::new();
    for (e, edge) in valid.edges.iter().enumerate() {
        if let EdgeKind::Embedded { line, .. } = edge.kind {
            let line = line as usize;
            if lines.len() <= line {
                lines.resize(line + 1, Vec::new());
                line_edges.resize(line + 1, Vec::new());
            }
            let (points, edges) = (&mut lines[line], &mut line_edges[line]);
            if !points.is_empty() {
                points.pop(); // the shared point of consecutive segments
            }
            walk(e as u32, true, points, edges);
            points.push(edge.b);
        }
    }
    for line in &lines {
        synthetic
            .add_embedded_line(line)
            .map_err(MeshError::Geometry)?;
    }
    for &p in &valid.embedded_points {
        synthetic
            .add_embedded_point(p)
            .map_err(MeshError::Geometry)?;
    }
    let Err(error) = synthetic.validate_as_given() else {
        return Ok(());
    };
    // Translate the synthetic places back to the user's.
    let base = valid.points.len() as u32;
    let graph_edge_of_point = |p: u32| (p >= base).then(|| edge_of_point[(p - base) as usize]);
    let ring_edge = |domain: i32, ring: usize, edge: usize| -> Option<u32> {
        let d = valid.domains.iter().position(|x| x.id == domain)?;
        ring_edges.get(d)?.get(ring)?.get(edge).copied()
    };
    let line_edge = |line: usize, segment: usize| line_edges.get(line)?.get(segment).copied();
    use GeometryError as E;
    let edge_of = |place: CrossingPlace| match place {
        CrossingPlace::RingEdge { domain, ring, edge } => ring_edge(domain, ring, edge),
        CrossingPlace::LineSegment { line, segment } => line_edge(line, segment),
    };
    let (mine, other): (Option<u32>, Option<u32>) = match (&error, error.crossing_places()) {
        (_, Some([a, b])) => (edge_of(a), edge_of(b)),
        (E::CoincidentPoints { first, second, .. }, None) => {
            (graph_edge_of_point(*first), graph_edge_of_point(*second))
        }
        _ => (None, None),
    };
    let curve_of = |e: Option<u32>| {
        e.and_then(|e| valid.segmentation.segment_of_edge[e as usize])
            .map(|(s, _)| s)
    };
    let describe = |e: u32| describe_edge(valid, e);
    // How it meets: crosses, touches or overlaps (two chain points at one
    // place touch).
    let meets = error
        .meeting()
        .map_or_else(|| "touches".to_owned(), |m| m.to_string());
    let (curve, breaks) = match (curve_of(mine), curve_of(other)) {
        (Some(a), Some(b)) if a == b => (a, format!("{meets} itself")),
        (Some(a), _) => (
            a,
            format!(
                "{meets} {}",
                other.map_or("another boundary".into(), describe)
            ),
        ),
        (None, Some(b)) => (
            b,
            format!(
                "{meets} {}",
                mine.map_or("another boundary".into(), describe)
            ),
        ),
        (None, None) => {
            // A rule not about two edges (an inner ring pushed outside its
            // outer ring, a feature left outside every domain): name every
            // curve, since any of them may be the cause.
            let all: Vec<u32> = valid
                .segmentation
                .curved
                .iter()
                .flat_map(|c| c.points.iter().copied())
                .collect();
            return Err(MeshError::Geometry(E::CurveCrosses {
                points: all,
                breaks: format!("breaks a rule of the format ({error}; points numbered past the input are boundary points)"),
            }));
        }
    };
    Err(MeshError::Geometry(E::CurveCrosses {
        points: valid.segmentation.curved[curve as usize].points.clone(),
        breaks,
    }))
}
