//! Interior points: the direct method (III.F.1, eq. (10) and eq. (11)) here,
//! the pre-test method (III.F.2, eq. (12) and eq. (13)) in [`pretest`], and
//! psmesh's frontal quality method in [`frontal`]; with psmesh's reading of the
//! termination rule (III.F.3) for the paper's two.
//!
//! Each triangle proposes its centroid Pm. Its practical spacing is
//! ps'(Pm) = alpha * sum(|Pm Pi| A_i) / sum(A_i) (eq. (10)), A_i the area of the
//! triangle Pm forms with the two corners other than Pi. Pm is accepted when
//! ps'(Pm) > min(ps(P1), ps(P2), ps(P3)) and then gets the area-weighted
//! spacing of eq. (11). New triangles are queued and tested in turn, so the
//! loop ends when no triangle accepts its centroid.
//!
//! The termination rule as printed ("circumradius / inradius larger than
//! 2.0") holds for every triangle but the equilateral one (R/r >= 2 with
//! equality only there), so read literally it would stop all insertion. Its
//! intent is to stop endless insertion into a triangle resting on a long
//! boundary edge, whose length inflates ps'. psmesh implements that intent:
//! a centroid closer to a constrained edge of its triangle than
//! [`NEAR_BOUNDARY_FACTOR`] x its spacing is rejected (the edge is already
//! discretised by its own spacing), and so is a centroid closer than
//! [`TOO_CLOSE_FACTOR`] x the smaller spacing to any node it would connect
//! to. A hard node budget bounds the loop whatever the input.

use crate::error::MeshError;
use crate::predicates::{orient2d, Orientation};
use crate::spacing::FieldCursor;
use crate::triangulation::{Triangulation, VertexKind, CONSTRAINED};
use glam::DVec2;
use std::collections::VecDeque;

pub mod cleanup;
pub mod frontal;
pub mod guarantee;
pub mod lattice;
pub mod pretest;

pub use cleanup::clean_up;
pub use frontal::insert_frontal;
pub use guarantee::guarantee;
pub use lattice::insert_lattice;
pub use pretest::insert_pretest;

/// A centroid closer than this times its spacing to a constrained edge of
/// its triangle is not inserted (psmesh's termination rule, III.F.3).
pub const NEAR_BOUNDARY_FACTOR: f64 = 0.5;

/// A centroid closer than this times min(its spacing, the node's spacing) to
/// a node of its cavity is not inserted.
pub const TOO_CLOSE_FACTOR: f64 = 0.6;

/// Counts of the interior stage.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct InteriorCounts {
    /// Interior points inserted.
    pub inserted: usize,
    /// Centroids rejected by the termination rule.
    pub rejected_near_boundary: usize,
    /// Centroids rejected because a node was too close.
    pub rejected_too_close: usize,
    /// True when the node budget stopped insertion.
    pub budget_exhausted: bool,
    /// Triangles the quality guarantee left below the bar
    /// (`guarantee::GuaranteeCounts::left`).
    pub left_below_bar: usize,
}

impl InteriorCounts {
    /// Adds the counts of another pass over the same table.
    pub fn absorb(&mut self, other: InteriorCounts) {
        self.inserted += other.inserted;
        self.rejected_near_boundary += other.rejected_near_boundary;
        self.rejected_too_close += other.rejected_too_close;
        self.budget_exhausted |= other.budget_exhausted;
        self.left_below_bar += other.left_below_bar;
    }
}

/// The practical spacing ps'(Pm) of eq. (10) and the spacing ps(Pm) of
/// eq. (11) of point `m` inside the triangle with corners `p` and spacings `s`.
pub fn centroid_spacings(p: [DVec2; 3], s: [f64; 3], m: DVec2, alpha: f64) -> (f64, f64) {
    // A_i: area of the triangle m forms with the two corners other than p_i.
    let area = |a: DVec2, b: DVec2| 0.5 * (a - m).perp_dot(b - m).abs();
    let areas = [area(p[1], p[2]), area(p[2], p[0]), area(p[0], p[1])];
    let total: f64 = areas.iter().sum();
    if total <= 0.0 {
        return (0.0, s[0].min(s[1]).min(s[2]));
    }
    let mut practical = 0.0;
    let mut spacing = 0.0;
    for i in 0..3 {
        practical += m.distance(p[i]) * areas[i];
        spacing += s[i] * areas[i];
    }
    (alpha * practical / total, spacing / total)
}

/// Inserts interior points by the direct method until no triangle accepts
/// its centroid or the vertex count reaches `max_nodes`.
pub fn insert_direct(
    tri: &mut Triangulation,
    field: &mut FieldCursor<'_>,
    alpha: f64,
    max_nodes: usize,
) -> Result<InteriorCounts, MeshError> {
    insert_centroids(tri, max_nodes, |tri, t, p, m| {
        let s = tri.triangle(t).v.map(|v| tri.spacing(v));
        let (practical, _) = centroid_spacings(p, s, m, alpha);
        // eq. (10) decides; the point gets the field's spacing where eq.
        // (11) would interpolate the corners' (the same where the field is
        // linear over the triangle).
        (practical > s[0].min(s[1]).min(s[2])).then(|| (field.at(m), None))
    })
}

/// The loop both of the paper's methods share: every triangle of a domain
/// proposes its centroid m, newest triangles first; `judge(tri, t, corners,
/// m)` says whether the method accepts it and with which spacing (and, when
/// it prepared m's cavity itself, whether that is star-shaped); an accepted
/// centroid then meets the termination rule and is inserted, and its new
/// triangles are queued. The loop ends when the queue is empty, when the
/// vertex count reaches `max_nodes`, or after a bounded number of pops.
pub(crate) fn insert_centroids(
    tri: &mut Triangulation,
    max_nodes: usize,
    mut judge: impl FnMut(&mut Triangulation, u32, [DVec2; 3], DVec2) -> Option<(f64, Option<bool>)>,
) -> Result<InteriorCounts, MeshError> {
    let mut counts = InteriorCounts::default();
    let mut queue: VecDeque<u32> = tri.live_triangles().collect();
    let pop_bound = 64usize.saturating_mul(max_nodes.max(queue.len()));
    let mut pops = 0usize;
    while let Some(t) = queue.pop_back() {
        pops += 1;
        if pops > pop_bound {
            counts.budget_exhausted = true;
            break;
        }
        let tr = tri.triangle(t);
        if !tr.is_alive() || tri.domain(t) == 0 {
            continue;
        }
        let p = tri.corners(t);
        let m = (p[0] + p[1] + p[2]) / 3.0;
        // The floating-point centroid of a sliver may fall on or outside it.
        let inside = (0..3)
            .all(|i| orient2d(p[(i + 1) % 3], p[(i + 2) % 3], m) == Orientation::CounterClockwise);
        if !inside {
            continue;
        }
        let Some((spacing, prepared)) = judge(tri, t, p, m) else {
            continue;
        };
        if near_constrained_edge(tri, t, p, m, spacing) {
            counts.rejected_near_boundary += 1;
            continue;
        }
        if tri.vertex_count() >= max_nodes {
            counts.budget_exhausted = true;
            break;
        }
        let star = match prepared {
            Some(star) => star,
            None => tri.prepare_cavity(m, t),
        };
        insert_candidate(tri, t, m, spacing, star, &mut counts, &mut queue)?;
    }
    Ok(counts)
}

/// The first half of the termination rule (III.F.3 as psmesh reads it): a
/// candidate `m` of triangle `t` (corners `p`) with spacing `spacing` lies
/// closer than [`NEAR_BOUNDARY_FACTOR`] x its spacing to a constrained
/// side of `t`.
pub(crate) fn near_constrained_edge(
    tri: &Triangulation,
    t: u32,
    p: [DVec2; 3],
    m: DVec2,
    spacing: f64,
) -> bool {
    (0..3).any(|i| {
        if tri.edge_flags(t, i) & CONSTRAINED == 0 {
            return false;
        }
        let (a, b) = (p[(i + 1) % 3], p[(i + 2) % 3]);
        let len = a.distance(b);
        len > 0.0 && (b - a).perp_dot(m - a).abs() / len < NEAR_BOUNDARY_FACTOR * spacing
    })
}

/// The second half of the termination rule and the insertion, shared by
/// the direct and the pre-test method: the candidate `m` of triangle `t`,
/// whose cavity was just prepared (`star`: it is star-shaped), is refused
/// when a node it would connect to is closer than [`TOO_CLOSE_FACTOR`] x the
/// smaller spacing; otherwise it is inserted with spacing `spacing` and the
/// new triangles are queued.
pub(crate) fn insert_candidate(
    tri: &mut Triangulation,
    t: u32,
    m: DVec2,
    spacing: f64,
    star: bool,
    counts: &mut InteriorCounts,
    queue: &mut VecDeque<u32>,
) -> Result<(), MeshError> {
    let near = |u: u32| {
        let limit = TOO_CLOSE_FACTOR * spacing.min(tri.spacing(u));
        m.distance_squared(tri.point(u)) < limit * limit
    };
    let too_close = if star {
        tri.cavity_vertices().any(near)
    } else {
        tri.triangle(t).v.iter().any(|&u| near(u))
    };
    if too_close {
        counts.rejected_too_close += 1;
        return Ok(());
    }
    let v = tri.push_vertex(m, spacing, VertexKind::Interior);
    if star {
        tri.commit_cavity(v);
    } else {
        tri.insert_by_flips(v, t)
            .map_err(|error| MeshError::LimitReached {
                stage: "interior points",
                detail: format!("inserting interior point {v}: {error:?}"),
            })?;
    }
    counts.inserted += 1;
    queue.extend(tri.new_triangles().iter().copied());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::triangulation::RECTANGLE_VERTICES;

    /// A triangle resting on a long constrained edge whose apex asks for a
    /// fine spacing: the long edge inflates ps' of every centroid near it
    /// (III.F.3). The termination rule stops the insertion next to the edge.
    #[test]
    fn termination_rule_stops_insertion_along_a_long_boundary_edge() {
        let mut tri = Triangulation::with_bounds(DVec2::new(0.0, 0.0), DVec2::new(10.0, 1.0));
        let a = tri.push_vertex(DVec2::new(0.0, 0.0), 2.0, VertexKind::Input);
        let b = tri.push_vertex(DVec2::new(10.0, 0.0), 2.0, VertexKind::Input);
        let c = tri.push_vertex(DVec2::new(5.0, 1.0), 0.05, VertexKind::Input);
        for v in [a, b, c] {
            tri.insert_vertex(v).unwrap();
        }
        for (u, w) in [(a, b), (b, c), (c, a)] {
            let (t, i) = tri.find_edge(u, w).unwrap();
            tri.set_edge_flags(t, i, CONSTRAINED);
        }
        let (t, _) = tri.find_edge(a, b).unwrap();
        tri.set_domain(t, 1);
        let (field, _) =
            crate::spacing::build_field(&tri, &[], &std::collections::HashMap::new(), 0.0, 0, None)
                .unwrap();
        let mut cursor = FieldCursor::new(&field);
        let counts = insert_direct(&mut tri, &mut cursor, 1.3, 1000).unwrap();
        assert!(!counts.budget_exhausted);
        assert!(counts.rejected_near_boundary >= 1, "{counts:?}");
        // No interior point sits closer to the long edge than half its spacing.
        for v in RECTANGLE_VERTICES + 3..tri.vertex_count() as u32 {
            assert!(
                tri.point(v).y >= NEAR_BOUNDARY_FACTOR * tri.spacing(v) * 0.99,
                "{:?}",
                tri.point(v)
            );
        }
        tri.verify_topology().unwrap();
    }

    #[test]
    fn centroid_of_equilateral() {
        let h = 1.0;
        let p = [
            DVec2::ZERO,
            DVec2::new(h, 0.0),
            DVec2::new(0.5 * h, 0.75f64.sqrt() * h),
        ];
        let m = (p[0] + p[1] + p[2]) / 3.0;
        let (practical, spacing) = centroid_spacings(p, [1.0, 2.0, 3.0], m, 1.0);
        assert!((practical - h / 3f64.sqrt()).abs() < 1e-12);
        assert!((spacing - 2.0).abs() < 1e-12);
        let (half, _) = centroid_spacings(p, [1.0; 3], m, 0.5);
        assert!((half - 0.5 * practical).abs() < 1e-12);
    }
}
