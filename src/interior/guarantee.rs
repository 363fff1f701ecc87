//! The quality method's last refinement: Delaunay refinement by
//! off-centres (Üngör) until no triangle of the domain has a smallest
//! angle below the bar, except those that touch a boundary corner sharper
//! than [`super::cleanup::SHARP_CORNER_DEG`] (no mesh keeps the bar in a
//! narrow wedge).
//!
//! ```text
//!                C  circumcentre of the bad triangle (a, b, c)
//!                |
//!                o  off-centre: on the bisector of the shortest side (a, b),
//!                |  at the height where (a, b, o) has the bar as its apex
//!                |  angle, or C when that is nearer
//!        a ------m------ b   shortest side
//! ```
//!
//! Unlike the clean-up before it, the guarantee may refine below the
//! spacing field: the field sets the largest size, the geometry may ask
//! for smaller triangles (down to [`MIN_EDGE_OVER_FIELD`] x the field,
//! which the feature size has already brought down where the geometry is
//! smaller than the spacing). A candidate that would encroach a
//! constrained segment (lie in its diametral circle), leave the domain,
//! cross a constrained edge or come closer than that to a node is replaced
//! by the circumcentre, then the centroid; a triangle whose every
//! candidate is refused is counted and left. Constrained segments are not
//! split here (a split of an interface would have to be made on both
//! sides, and the subset guarantee forbids one domain deciding it for its
//! neighbour): the boundary stage has already placed them at the field's
//! spacing, feature size included. The work is bounded by a budget of new
//! points and visits, whose end is an error, never a silent stop; the node
//! budget ends it as it ends every stage (`budget_exhausted`).

use super::cleanup::SharpCorners;
use super::frontal::circumcenter;
use crate::error::MeshError;
use crate::predicates::{orient2d, Orientation};
use crate::shape::min_angle_deg;
use crate::spacing::FieldCursor;
use crate::triangulation::{Location, Triangulation, VertexKind, CONSTRAINED, NO_NEIGHBOR};
use glam::DVec2;

/// Counts of the guarantee refinement.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct GuaranteeCounts {
    /// Points inserted.
    pub inserted: usize,
    /// Bad triangles left because every candidate was refused.
    pub refused: usize,
    /// True when the node budget (`max_nodes`) stopped the refinement (the
    /// run reports it, as every stage does).
    pub budget_exhausted: bool,
}

/// A guarantee point keeps at least this times the field's spacing from
/// every node it connects to.
pub const MIN_EDGE_OVER_FIELD: f64 = 0.3;

/// ... and at least this times the shortest side of the triangle it
/// refines (an off-centre or a circumcentre is that far by construction; a
/// centroid of a sliver is not, and would start a cascade).
pub const MIN_EDGE_OVER_SHORTEST: f64 = 0.5;

/// New points the guarantee may add, per vertex the table has when it
/// starts, on top of [`EXTRA_POINTS`].
const POINTS_PER_VERTEX: usize = 1;

/// New points the guarantee may add in any case.
const EXTRA_POINTS: usize = 1024;

/// Refines the triangles of `tri` below `bar_deg` (see the module docs);
/// new points take their spacing from `field`. `max_nodes` bounds the
/// vertex count. `bar_deg` = 0 does nothing.
pub fn guarantee(
    tri: &mut Triangulation,
    field: &mut FieldCursor<'_>,
    bar_deg: f64,
    max_nodes: usize,
) -> Result<GuaranteeCounts, MeshError> {
    let mut counts = GuaranteeCounts::default();
    if bar_deg <= 0.0 {
        return Ok(counts);
    }
    let mut sharp = SharpCorners::new(tri);
    let is_bad = |tri: &Triangulation, t: u32| -> bool {
        let [a, b, c] = tri.corners(t);
        tri.triangle(t).is_alive() && tri.domain(t) != 0 && min_angle_deg(a, b, c) < bar_deg
    };
    let mut stack: Vec<u32> = tri.live_triangles().filter(|&t| is_bad(tri, t)).collect();
    if stack.is_empty() {
        return Ok(counts);
    }
    stack.reverse(); // lowest id first
    let max_new = POINTS_PER_VERTEX
        .saturating_mul(tri.vertex_count())
        .saturating_add(EXTRA_POINTS);
    let visit_bound = 8 * stack.len() + 8 * max_new + 16;
    let mut visits = 0usize;
    let half_bar = (0.5 * bar_deg).to_radians();
    while let Some(t) = stack.pop() {
        visits += 1;
        if !is_bad(tri, t) {
            continue;
        }
        let tr = tri.triangle(t);
        if tr.v.iter().any(|&v| sharp.is(tri, v)) {
            continue;
        }
        if tri.vertex_count() >= max_nodes {
            counts.budget_exhausted = true;
            break;
        }
        if counts.inserted >= max_new || visits > visit_bound {
            return Err(MeshError::LimitReached {
                stage: "quality guarantee",
                detail: format!(
                    "{} points added and triangles below {bar_deg} degrees remain after the guarantee's work budget of {max_new} points and {visit_bound} visits; lower min_angle",
                    counts.inserted
                ),
            });
        }
        let corners = tri.corners(t);
        let Some(center) = circumcenter(corners[0], corners[1], corners[2]) else {
            counts.refused += 1;
            continue;
        };
        // The shortest side (a, b), opposite the smallest angle.
        let side = (0..3)
            .min_by(|&i, &j| {
                let len = |k: usize| corners[(k + 1) % 3].distance_squared(corners[(k + 2) % 3]);
                len(i).total_cmp(&len(j))
            })
            .unwrap_or(0);
        let (a, b) = (corners[(side + 1) % 3], corners[(side + 2) % 3]);
        let shortest = a.distance(b);
        let mid = 0.5 * (a + b);
        let towards = center - mid;
        let reach = towards.length();
        let height = 0.5 * a.distance(b) / half_bar.tan();
        let off = if reach > height && reach > 0.0 {
            mid + towards * (height / reach)
        } else {
            center
        };
        let centroid = (corners[0] + corners[1] + corners[2]) / 3.0;
        let mut placed = None;
        for p in [off, center, centroid] {
            if !p.is_finite() {
                continue;
            }
            let Some(u) = locate_in_domain(tri, p, t) else {
                continue;
            };
            if !tri.prepare_cavity(p, u) || tri.cavity_splits_constrained() {
                continue;
            }
            // The point must stay out of every constrained segment's
            // diametral circle and strictly inside its cavity's boundary.
            let encroaches = tri.cavity_edges().any(|(x, y, flags)| {
                flags & CONSTRAINED != 0 && {
                    let (px, py) = (tri.point(x), tri.point(y));
                    (px - p).dot(py - p) <= 0.0
                }
            });
            let inside = tri.cavity_edges().all(|(x, y, _)| {
                orient2d(tri.point(x), tri.point(y), p) == Orientation::CounterClockwise
            });
            // Below this fraction of the field (which the feature size has
            // already limited) a point would start a cascade towards a
            // segment it may not split.
            let limit = (MIN_EDGE_OVER_FIELD * field.at(p)).max(MIN_EDGE_OVER_SHORTEST * shortest);
            let too_close = tri
                .cavity_vertices()
                .any(|u| p.distance_squared(tri.point(u)) < limit * limit);
            if !encroaches && inside && !too_close {
                placed = Some(p);
                break;
            }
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
        if is_bad(tri, t) {
            stack.push(t);
        }
    }
    Ok(counts)
}

/// The triangle of `tri` holding `p`, by a walk from `start` that never
/// crosses a constrained edge (so the point is seen from the bad triangle
/// across no boundary); `None` when it leaves the domain or meets one.
fn locate_in_domain(tri: &mut Triangulation, p: DVec2, start: u32) -> Option<u32> {
    let mut t = start;
    let bound = 4 * tri.triangle_slots() + 64;
    'walk: for step in 0..bound {
        let tr = tri.triangle(t);
        let first = step % 3;
        for k in 0..3 {
            let i = (first + k) % 3;
            let a = tri.point(tr.v[(i + 1) % 3]);
            let b = tri.point(tr.v[(i + 2) % 3]);
            if orient2d(a, b, p) == Orientation::Clockwise {
                let nb = tr.n[i];
                if nb == NO_NEIGHBOR || tri.edge_flags(t, i) & CONSTRAINED != 0 {
                    return None;
                }
                t = nb;
                continue 'walk;
            }
        }
        // p is in the closed triangle t; a point on one of its vertices is
        // no candidate.
        return match tri.locate_from(p, t) {
            Location::Inside(u) | Location::OnEdge(u, _) => Some(u),
            _ => None,
        };
    }
    None
}
