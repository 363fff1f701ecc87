//! The quality method's last step: triangles whose smallest angle is below
//! the bar (30 degrees) get a new point, as in Delaunay refinement.
//!
//! ```text
//!        c                     the candidates, in order: the circumcentre
//!       / \                    X of the bad triangle, half way from X to
//!      /   \      X            the centroid G, and G itself; the first whose
//!     a-----b                  cavity is star-shaped, splits no constrained
//!        G                     edge, lies outside the diametral circle of
//!                              every constrained edge it would connect to
//!                              (the circumcentre and the half-way point
//!                              only), keeps 0.4 x the spacing from every
//!                              constrained edge, its new edges at least half the
//!                              spacing long and makes no sliver is inserted
//! ```
//!
//! A triangle touching a boundary corner whose angle in the domain is below
//! [`SHARP_CORNER_DEG`] is left alone: no triangle there can reach the bar.
//! Boundary points are never added (the boundary belongs to its stage), so
//! a bad triangle whose every candidate is refused stays, and the work is
//! bounded by a budget of new points and of visits.

use super::frontal::{circumcenter, creates_sliver, NEAR_BOUNDARY_FACTOR};
use crate::error::MeshError;
use crate::predicates::{orient2d, Orientation};
use crate::shape::{min_angle_deg, sine_min_angle_and_radius_ratio};
use crate::spacing::FieldCursor;
use crate::triangulation::{Triangulation, VertexKind, CONSTRAINED, NO_NEIGHBOR};

/// A boundary corner whose angle (inside its domain, between two
/// constrained edges) is below this many degrees is sharp: the triangles
/// touching it are not required to reach the angle bar.
pub const SHARP_CORNER_DEG: f64 = 60.0;

/// Smallest angle, degrees, of a triangle a clean-up point may make.
pub const MIN_CLEANUP_ANGLE_DEG: f64 = 5.0;

/// A clean-up point closer than this times the spacing to a node it would
/// connect to is refused: the clean-up improves shapes, it does not refine
/// below the spacing (which would cascade towards a short boundary edge).
pub const CLEANUP_TOO_CLOSE_FACTOR: f64 = 0.55;

/// Counts of the clean-up.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CleanupCounts {
    /// Points inserted.
    pub inserted: usize,
    /// Bad triangles whose every candidate was refused.
    pub refused: usize,
    /// True when the budget stopped the clean-up.
    pub budget_exhausted: bool,
}

/// The angles, degrees, of the sectors of the domain around vertex `v`
/// between consecutive constrained edges (or the mesh boundary); the
/// smallest is returned, 360 for a vertex with no constrained edge.
pub fn smallest_sector_deg(tri: &Triangulation, v: u32) -> f64 {
    let fan = tri.fan(v);
    if fan.triangles.is_empty() {
        return 360.0;
    }
    // Per sector: its angle and whether it is the domain's (a sector
    // outside the domain, between two of its boundary edges, is no corner
    // of it: the report's `quality::sharp_corners` sees the mesh alone).
    let mut sectors: Vec<(f64, bool)> = Vec::new();
    let mut current = (0.0, false);
    let mut cut = false;
    for &t in &fan.triangles {
        let tr = tri.triangle(t);
        let Some(k) = tr.index_of(v) else {
            return 360.0;
        };
        let [p, a, b] = [tr.v[k], tr.v[(k + 1) % 3], tr.v[(k + 2) % 3]].map(|u| tri.point(u));
        let (u, w) = (a - p, b - p);
        current.0 += u.perp_dot(w).abs().atan2(u.dot(w)).to_degrees();
        current.1 |= tri.domain(t) != 0;
        // The side (v, b) is shared with the next triangle counter-clockwise:
        // it is opposite a, index (k + 1) % 3.
        let side = (k + 1) % 3;
        if tri.edge_flags(t, side) & CONSTRAINED != 0 || tr.n[side] == NO_NEIGHBOR {
            sectors.push(current);
            current = (0.0, false);
            cut = true;
        }
    }
    if !cut {
        return 360.0;
    }
    if current.0 > 0.0 {
        // A closed fan's first sector continues the last one.
        if fan.closed {
            sectors[0].0 += current.0;
            sectors[0].1 |= current.1;
        } else {
            sectors.push(current);
        }
    }
    sectors
        .into_iter()
        .filter(|&(_, inside)| inside)
        .fold(360.0, |m, (angle, _)| m.min(angle))
}

/// Which vertices are sharp corners (a smallest sector below
/// [`SHARP_CORNER_DEG`]), measured when first asked; interior vertices
/// never are.
pub(crate) struct SharpCorners {
    /// 0 unknown, 1 sharp, 2 not sharp.
    state: Vec<u8>,
}

impl SharpCorners {
    pub(crate) fn new(tri: &Triangulation) -> Self {
        Self {
            state: vec![0; tri.vertex_count()],
        }
    }

    /// True when `v` is a sharp corner of `tri`.
    pub(crate) fn is(&mut self, tri: &Triangulation, v: u32) -> bool {
        if tri.kind(v) == VertexKind::Interior {
            return false;
        }
        if self.state.len() <= v as usize {
            self.state.resize(v as usize + 1, 0);
        }
        if self.state[v as usize] == 0 {
            self.state[v as usize] = if smallest_sector_deg(tri, v) < SHARP_CORNER_DEG {
                1
            } else {
                2
            };
        }
        self.state[v as usize] == 1
    }
}

/// Inserts points into the triangles whose smallest angle is below `bar_deg`
/// (see the module docs) until none is left that can be improved, at most
/// `max_new` points, or the vertex count reaches `max_nodes`.
pub fn clean_up(
    tri: &mut Triangulation,
    field: &mut FieldCursor<'_>,
    bar_deg: f64,
    max_new: usize,
    max_nodes: usize,
) -> Result<CleanupCounts, MeshError> {
    let mut counts = CleanupCounts::default();
    let mut sharp = SharpCorners::new(tri);
    // A triangle the cheap sine clears by a degree is not bad; the exact
    // measure decides the rest.
    let clear_sine = (bar_deg + 1.0).min(60.0).to_radians().sin();
    let is_bad = |tri: &Triangulation, t: u32| -> bool {
        let [a, b, c] = tri.corners(t);
        tri.triangle(t).is_alive()
            && tri.domain(t) != 0
            && sine_min_angle_and_radius_ratio(a, b, c).0 < clear_sine
            && min_angle_deg(a, b, c) < bar_deg
    };
    let mut stack: Vec<u32> = tri.live_triangles().filter(|&t| is_bad(tri, t)).collect();
    stack.reverse(); // lowest id first
    let visit_bound = 8 * stack.len() + 8 * max_new + 16;
    let mut visits = 0usize;
    while let Some(t) = stack.pop() {
        visits += 1;
        if visits > visit_bound || counts.inserted >= max_new || tri.vertex_count() >= max_nodes {
            counts.budget_exhausted = true;
            break;
        }
        if !is_bad(tri, t) {
            continue;
        }
        let tr = tri.triangle(t);
        if tr.v.iter().any(|&v| sharp.is(tri, v)) {
            continue;
        }
        let corners = tri.corners(t);
        let centroid = (corners[0] + corners[1] + corners[2]) / 3.0;
        let Some(center) = circumcenter(corners[0], corners[1], corners[2]) else {
            continue;
        };
        let mut placed = None;
        for (k, p) in [center, 0.5 * (center + centroid), centroid]
            .into_iter()
            .enumerate()
        {
            if !p.is_finite() || !tri.prepare_cavity(p, t) || tri.cavity_splits_constrained() {
                continue;
            }
            let spacing = field.at(p);
            let encroaches = tri.cavity_edges().any(|(a, b, flags)| {
                flags & CONSTRAINED != 0 && {
                    let (pa, pb) = (tri.point(a), tri.point(b));
                    (k < 2 && (pa - p).dot(pb - p) <= 0.0)
                        || (pb - pa).perp_dot(p - pa).abs()
                            < NEAR_BOUNDARY_FACTOR * spacing * pa.distance(pb)
                }
            });
            let inside_a_cavity_edge = tri.cavity_edges().any(|(a, b, _)| {
                orient2d(tri.point(a), tri.point(b), p) != Orientation::CounterClockwise
            });
            let too_close = tri.cavity_vertices().any(|u| {
                let limit = CLEANUP_TOO_CLOSE_FACTOR * spacing.min(tri.spacing(u));
                p.distance_squared(tri.point(u)) < limit * limit
            });
            if encroaches
                || inside_a_cavity_edge
                || too_close
                || creates_sliver(tri, p, MIN_CLEANUP_ANGLE_DEG)
            {
                continue;
            }
            placed = Some(p);
            break;
        }
        let Some(p) = placed else {
            counts.refused += 1;
            continue;
        };
        let spacing = field.at(p);
        let v = tri.push_vertex(p, spacing, VertexKind::Interior);
        tri.commit_cavity(v);
        counts.inserted += 1;
        let created: Vec<u32> = tri.new_triangles().to_vec();
        for n in created.into_iter().rev() {
            if is_bad(tri, n) {
                stack.push(n);
            }
        }
    }
    Ok(counts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    #[test]
    fn sector_of_a_right_corner_is_ninety_degrees() {
        let mut tri = Triangulation::with_bounds(DVec2::ZERO, DVec2::ONE);
        let ids: Vec<u32> = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
            .iter()
            .map(|&(x, y)| tri.push_vertex(DVec2::new(x, y), 1.0, VertexKind::Input))
            .collect();
        for &v in &ids {
            tri.insert_vertex(v).unwrap();
        }
        for k in 0..4 {
            let (t, i) = tri.find_edge(ids[k], ids[(k + 1) % 4]).unwrap();
            tri.set_edge_flags(t, i, CONSTRAINED);
        }
        // Outside the domain, the corner is no corner.
        assert_eq!(smallest_sector_deg(&tri, ids[0]), 360.0);
        let inside: Vec<u32> = tri
            .live_triangles()
            .filter(|&t| {
                let [a, b, c] = tri.corners(t);
                let m = (a + b + c) / 3.0;
                m.x > 0.0 && m.x < 1.0 && m.y > 0.0 && m.y < 1.0
            })
            .collect();
        assert_eq!(inside.len(), 2);
        for t in inside {
            tri.set_domain(t, 1);
        }
        let angle = smallest_sector_deg(&tri, ids[0]);
        assert!((angle - 90.0).abs() < 1e-9, "{angle}");
    }
}
