//! The quality method's last refinement: Delaunay refinement by
//! off-centres (Üngör) until no triangle of the domain has a smallest
//! angle below the bar, except those that touch a boundary corner sharper
//! than [`super::cleanup::SHARP_CORNER_DEG`] or span its wedge (all three
//! corners on the two input edges that meet there: no mesh keeps the bar
//! in a narrow wedge).
//!
//! The bad triangles are taken worst first ([`BadQueue`]), and a bad
//! triangle's free corners are moved before any point goes in, each to its
//! star's max-min position ([`StarLift`]: no triangle at the bar falls
//! below it, so a move adds no work). The table the guarantee starts from
//! is already good, and a point inserted among near-equilateral triangles
//! makes a fan with angles near 30 degrees: above a bar of 30, points
//! alone ask for more points without end (at 34 degrees, 115 of 300
//! random nested geometries ran out of the budget, one of them from a
//! single triangle at 33.4 degrees; with the moves first, 6 of 300).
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
//! spacing field: the field sets the largest size, the angle may ask for
//! smaller triangles, down to [`MIN_EDGE_OVER_FIELD`] x the field (which
//! the feature size has already brought down where the geometry is smaller
//! than the spacing); a point also keeps [`MIN_EDGE_OVER_SHORTEST`] x the
//! refined triangle's shortest side from every node it connects to, so
//! that no refinement starts a cascade.
//!
//! An off-centre that would encroach a constrained segment (lie in its
//! diametral circle) or lie beyond one splits that segment instead
//! (Ruppert), when the segment is the domain's own: a ring edge no other
//! domain uses, or an embedded line inside the domain. The split point is
//! the midpoint, or, next to an input point, the point at a power of two
//! from it nearest the midpoint (concentric shells, so that two segments
//! meeting at a small angle do not split each other without end); on a
//! curved edge, the point of its B-spline at that fraction of the piece's
//! parameters, when the triangles on both sides stay counter-clockwise.
//! A segment whose pieces would be shorter than [`MIN_SPLIT_OVER_FIELD`]
//! x the field is not split. A domain does not split an interface segment
//! itself: a split of an interface is made on both sides, and the subset
//! guarantee forbids one domain deciding it for its neighbour alone. There,
//! and when no segment may be split, the circumcentre is tried under the
//! same rules (no encroachment, inside the cavity, not too close to a
//! node), then the centroid, but only when neither met a segment: beside
//! a segment that stays, the centroid's triangle on the shortest side is
//! thinner than the one it refines, the next thinner again, a cascade
//! down to the floor (nested stars case 71 at 33 degrees: 24,739
//! triangles with a side below 1/100 of their spacing, 1,369 left below
//! the bar; none now). Then the apex of the equilateral triangle on the
//! segment met is tried; a triangle whose every candidate is refused is
//! counted and left, and the interface segment its candidates met is noted
//! in [`SplitSegments::blocked`]: the interface passes
//! (`mesher::interfaces`) split the noted segments in both domains, at
//! the point [`split_fraction`] gives (the same rule as here, so both
//! sides find the same node), and run the guarantee again in each. The
//! splits are recorded in [`SplitSegments::added`] for the join, which
//! puts the new nodes into the boundary's edge lists.
//!
//! The work is bounded by a budget of new points and visits, whose end is
//! an error, never a silent stop; the node budget ends it as it ends every
//! stage (`budget_exhausted`).

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

use super::cleanup::SharpCorners;
use super::frontal::circumcenter;
use crate::boundary::bspline::BSpline;
use crate::boundary::{OwnSegments, SegmentNode};
use crate::error::MeshError;
use crate::predicates::{orient2d, Orientation};
use crate::shape::min_angle_deg;
use crate::smooth::StarLift;
use crate::spacing::FieldCursor;
use crate::triangulation::{
    Fan, Location, Triangulation, VertexKind, CONSTRAINED, NO_NEIGHBOR, NO_VERTEX,
};
use glam::DVec2;

/// Counts of the guarantee refinement.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct GuaranteeCounts {
    /// Points inserted (inside the domain and on its segments).
    pub inserted: usize,
    /// Of those, points that split a constrained segment.
    pub segment_splits: usize,
    /// Free nodes moved to their stars' max-min positions (a bad
    /// triangle's corners, before any point goes in).
    pub moves: usize,
    /// Bad triangles left because every candidate was refused.
    pub refused: usize,
    /// Triangles still below the bar at the end, not excused: every
    /// candidate for them was refused (a feature below the refinement
    /// floor, [`MIN_EDGE_OVER_FIELD`] x the field, or an interface segment
    /// the domain may not split itself: see [`SplitSegments::blocked`]).
    pub left: usize,
    /// True when the node budget (`max_nodes`) stopped the refinement (the
    /// run reports it, as every stage does).
    pub budget_exhausted: bool,
}

impl GuaranteeCounts {
    /// These counts followed by those of a later run on the same table:
    /// the insertions add up, the budget is exhausted when either run
    /// exhausted it, and what is left (refused, below the bar) is the later
    /// run's.
    pub fn then(self, later: GuaranteeCounts) -> GuaranteeCounts {
        GuaranteeCounts {
            inserted: self.inserted + later.inserted,
            segment_splits: self.segment_splits + later.segment_splits,
            moves: self.moves + later.moves,
            refused: later.refused,
            left: later.left,
            budget_exhausted: self.budget_exhausted || later.budget_exhausted,
        }
    }
}

/// A guarantee point keeps at least this times the field's spacing from
/// every node it connects to; below it a sliver of a domain is meshed, not
/// resolved, and what is left is counted. Sixteen times below the feature
/// size's own floor (1/64 of the spacing), because the field can be coarser
/// than the geometry asks for where a long background triangle passes a
/// fine corner that is not one of its own: on one random geometry the field
/// beside a hole's corner of spacing 7.5e-6 is 1e-3, sixty times what the
/// gradation allows, and a floor of 1/64 left three triangles there at 26
/// to 29 degrees; at 1/1024 none are left, and no shared case's mesh
/// changes (none comes near the floor).
pub const MIN_EDGE_OVER_FIELD: f64 = 1.0 / 1024.0;

/// ... and at least this times the shortest side of the triangle it
/// refines (an off-centre or a circumcentre is that far by construction; a
/// centroid of a sliver is not, and would start a cascade).
pub const MIN_EDGE_OVER_SHORTEST: f64 = 0.5;

/// A constrained segment is split only when its pieces keep at least this
/// times the field's spacing at the split point.
pub const MIN_SPLIT_OVER_FIELD: f64 = 1.0 / 64.0;

/// The guarantee refines up to at least this many degrees above the bar
/// (see [`margin_deg`]).
const BAR_MARGIN_DEG: f64 = 1e-6;

/// How far above the bar the guarantee refines triangle (a, b, c): the
/// change to the user's frame moves every node by up to `resolution`
/// (local units, `LocalFrame::resolution`: the rounding of the user's
/// coordinates, and the input points' exact coordinates, up to a cell of
/// the local grid from their local ones), so a small triangle's angles
/// move by up to a few times that over its shortest side, in radians.
fn margin_deg(a: DVec2, b: DVec2, c: DVec2, resolution: f64) -> f64 {
    let shortest = a.distance(b).min(b.distance(c)).min(c.distance(a));
    BAR_MARGIN_DEG
        .max((8.0 * resolution / shortest).to_degrees())
        .min(MAX_MARGIN_DEG)
}

/// ... and at most this many (a triangle a few cells small is below the
/// frame's resolution, see `predicates::LocalFrame`).
const MAX_MARGIN_DEG: f64 = 0.5;

/// How far, degrees, above the bar and its largest margin a triangle's
/// smallest angle must be, measured in plain floating point, for
/// [`ClearOfBar`] to pass it without the exact measure: far more than the
/// rounding of either measure, so both agree on every triangle it passes.
const CLEAR_SLACK_DEG: f64 = 0.01;

/// The cheap first test of a bad triangle: most triangles are far above
/// the bar, and the sine of the smallest angle (2A over the product of the
/// two longer sides, no arc tangent) shows it; only the others are measured
/// by [`min_angle_deg`].
struct ClearOfBar {
    /// The sine of the bar plus its largest margin and the slack; above 1
    /// (nothing passes) when that angle is not below 60 degrees, the most a
    /// smallest angle can be.
    sine: f64,
}

/// Below this (a fourth power of a length) the plain measure may have
/// lost precision to underflow, and [`ClearOfBar`] passes nothing.
const TINY: f64 = 1e-280;

impl ClearOfBar {
    fn new(bar_deg: f64) -> Self {
        let angle = bar_deg + MAX_MARGIN_DEG + CLEAR_SLACK_DEG;
        let sine = if angle.is_finite() && angle < 60.0 {
            angle.to_radians().sin()
        } else {
            2.0
        };
        Self { sine }
    }

    /// True when the smallest angle of (a, b, c) is certainly at least the
    /// bar plus its margin (false for a flat or non-finite triangle).
    fn holds(&self, a: DVec2, b: DVec2, c: DVec2) -> bool {
        let (ab, bc, ca) = (b - a, c - b, a - c);
        let twice_area = ab.perp_dot(-ca).abs();
        let (l0, l1, l2) = (
            ab.length_squared(),
            bc.length_squared(),
            ca.length_squared(),
        );
        // sin(smallest) = 2A / (product of the two longer sides): squared,
        // 4A^2 > sine^2 x (product of their squares).
        let shortest = l0.min(l1).min(l2);
        let others = l0 * l1 * l2 / shortest;
        others >= TINY && twice_area * twice_area > self.sine * self.sine * others
    }
}

/// New points the guarantee may add, per vertex the table has when it
/// starts, on top of [`EXTRA_POINTS`].
const POINTS_PER_VERTEX: usize = 1;

/// New points the guarantee may add in any case.
const EXTRA_POINTS: usize = 1024;

/// Node moves the guarantee may make per point it may add (each move
/// raises a star's smallest angle or its summed radius ratio, so they end
/// anyway; the bound makes it sure).
const MOVES_PER_POINT: usize = 4;

/// The guarantee's bad triangles, worst first: by smallest angle, the
/// lowest id among equals (deterministic). A point for the worst triangle
/// tends to mend its milder neighbours too, so this order adds fewer
/// points than a first-come one, and a triangle whose corners were just
/// moved comes back by its new angle. An entry whose slot has changed
/// since is judged again when it is popped.
#[derive(Default)]
struct BadQueue {
    heap: BinaryHeap<(Reverse<u64>, Reverse<u32>)>,
}

impl BadQueue {
    fn push(&mut self, tri: &Triangulation, t: u32) {
        let [a, b, c] = tri.corners(t);
        // A non-negative angle's bits order as the angle does.
        let angle = min_angle_deg(a, b, c);
        let key = if angle.is_finite() {
            angle.max(0.0)
        } else {
            0.0
        };
        self.heap.push((Reverse(key.to_bits()), Reverse(t)));
    }

    fn pop(&mut self) -> Option<u32> {
        self.heap.pop().map(|(_, Reverse(t))| t)
    }

    fn len(&self) -> usize {
        self.heap.len()
    }

    fn is_empty(&self) -> bool {
        self.heap.is_empty()
    }
}

/// Which constrained segments of a domain's table the guarantee may split,
/// and the vertices it put on them.
#[derive(Debug)]
pub struct SplitSegments<'a> {
    /// For each vertex of the table: its id in the boundary stage, or
    /// `NO_VERTEX` for a vertex the domain added (shorter than the table
    /// once vertices were added).
    pub global: &'a [u32],
    /// The segments that may be split, by the boundary stage's ids of their
    /// ends, lower first (a domain's own ring edges and embedded lines),
    /// with the curve of a curved one.
    pub splittable: &'a OwnSegments,
    /// The boundary's curves (local frame): a curved segment is split at a
    /// point of its curve.
    pub curves: &'a [BSpline],
    /// The vertices put on segments, in the order they were added.
    pub added: Vec<SegmentNode>,
    /// The segments the domain may not split (by the boundary stage's ids
    /// of their ends, lower first, sorted) that a point refused for a
    /// triangle left below the bar met: the interface passes
    /// (`mesher::interfaces`) split those on both sides.
    pub blocked: Vec<[u32; 2]>,
    /// Index into `added` by vertex.
    index: HashMap<u32, usize>,
}

impl<'a> SplitSegments<'a> {
    /// The segments `splittable` (boundary-stage ids, lower first) of a
    /// table whose vertices have the boundary-stage ids `global`.
    /// On these segments the vertices `known` lie already (an earlier
    /// run's splits): they start `added`.
    pub fn with_known(
        global: &'a [u32],
        splittable: &'a OwnSegments,
        curves: &'a [BSpline],
        known: Vec<SegmentNode>,
    ) -> Self {
        let index = known
            .iter()
            .enumerate()
            .map(|(k, s)| (s.vertex, k))
            .collect();
        Self {
            global,
            splittable,
            curves,
            added: known,
            blocked: Vec::new(),
            index,
        }
    }

    fn global_of(&self, v: u32) -> u32 {
        self.global.get(v as usize).copied().unwrap_or(NO_VERTEX)
    }

    /// The original segment (boundary-stage ends, lower first) the table's
    /// segment (x, y) is part of, when it may be split.
    fn segment_of(&self, x: u32, y: u32) -> Option<[u32; 2]> {
        self.original_of(x, y)
            .filter(|ends| self.splittable.contains_key(&(ends[0], ends[1])))
    }

    /// The original segment (boundary-stage ends, lower first) the table's
    /// constrained segment (x, y) is part of, whether or not it may be
    /// split (`None` for a segment the domain made itself).
    fn original_of(&self, x: u32, y: u32) -> Option<[u32; 2]> {
        for v in [x, y] {
            if let Some(&k) = self.index.get(&v) {
                return Some(self.added[k].ends);
            }
        }
        let (gx, gy) = (self.global_of(x), self.global_of(y));
        if gx == NO_VERTEX || gy == NO_VERTEX {
            return None;
        }
        Some([gx.min(gy), gx.max(gy)])
    }

    /// For a piece (x, y) of the curved segment `ends`: the curve and the
    /// parameters of x and y on it; `None` for a straight segment.
    fn curve_of(&self, ends: [u32; 2], x: u32, y: u32) -> Option<(&'a BSpline, f64, f64)> {
        let piece = (*self.splittable.get(&(ends[0], ends[1]))?)?;
        let curve = self.curves.get(piece.curve as usize)?;
        let parameter = |v: u32| match self.index.get(&v) {
            Some(&k) => self.added[k].parameter,
            None if self.global_of(v) == ends[0] => piece.parameters[0],
            None => piece.parameters[1],
        };
        Some((curve, parameter(x), parameter(y)))
    }
}

/// Refines the triangles of `tri` below `bar_deg` (see the module docs);
/// new points take their spacing from `field`; `segments` says which
/// constrained segments may be split, and collects the splits. `max_nodes`
/// bounds the vertex count. `bar_deg` = 0 does nothing.
pub fn guarantee(
    tri: &mut Triangulation,
    field: &mut FieldCursor<'_>,
    bar_deg: f64,
    max_nodes: usize,
    segments: &mut SplitSegments<'_>,
) -> Result<GuaranteeCounts, MeshError> {
    let mut counts = GuaranteeCounts::default();
    if bar_deg <= 0.0 {
        return Ok(counts);
    }
    let mut excuse = Excuses::new(tri);
    let clear = ClearOfBar::new(bar_deg);
    let resolution = field.field().resolution();
    let is_bad = |tri: &Triangulation, t: u32| -> bool {
        let [a, b, c] = tri.corners(t);
        tri.triangle(t).is_alive()
            && tri.domain(t) != 0
            && !clear.holds(a, b, c)
            && min_angle_deg(a, b, c) < bar_deg + margin_deg(a, b, c, resolution)
    };
    let mut queue = BadQueue::default();
    for t in tri.live_triangles() {
        if is_bad(tri, t) {
            queue.push(tri, t);
        }
    }
    if queue.is_empty() {
        return Ok(counts);
    }
    let max_new = POINTS_PER_VERTEX
        .saturating_mul(tri.vertex_count())
        .saturating_add(EXTRA_POINTS);
    let visit_bound = 8 * queue.len() + 8 * max_new + 16;
    let mut moves_left = MOVES_PER_POINT * max_new;
    let mut lift = StarLift::new(bar_deg);
    let mut fan = Fan::default();
    let mut touched: Vec<u32> = Vec::new();
    let mut visits = 0usize;
    let mut given_up: Vec<(u32, Option<(u32, u32)>)> = Vec::new();
    while let Some(t) = queue.pop() {
        visits += 1;
        if !is_bad(tri, t) || excuse.is_excused(tri, t) {
            continue;
        }
        // First the moves of the triangle's free corners, each to its
        // star's max-min position: a move takes no triangle at the bar
        // below it, so it adds no work, where a point would.
        let mut moved = false;
        for v in tri.triangle(t).v {
            if moves_left == 0 {
                break;
            }
            let Some(p) = lift.position(tri, v) else {
                continue;
            };
            moves_left -= 1;
            moved = true;
            counts.moves += 1;
            tri.set_position(v, p);
            touched.clear();
            tri.legalize_around(&[v], "quality guarantee", Some(&mut touched), 1)?;
            tri.fan_into(v, &mut fan);
            touched.extend_from_slice(&fan.triangles);
            touched.sort_unstable();
            touched.dedup();
            for &n in &touched {
                if n != t && is_bad(tri, n) {
                    queue.push(tri, n);
                }
            }
            if !is_bad(tri, t) {
                break;
            }
        }
        if moved {
            // Back in the queue (by its new smallest angle) when still
            // bad: its corners' next searches may find nothing, and then a
            // point goes in.
            if is_bad(tri, t) {
                queue.push(tri, t);
            }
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
        // The off-centre's triangle on (a, b) clears the bar by twice the
        // margin.
        let half_bar = (0.5
            * (bar_deg + 2.0 * margin_deg(corners[0], corners[1], corners[2], resolution)))
        .to_radians();
        let height = 0.5 * a.distance(b) / half_bar.tan();
        let off = if reach > height && reach > 0.0 {
            mid + towards * (height / reach)
        } else {
            center
        };
        let centroid = (corners[0] + corners[1] + corners[2]) / 3.0;
        let mut outcome = Outcome::Refused;
        let mut met = None;
        for (k, p) in [off, center, centroid].into_iter().enumerate() {
            // Not the centroid beside a segment that stays (see the module
            // docs): it lies nearer the shortest side than the apex does, so
            // its triangle there is thinner than the one it refines, and
            // the next such triangle thinner again.
            if k == 2 && met.is_some() {
                break;
            }
            match candidate(tri, field, segments, bar_deg, p, t, shortest) {
                Candidate::Accepted => {
                    outcome = Outcome::Insert(p);
                    break;
                }
                // The off-centre meets a segment: split it when the domain
                // may, and come back to the triangle.
                Candidate::Meets(x, y) => {
                    if k == 0 && split_segment(tri, field, segments, x, y)? {
                        outcome = Outcome::Split;
                        break;
                    }
                    met = met.or(Some((x, y)));
                }
                Candidate::Refused => {}
            }
        }
        // A segment that may not be split: the apex of the equilateral
        // triangle on it, on the domain's side (its left).
        if let (Outcome::Refused, Some((x, y))) = (&outcome, met) {
            let (px, py) = (tri.point(x), tri.point(y));
            let apex = 0.5 * (px + py) + (py - px).perp() * (0.5 * 3f64.sqrt());
            if let Candidate::Accepted = candidate(tri, field, segments, bar_deg, apex, t, shortest)
            {
                outcome = Outcome::Insert(apex);
            }
        }
        match outcome {
            Outcome::Insert(p) => {
                let spacing = field.at(p);
                let v = tri.push_vertex(p, spacing, VertexKind::Interior);
                tri.commit_cavity(v);
                counts.inserted += 1;
            }
            Outcome::Split => {
                counts.inserted += 1;
                counts.segment_splits += 1;
            }
            Outcome::Refused => {
                counts.refused += 1;
                given_up.push((t, met));
                continue;
            }
        }
        touched.clear();
        touched.extend_from_slice(tri.new_triangles());
        for &n in &touched {
            if is_bad(tri, n) {
                queue.push(tri, n);
            }
        }
        if is_bad(tri, t) {
            queue.push(tri, t);
        }
    }
    // What is left below the bar (later insertions may have fixed or
    // removed a triangle given up on), said in the report, never silent.
    // The segments the domain may not split that their refusals met go to
    // `blocked`.
    given_up.sort_unstable();
    given_up.dedup();
    let mut blocked = Vec::new();
    let mut last = None;
    for (t, met) in given_up {
        if is_bad(tri, t) && !excuse.is_excused(tri, t) {
            if last != Some(t) {
                counts.left += 1;
                last = Some(t);
            }
            if let Some((x, y)) = met {
                if segments.segment_of(x, y).is_none() {
                    blocked.extend(segments.original_of(x, y));
                }
            }
        }
    }
    blocked.sort_unstable();
    blocked.dedup();
    segments.blocked = blocked;
    Ok(counts)
}

/// The triangles of `tri`'s domain below `bar_deg` that the guarantee
/// does not excuse: after the last flips (in the user's frame, where
/// rounding may tip a tie of four cocircular nodes the other way and move
/// a small angle off a sharp corner), what the report must say is left.
pub fn left_below_bar(tri: &Triangulation, bar_deg: f64) -> usize {
    if bar_deg <= 0.0 {
        return 0;
    }
    let clear = ClearOfBar::new(bar_deg);
    let mut excuse = Excuses::new(tri);
    tri.live_triangles()
        .filter(|&t| {
            let [a, b, c] = tri.corners(t);
            tri.domain(t) != 0
                && !clear.holds(a, b, c)
                && min_angle_deg(a, b, c) < bar_deg
                && !excuse.is_excused(tri, t)
        })
        .count()
}

/// What became of a bad triangle.
enum Outcome {
    /// A point goes into it (its cavity is prepared).
    Insert(DVec2),
    /// A segment it would encroach was split.
    Split,
    /// Every candidate was refused.
    Refused,
}

/// The verdict on one candidate point.
enum Candidate {
    /// It may be inserted: its cavity is the one prepared last.
    Accepted,
    /// It lies beyond the constrained segment (x, y), or in its diametral
    /// circle.
    Meets(u32, u32),
    /// Refused for another reason.
    Refused,
}

/// Whether `p`, a candidate for the bad triangle `t` whose shortest side is
/// `shortest` long, may be inserted (see the module docs).
fn candidate(
    tri: &mut Triangulation,
    field: &mut FieldCursor<'_>,
    segments: &SplitSegments<'_>,
    bar_deg: f64,
    p: DVec2,
    t: u32,
    shortest: f64,
) -> Candidate {
    if !p.is_finite() {
        return Candidate::Refused;
    }
    let u = match locate_in_domain(tri, p, t) {
        Ok(u) => u,
        Err(Some((x, y))) => return Candidate::Meets(x, y),
        Err(None) => return Candidate::Refused,
    };
    if !tri.prepare_cavity(p, u) || tri.cavity_splits_constrained() {
        return Candidate::Refused;
    }
    // The point must stay out of every constrained segment's diametral
    // circle and strictly inside its cavity's boundary. A segment the
    // domain may not split is encroached only when the triangle the point
    // would make on it is below the bar.
    let encroached = tri.cavity_edges().find(|&(x, y, flags)| {
        flags & CONSTRAINED != 0 && {
            let (px, py) = (tri.point(x), tri.point(y));
            (px - p).dot(py - p) <= 0.0
                && (segments.segment_of(x, y).is_some() || min_angle_deg(px, py, p) < bar_deg)
        }
    });
    if let Some((x, y, _)) = encroached {
        return Candidate::Meets(x, y);
    }
    let inside = tri
        .cavity_edges()
        .all(|(x, y, _)| orient2d(tri.point(x), tri.point(y), p) == Orientation::CounterClockwise);
    // Nearer than this a point would start a cascade (an off-centre or a
    // circumcentre is this far from the nodes by construction; a centroid
    // of a sliver is not), or refine below what the field, the feature size
    // included, asks for.
    let limit = (MIN_EDGE_OVER_FIELD * field.at(p)).max(MIN_EDGE_OVER_SHORTEST * shortest);
    let too_close = tri
        .cavity_vertices()
        .any(|u| p.distance_squared(tri.point(u)) < limit * limit);
    if inside && !too_close {
        Candidate::Accepted
    } else {
        Candidate::Refused
    }
}

/// Splits the constrained segment (x, y) of `tri` when `segments` allows it
/// and it is long enough (see the module docs); true when it was split.
fn split_segment(
    tri: &mut Triangulation,
    field: &mut FieldCursor<'_>,
    segments: &mut SplitSegments<'_>,
    x: u32,
    y: u32,
) -> Result<bool, MeshError> {
    let Some(ends) = segments.segment_of(x, y) else {
        return Ok(false);
    };
    let (px, py) = (tri.point(x), tri.point(y));
    let len = px.distance(py);
    if !(len.is_finite() && len > 0.0) {
        return Ok(false);
    }
    let fraction = split_fraction(tri, x, y);
    // On a curve, the point at that fraction of the parameters, on the
    // curve (the pieces then follow the curve more closely than the chord).
    let curve = segments.curve_of(ends, x, y);
    let (p, parameter) = match curve {
        Some((spline, ux, uy)) => {
            let u = ux + (uy - ux) * fraction;
            (spline.point(u), u)
        }
        None => (px + (py - px) * fraction, f64::NAN),
    };
    let piece = p.distance(px).min(p.distance(py));
    if !p.is_finite() || piece < MIN_SPLIT_OVER_FIELD * field.at(p) || p == px || p == py {
        return Ok(false);
    }
    let Some((t, i)) = tri.side_for_split(x, y, p) else {
        return Ok(false);
    };
    let at_of = |v: u32, segments: &SplitSegments<'_>| -> f64 {
        match segments.index.get(&v) {
            Some(&k) => segments.added[k].at,
            None if segments.global_of(v) == ends[0] => 0.0,
            None => 1.0,
        }
    };
    let (at_x, at_y) = (at_of(x, segments), at_of(y, segments));
    let v = split_side_at(tri, t, i, p, field.at(p))?;
    segments.index.insert(v, segments.added.len());
    segments.added.push(SegmentNode {
        vertex: v,
        ends,
        at: at_x + (at_y - at_x) * fraction,
        parameter,
    });
    Ok(true)
}

/// Where the constrained segment (x, y) of `tri` is split, as the fraction
/// of it from x: the midpoint, or, when exactly one end is an input point,
/// the point at the power of two nearest half the length from that end
/// (concentric shells). It depends on the segment alone, so both domains
/// of an interface find the same point.
pub fn split_fraction(tri: &Triangulation, x: u32, y: u32) -> f64 {
    let len = tri.point(x).distance(tri.point(y));
    let (x_input, y_input) = (
        tri.kind(x) == VertexKind::Input,
        tri.kind(y) == VertexKind::Input,
    );
    if x_input != y_input && len.is_finite() && len > 0.0 {
        let d = power_of_two_near(0.5 * len) / len;
        if x_input {
            d
        } else {
            1.0 - d
        }
    } else {
        0.5
    }
}

/// Splits side `i` of triangle `t` (from [`Triangulation::side_for_split`])
/// at a new boundary vertex at `p` with `spacing`, the flips after it made;
/// the new vertex.
pub fn split_side_at(
    tri: &mut Triangulation,
    t: u32,
    i: usize,
    p: DVec2,
    spacing: f64,
) -> Result<u32, MeshError> {
    let v = tri.push_vertex(p, spacing, VertexKind::Boundary);
    tri.split_side(v, t, i)
        .map_err(|e| MeshError::LimitReached {
            stage: "quality guarantee",
            detail: format!("a segment split did not settle: {e:?}"),
        })?;
    Ok(v)
}

/// The power of two nearest `x` (> 0) on a logarithmic scale, exactly.
fn power_of_two_near(x: f64) -> f64 {
    let below = f64::from_bits(x.to_bits() & 0xfff0_0000_0000_0000);
    if x >= below * std::f64::consts::SQRT_2 {
        2.0 * below
    } else {
        below
    }
}

/// Which bad triangles are excused: those touching a sharp corner, and
/// those spanning its wedge (every corner on the two input edges that meet
/// there: the corner itself, a point of those edges, or their far ends).
struct Excuses {
    sharp: SharpCorners,
    /// For a vertex on an input edge (not an input point): the input points
    /// at the two ends of its chain of constrained edges; `UNKNOWN` until
    /// asked.
    ends: Vec<[u32; 2]>,
    fan: Fan,
}

const UNKNOWN: u32 = u32::MAX - 1;

impl Excuses {
    fn new(tri: &Triangulation) -> Self {
        Self {
            sharp: SharpCorners::new(tri),
            ends: Vec::new(),
            fan: Fan::default(),
        }
    }

    fn is_excused(&mut self, tri: &Triangulation, t: u32) -> bool {
        let v = tri.triangle(t).v;
        if v.iter().any(|&u| self.sharp.is(tri, u)) {
            return true;
        }
        if v.iter().any(|&u| tri.kind(u) == VertexKind::Interior) {
            return false;
        }
        let mut corners: Vec<u32> = Vec::with_capacity(6);
        for &u in &v {
            if tri.kind(u) != VertexKind::Input {
                corners.extend(
                    self.chain_ends(tri, u)
                        .into_iter()
                        .filter(|&c| c != NO_VERTEX),
                );
            }
        }
        corners.sort_unstable();
        corners.dedup();
        corners
            .into_iter()
            .any(|c| self.sharp.is(tri, c) && v.iter().all(|&u| self.on_edges_at(tri, u, c)))
    }

    /// True when `u` lies on one of the input edges that end at `c`.
    fn on_edges_at(&mut self, tri: &Triangulation, u: u32, c: u32) -> bool {
        if tri.kind(u) != VertexKind::Input {
            return self.chain_ends(tri, u).contains(&c);
        }
        if u == c {
            return true;
        }
        // An input point: is c at the other end of one of its chains?
        for w in constrained_neighbours(tri, u, &mut self.fan) {
            if w == c || (tri.kind(w) != VertexKind::Input && self.chain_ends(tri, w).contains(&c))
            {
                return true;
            }
        }
        false
    }

    /// The input points at the ends of the chain of constrained edges
    /// through `u` (`NO_VERTEX` where the chain branches or is cut).
    fn chain_ends(&mut self, tri: &Triangulation, u: u32) -> [u32; 2] {
        if self.ends.len() < tri.vertex_count() {
            self.ends.resize(tri.vertex_count(), [UNKNOWN; 2]);
        }
        if self.ends[u as usize][0] != UNKNOWN {
            return self.ends[u as usize];
        }
        let first = constrained_neighbours(tri, u, &mut self.fan);
        let mut ends = [NO_VERTEX; 2];
        let mut visited = vec![u];
        if first.len() == 2 {
            for (k, &start) in first.iter().enumerate() {
                let (mut prev, mut cur) = (u, start);
                for _ in 0..tri.vertex_count() {
                    if tri.kind(cur) == VertexKind::Input {
                        ends[k] = cur;
                        break;
                    }
                    let next = constrained_neighbours(tri, cur, &mut self.fan);
                    if next.len() != 2 {
                        break;
                    }
                    visited.push(cur);
                    let step = if next[0] == prev { next[1] } else { next[0] };
                    (prev, cur) = (cur, step);
                }
            }
        }
        for w in visited {
            self.ends[w as usize] = ends;
        }
        ends
    }
}

/// The vertices joined to `v` by a constrained edge or an edge of the
/// table's boundary, in fan order, each once.
fn constrained_neighbours(tri: &Triangulation, v: u32, fan: &mut Fan) -> Vec<u32> {
    tri.fan_into(v, fan);
    let mut out: Vec<u32> = Vec::with_capacity(2);
    for &t in &fan.triangles {
        let tr = tri.triangle(t);
        let Some(k) = tr.index_of(v) else { continue };
        for (side, other) in [
            ((k + 1) % 3, tr.v[(k + 2) % 3]),
            ((k + 2) % 3, tr.v[(k + 1) % 3]),
        ] {
            if (tri.edge_flags(t, side) & CONSTRAINED != 0 || tr.n[side] == NO_NEIGHBOR)
                && !out.contains(&other)
            {
                out.push(other);
            }
        }
    }
    out
}

/// Most triangles a candidate's walk crosses: an off-centre lies within a
/// few triangles of the one it refines; the circumcentre of a sliver may
/// lie far along it, and is refused rather than walked to (a walk per
/// visit across the whole domain would make the guarantee quadratic).
const MAX_WALK: usize = 256;

/// The triangle of `tri` holding `p`, by a walk from `start` that never
/// crosses a constrained edge (so the point is seen from the bad triangle
/// across no boundary); the constrained edge met (as its two vertices) when
/// it would cross one, `None` when it leaves the table otherwise, the
/// point is on a vertex or the walk is longer than [`MAX_WALK`].
fn locate_in_domain(
    tri: &mut Triangulation,
    p: DVec2,
    start: u32,
) -> Result<u32, Option<(u32, u32)>> {
    let mut t = start;
    let bound = (4 * tri.triangle_slots() + 64).min(MAX_WALK);
    'walk: for step in 0..bound {
        let tr = tri.triangle(t);
        let first = step % 3;
        for k in 0..3 {
            let i = (first + k) % 3;
            let a = tri.point(tr.v[(i + 1) % 3]);
            let b = tri.point(tr.v[(i + 2) % 3]);
            if orient2d(a, b, p) == Orientation::Clockwise {
                let nb = tr.n[i];
                if tri.edge_flags(t, i) & CONSTRAINED != 0 {
                    return Err(Some((tr.v[(i + 1) % 3], tr.v[(i + 2) % 3])));
                }
                if nb == NO_NEIGHBOR {
                    return Err(None);
                }
                t = nb;
                continue 'walk;
            }
        }
        // p is in the closed triangle t; a point on one of its vertices is
        // no candidate.
        return match tri.locate_from(p, t) {
            Location::Inside(u) | Location::OnEdge(u, _) => Ok(u),
            _ => Err(None),
        };
    }
    Err(None)
}
