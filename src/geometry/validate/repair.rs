//! Repairs of the topology users draw, decided exactly before the rules are
//! checked, and reported:
//!
//! - a point lying inside an embedded segment or a ring edge that does not
//!   list it (a well on a river or on a boundary, a tributary or a river
//!   ending on a river or a boundary, a ring point of one domain inside
//!   another domain's edge: a T-junction) splits the segment or edge there;
//!   a ring edge is split in every ring that holds it, so both sides of a
//!   shared edge stay the same list of points;
//! - an embedded segment that crosses another line's segment or a ring edge
//!   at a point inside both gets a new node at the crossing, in both;
//! - the pieces of an embedded line outside every domain are dropped.
//!
//! Which point lies on which segment, and which segments cross, is decided
//! by exact `orient2d` on the input coordinates (times a power of two, see
//! [`Checker`]); input points keep their coordinates. Only a crossing
//! node is computed, rounded to the nearest `f64` in each coordinate: it is
//! then a point of both segments, which therefore bend by at most a rounding
//! error there, and the search runs again on the repaired geometry (at most
//! [`MAX_ROUNDS`] times), so that a bend that meets something else is
//! repaired or, if the rounds run out, reported by the rules. What the
//! repairs leave (two rings crossing, a ring touching itself, edges running
//! along each other) is refused by the rules.
//!
//! Every search is one sweep over the boxes of all segments and points
//! ([`overlapping_boxes`]), as the crossing rule's, never a loop over all
//! pairs.

use super::exact::{bounding_box, ring_is_ccw, Checker};
use super::rules::{strictly_in_some_domain, Probe};
use super::sweep::overlapping_boxes;
use super::CcwRing;
use crate::geometry::{
    ClippedPiece, CrossingPlace, Geometry, GeometryError, InputPoint, LineCrossing, LineSplit,
    RingSplit,
};
use crate::predicates::{unit_scale, Orientation};
use glam::DVec2;
use std::collections::HashMap;
use std::ops::ControlFlow;

/// Rounds of search and repair. One round repairs what the user drew; a
/// second one can only be needed where a rounded crossing node makes its
/// bent segments meet something new, which takes features within a rounding
/// error of the crossing.
pub(super) const MAX_ROUNDS: usize = 4;

/// What the repairs did.
#[derive(Debug, Default)]
pub(super) struct Repairs {
    pub(super) line_splits: Vec<LineSplit>,
    pub(super) ring_splits: Vec<RingSplit>,
    pub(super) crossings: Vec<LineCrossing>,
    pub(super) clipped_pieces: Vec<ClippedPiece>,
}

/// A segment that a repair splits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum Target {
    /// A geometric ring edge (index into [`Found::ring_edges`]).
    Ring(usize),
    /// Segment `segment` of embedded line `line`.
    Line { line: usize, segment: usize },
}

/// One geometric ring edge (every ring that holds it).
struct RingEdge {
    /// End points, lower index first.
    a: u32,
    b: u32,
    /// The first use, as the user numbers it: (domain id, ring, edge).
    first_use: (i32, usize, usize),
    /// Curved (then on both sides, or the rules refuse it).
    curved: bool,
    /// Global ring numbers (domain by domain) of the rings holding it.
    holders: Vec<usize>,
}

/// What one search found.
struct Found {
    ring_edges: Vec<RingEdge>,
    edge_of_pair: HashMap<(u32, u32), usize>,
    /// (segment, point inside it).
    splits: Vec<(Target, u32)>,
    /// (embedded segment, what it crosses).
    crossings: Vec<(Target, Target)>,
}

/// Points referenced by rings or embedded features.
fn used_points(g: &Geometry) -> Vec<bool> {
    let mut used = vec![false; g.points.len()];
    let ring_points = g
        .domains
        .iter()
        .flat_map(|d| &d.rings)
        .flat_map(|r| &r.points);
    let embedded = g
        .embedded
        .points
        .iter()
        .chain(g.embedded.lines.iter().flatten());
    for &i in ring_points.chain(embedded) {
        used[i as usize] = true;
    }
    used
}

fn checker_of<'a>(g: &'a Geometry, used: &[bool]) -> Checker<'a> {
    let largest = g
        .points
        .iter()
        .zip(used)
        .filter(|(_, &u)| u)
        .fold(0.0f64, |m, (p, _)| m.max(p.x.abs()).max(p.y.abs()));
    Checker {
        geometry: g,
        scale: unit_scale(largest),
        frame: None,
    }
}

/// Repairs `g` (structure and point values already checked). Returns the
/// repaired geometry, or `None` when there was nothing to repair, and what
/// was done.
pub(super) fn repair(g: &Geometry) -> Result<(Option<Geometry>, Repairs), GeometryError> {
    let mut repairs = Repairs::default();
    let mut current: Option<Geometry> = None;
    let mut converged = false;
    for round in 0..=MAX_ROUNDS {
        let geometry = current.as_ref().unwrap_or(g);
        let used = used_points(geometry);
        let checker = checker_of(geometry, &used);
        let found = find(&checker, &used);
        if found.splits.is_empty() && found.crossings.is_empty() {
            converged = true;
            break;
        }
        if round == MAX_ROUNDS {
            break;
        }
        refuse_crossed_curves(&found)?;
        let next = apply(&checker, &used, found, &mut repairs);
        current = Some(next);
    }
    if converged {
        let geometry = current.as_ref().unwrap_or(g);
        if let Some(clipped) = clip(geometry, &mut repairs.clipped_pieces) {
            // Crossings and line splits in the dropped pieces are gone with
            // them.
            let mut on_line = vec![false; clipped.points.len()];
            for &p in clipped.embedded.lines.iter().flatten() {
                on_line[p as usize] = true;
            }
            repairs.crossings.retain(|c| on_line[c.point as usize]);
            repairs.line_splits.retain(|s| on_line[s.point as usize]);
            current = Some(clipped);
        }
    }
    Ok((current, repairs))
}

/// A line crossing a curved ring edge is refused: the crossing is computed
/// with the edge's chord, and a node there, made a data point of the curve,
/// would pull the curve onto its chord. (A point given exactly on a curved
/// edge's chord, by contrast, is the user's own: it becomes a data point of
/// the curve, in every ring holding the edge.)
fn refuse_crossed_curves(found: &Found) -> Result<(), GeometryError> {
    for &(line, other) in &found.crossings {
        if let (Target::Line { line, segment }, Target::Ring(e)) = (line, other) {
            let edge = &found.ring_edges[e];
            if edge.curved {
                let (domain, ring, k) = edge.first_use;
                return Err(GeometryError::LineCrossesCurve {
                    line,
                    segment,
                    domain,
                    ring,
                    edge: k,
                });
            }
        }
    }
    Ok(())
}

/// One search: every point strictly inside a segment that does not list
/// it, and every embedded segment crossing another line's segment or a ring
/// edge at a point inside both.
fn find(checker: &Checker, used: &[bool]) -> Found {
    let g = checker.geometry;
    let mut ring_edges: Vec<RingEdge> = Vec::new();
    let mut edge_of_pair: HashMap<(u32, u32), usize> = HashMap::new();
    let mut rings_of_point: Vec<Vec<usize>> = vec![Vec::new(); g.points.len()];
    let mut global_ring = 0;
    for domain in &g.domains {
        for (r, ring) in domain.rings.iter().enumerate() {
            let n = ring.points.len();
            for k in 0..n {
                let (p, q) = (ring.points[k], ring.points[(k + 1) % n]);
                rings_of_point[p as usize].push(global_ring);
                let key = (p.min(q), p.max(q));
                let e = *edge_of_pair.entry(key).or_insert_with(|| {
                    ring_edges.push(RingEdge {
                        a: key.0,
                        b: key.1,
                        first_use: (domain.id, r, k),
                        curved: ring.curved.get(k).copied().unwrap_or(false),
                        holders: Vec::new(),
                    });
                    ring_edges.len() - 1
                });
                ring_edges[e].holders.push(global_ring);
            }
            global_ring += 1;
        }
    }
    let mut lines_of_point: Vec<Vec<usize>> = vec![Vec::new(); g.points.len()];
    for (line, points) in g.embedded.lines.iter().enumerate() {
        for &p in points {
            lines_of_point[p as usize].push(line);
        }
    }

    #[derive(Clone, Copy)]
    enum Item {
        Segment(Target, u32, u32),
        Point(u32),
    }
    let mut items: Vec<Item> = ring_edges
        .iter()
        .enumerate()
        .map(|(e, edge)| Item::Segment(Target::Ring(e), edge.a, edge.b))
        .collect();
    for (line, points) in g.embedded.lines.iter().enumerate() {
        for (segment, pair) in points.windows(2).enumerate() {
            items.push(Item::Segment(
                Target::Line { line, segment },
                pair[0],
                pair[1],
            ));
        }
    }
    items.extend(
        (0..used.len() as u32)
            .filter(|&p| used[p as usize])
            .map(Item::Point),
    );
    let boxes: Vec<(DVec2, DVec2)> = items
        .iter()
        .map(|item| match *item {
            Item::Segment(_, p, q) => {
                let (a, b) = (checker.at(p), checker.at(q));
                (a.min(b), a.max(b))
            }
            Item::Point(p) => (checker.at(p), checker.at(p)),
        })
        .collect();

    let mut splits = Vec::new();
    let mut crossings = Vec::new();
    let point_on = |target: Target, a: u32, b: u32, p: u32| -> bool {
        if p == a || p == b || checker.orient(a, b, p) != Orientation::Collinear {
            return false;
        }
        let (pa, pb, q) = (checker.at(a), checker.at(b), checker.at(p));
        let (lo, hi) = (pa.min(pb), pa.max(pb));
        let inside = if lo.x < hi.x {
            lo.x < q.x && q.x < hi.x
        } else {
            lo.y < q.y && q.y < hi.y
        };
        // A point of the segment's own ring (or line) on it is that ring
        // touching itself: the rules refuse it.
        inside
            && match target {
                Target::Ring(e) => !ring_edges[e]
                    .holders
                    .iter()
                    .any(|r| rings_of_point[p as usize].contains(r)),
                Target::Line { line, .. } => !lines_of_point[p as usize].contains(&line),
            }
    };
    let proper_crossing = |a: u32, b: u32, c: u32, d: u32| -> bool {
        let apart = |x: Orientation, y: Orientation| {
            x != Orientation::Collinear && y != Orientation::Collinear && x != y
        };
        apart(checker.orient(a, b, c), checker.orient(a, b, d))
            && apart(checker.orient(c, d, a), checker.orient(c, d, b))
    };
    let _ = overlapping_boxes::<()>(&boxes, |i, j| {
        match (items[i], items[j]) {
            (Item::Point(_), Item::Point(_)) => {}
            (Item::Segment(target, a, b), Item::Point(p))
            | (Item::Point(p), Item::Segment(target, a, b)) => {
                if point_on(target, a, b, p) {
                    splits.push((target, p));
                }
            }
            (Item::Segment(s, a, b), Item::Segment(t, c, d)) => {
                let shared = a == c || a == d || b == c || b == d;
                let (s, t) = match (s, t) {
                    (Target::Ring(_), Target::Ring(_)) => return ControlFlow::Continue(()),
                    (Target::Line { line: l, .. }, Target::Line { line: m, .. }) if l == m => {
                        return ControlFlow::Continue(())
                    }
                    (Target::Ring(_), line) => (line, s),
                    _ => (s, t),
                };
                if !shared && proper_crossing(a, b, c, d) {
                    crossings.push((s, t));
                }
            }
        }
        ControlFlow::Continue(())
    });
    splits.sort_unstable();
    splits.dedup();
    crossings.sort_unstable();
    crossings.dedup();
    Found {
        ring_edges,
        edge_of_pair,
        splits,
        crossings,
    }
}

/// The repaired geometry: new crossing nodes appended, segments split.
fn apply(checker: &Checker, used: &[bool], found: Found, repairs: &mut Repairs) -> Geometry {
    let g = checker.geometry;
    let mut out = g.clone();
    let ends = |target: Target| -> (u32, u32) {
        match target {
            Target::Ring(e) => (found.ring_edges[e].a, found.ring_edges[e].b),
            Target::Line { line, segment } => (
                g.embedded.lines[line][segment],
                g.embedded.lines[line][segment + 1],
            ),
        }
    };
    let place = |target: Target| -> CrossingPlace {
        match target {
            Target::Ring(e) => {
                let (domain, ring, edge) = found.ring_edges[e].first_use;
                CrossingPlace::RingEdge { domain, ring, edge }
            }
            Target::Line { line, segment } => CrossingPlace::LineSegment { line, segment },
        }
    };
    let mut split_at: HashMap<Target, Vec<u32>> = HashMap::new();
    for &(target, p) in &found.splits {
        split_at.entry(target).or_default().push(p);
    }
    if !found.crossings.is_empty() {
        let mut snap = Snap::new(g, used);
        let exactly_on: std::collections::HashSet<(Target, u32)> =
            found.splits.iter().copied().collect();
        for &(line, other) in &found.crossings {
            let ((a, b), (c, d)) = (ends(line), ends(other));
            let (node, spacing) = crossing_node(checker, a, b, c, d);
            let x = node.x / checker.scale;
            let y = node.y / checker.scale;
            let point = match snap.near(&out.points, x, y) {
                Some(point) => point,
                None => {
                    out.points.push(InputPoint { x, y, spacing });
                    let point = (out.points.len() - 1) as u32;
                    snap.insert(point, x, y);
                    point
                }
            };
            for (target, (p, q)) in [(line, (a, b)), (other, (c, d))] {
                if point != p && point != q {
                    split_at.entry(target).or_default().push(point);
                }
            }
            if exactly_on.contains(&(line, point)) && exactly_on.contains(&(other, point)) {
                // They cross at a point of the input lying exactly on both
                // (a river through a T-junction): split there, no node made.
                continue;
            }
            repairs.crossings.push(LineCrossing {
                point,
                x: out.points[point as usize].x,
                y: out.points[point as usize].y,
                line: place(line),
                other: place(other),
            });
        }
    }
    let all_points = std::mem::take(&mut out.points);
    // The points inside a -> b, in order from a.
    let ordered = |target: Target, a: u32, b: u32| -> Vec<u32> {
        let mut inside = split_at.get(&target).cloned().unwrap_or_default();
        let ordered_key = |p: u32| along(checker.scale, &all_points, a, b, p);
        inside.sort_by(|&p, &q| ordered_key(p).total_cmp(&ordered_key(q)).then(p.cmp(&q)));
        inside.dedup();
        inside
    };
    for &(target, point) in &found.splits {
        let (a, b) = ends(target);
        match target {
            Target::Ring(_) => repairs.ring_splits.push(RingSplit { a, b, point }),
            Target::Line { line, .. } => repairs.line_splits.push(LineSplit {
                line: line as u32,
                from: a,
                to: b,
                point,
            }),
        }
    }
    for (domain, new_domain) in g.domains.iter().zip(&mut out.domains) {
        for (ring, new_ring) in domain.rings.iter().zip(&mut new_domain.rings) {
            let n = ring.points.len();
            let mut points = Vec::with_capacity(n);
            let mut curved = Vec::with_capacity(ring.curved.len());
            for k in 0..n {
                let (a, b) = (ring.points[k], ring.points[(k + 1) % n]);
                let e = found.edge_of_pair[&(a.min(b), a.max(b))];
                let inside = ordered(Target::Ring(e), a, b);
                points.push(a);
                points.extend_from_slice(&inside);
                if let Some(&flag) = ring.curved.get(k) {
                    // A split curved edge: the new point is a data point of
                    // the curve (both sides of a shared edge alike).
                    curved.extend(std::iter::repeat_n(flag, inside.len() + 1));
                }
            }
            new_ring.points = points;
            new_ring.curved = curved;
        }
    }
    for (line, (points, new_points)) in g
        .embedded
        .lines
        .iter()
        .zip(&mut out.embedded.lines)
        .enumerate()
    {
        let mut result = Vec::with_capacity(points.len());
        for (segment, pair) in points.windows(2).enumerate() {
            result.push(pair[0]);
            result.extend(ordered(Target::Line { line, segment }, pair[0], pair[1]));
        }
        result.extend(points.last().copied());
        *new_points = result;
    }
    out.points = all_points;
    out
}

/// Crossing nodes closer than this, relative to the larger side of the
/// bounding box, to a point already there (an input point or another
/// crossing node) are that point: nearly concurrent lines meet at one node
/// instead of at a cluster of nodes a rounding error apart, whose tiny
/// segments would cross again or run along each other. It is far above the
/// rounding error of a crossing (about 2^-52) and far below the frame's
/// resolution (2^-48 would refuse the cluster as below resolution): 2^-40.
const SNAP: f64 = 1.0 / (1u64 << 40) as f64;

/// The points a crossing node snaps to, on a grid of cells [`SNAP`] wide.
struct Snap {
    origin: DVec2,
    cell: f64,
    points: HashMap<(i64, i64), Vec<u32>>,
}

impl Snap {
    fn new(g: &Geometry, used: &[bool]) -> Self {
        let mut lo = DVec2::splat(f64::INFINITY);
        let mut hi = DVec2::splat(f64::NEG_INFINITY);
        for (p, _) in g.points.iter().zip(used).filter(|(_, &u)| u) {
            lo = lo.min(DVec2::new(p.x, p.y));
            hi = hi.max(DVec2::new(p.x, p.y));
        }
        let mut snap = Snap {
            origin: lo,
            cell: ((hi - lo).max_element() * SNAP).max(f64::MIN_POSITIVE),
            points: HashMap::new(),
        };
        for (i, p) in g.points.iter().enumerate() {
            if used[i] {
                snap.insert(i as u32, p.x, p.y);
            }
        }
        snap
    }

    fn key(&self, x: f64, y: f64) -> (i64, i64) {
        (
            ((x - self.origin.x) / self.cell).floor() as i64,
            ((y - self.origin.y) / self.cell).floor() as i64,
        )
    }

    fn insert(&mut self, point: u32, x: f64, y: f64) {
        let key = self.key(x, y);
        self.points.entry(key).or_default().push(point);
    }

    /// The point within one cell width of (x, y) in both coordinates,
    /// nearest first (then the lowest index), if any.
    fn near(&self, points: &[InputPoint], x: f64, y: f64) -> Option<u32> {
        let (kx, ky) = self.key(x, y);
        let mut best: Option<(f64, u32)> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for &p in self.points.get(&(kx + dx, ky + dy)).into_iter().flatten() {
                    let q = &points[p as usize];
                    let distance = (q.x - x).abs().max((q.y - y).abs());
                    if distance <= self.cell && best.is_none_or(|(d, b)| (distance, p) < (d, b)) {
                        best = Some((distance, p));
                    }
                }
            }
        }
        best.map(|(_, p)| p)
    }
}

/// Where point `p` lies along the segment `a -> b`, on the segment's
/// longer axis, in coordinates times `scale`: the exact order of points on
/// the segment, and of crossing nodes within a rounding error of it.
fn along(scale: f64, points: &[InputPoint], a: u32, b: u32, p: u32) -> f64 {
    let at = |i: u32| {
        let q = &points[i as usize];
        DVec2::new(q.x * scale, q.y * scale)
    };
    let (pa, pb, q) = (at(a), at(b), at(p));
    let d = pb - pa;
    if d.x.abs() >= d.y.abs() {
        (q.x - pa.x) * d.x.signum()
    } else {
        (q.y - pa.y) * d.y.signum()
    }
}

/// The crossing of segments a-b and c-d (crossing properly), in the
/// checker's scaled coordinates and rounded there, kept inside both boxes;
/// and the smaller of the two spacings interpolated there.
fn crossing_node(checker: &Checker, a: u32, b: u32, c: u32, d: u32) -> (DVec2, f64) {
    let (pa, pb, pc, pd) = (checker.at(a), checker.at(b), checker.at(c), checker.at(d));
    let (r, s) = (pb - pa, pd - pc);
    let denominator = r.perp_dot(s);
    let t = ((pc - pa).perp_dot(s) / denominator).clamp(0.0, 1.0);
    let u = ((pc - pa).perp_dot(r) / denominator).clamp(0.0, 1.0);
    let lo = pa.min(pb).max(pc.min(pd));
    let hi = pa.max(pb).min(pc.max(pd));
    let node = (pa + r * t).clamp(lo, hi);
    let spacing_of = |p: u32| checker.geometry.points[p as usize].spacing;
    let first = spacing_of(a) + (spacing_of(b) - spacing_of(a)) * t;
    let second = spacing_of(c) + (spacing_of(d) - spacing_of(c)) * u;
    (node, first.min(second))
}

/// Drops the pieces of embedded lines outside every domain; `None` when no
/// line has one. A line's points between two of its ring points lie in one
/// face of the rings (the repairs left no crossing), so one probe per such
/// run decides it, as the rule of embedded features does.
fn clip(g: &Geometry, clipped: &mut Vec<ClippedPiece>) -> Option<Geometry> {
    let used = used_points(g);
    let mut is_ring_point = vec![false; g.points.len()];
    for &p in g
        .domains
        .iter()
        .flat_map(|d| &d.rings)
        .flat_map(|r| &r.points)
    {
        is_ring_point[p as usize] = true;
    }
    let touching: Vec<usize> = (0..g.embedded.lines.len())
        .filter(|&l| {
            g.embedded.lines[l]
                .iter()
                .any(|&p| is_ring_point[p as usize])
        })
        .collect();
    if touching.is_empty() {
        return None;
    }
    let checker = checker_of(g, &used);
    let mut ring_start = Vec::with_capacity(g.domains.len());
    let mut ccw_rings = Vec::new();
    for domain in &g.domains {
        ring_start.push(ccw_rings.len());
        for ring in &domain.rings {
            let mut points = ring.points.clone();
            if !ring_is_ccw(&checker, &points) {
                points.reverse();
            }
            let (min, max) = bounding_box(&checker, &points);
            let position = points.iter().enumerate().map(|(k, &p)| (p, k)).collect();
            ccw_rings.push(CcwRing {
                points,
                position,
                min,
                max,
            });
        }
    }
    let in_domain = |probe| strictly_in_some_domain(&checker, g, &ring_start, &ccw_rings, probe);
    let mut out: Option<Geometry> = None;
    for line in touching {
        let points = &g.embedded.lines[line];
        // kept[s]: whether segment s lies inside some domain.
        let mut kept = vec![false; points.len() - 1];
        let mut start = 0;
        while start < kept.len() {
            let mut end = start + 1;
            while end < kept.len() && !is_ring_point[points[end] as usize] {
                end += 1;
            }
            let probe = (start..=end)
                .map(|k| points[k])
                .find(|&p| !is_ring_point[p as usize])
                .map_or(
                    Probe::Direction(points[start], points[start + 1]),
                    Probe::Point,
                );
            let inside = in_domain(probe);
            kept[start..end].fill(inside);
            start = end;
        }
        if kept.iter().all(|&k| k) || kept.iter().all(|&k| !k) {
            // Nothing to drop, or nothing to keep (the rules refuse a line
            // outside every domain).
            continue;
        }
        let out = out.get_or_insert_with(|| g.clone());
        let mut pieces: Vec<Vec<u32>> = Vec::new();
        let mut first = 0;
        while first < kept.len() {
            let mut last = first;
            while last + 1 < kept.len() && kept[last + 1] == kept[first] {
                last += 1;
            }
            // Segments first..=last: points first..=last + 1.
            let piece = points[first..=last + 1].to_vec();
            if kept[first] {
                pieces.push(piece);
            } else {
                clipped.push(ClippedPiece {
                    line: line as u32,
                    points: piece,
                });
            }
            first = last + 1;
        }
        let mut pieces = pieces.into_iter();
        out.embedded.lines[line] = pieces.next().unwrap_or_default();
        out.embedded.lines.extend(pieces);
    }
    out
}
