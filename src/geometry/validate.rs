//! Validation: every rule of the geometry format, checked exactly, then the
//! normalised form ([`ValidGeometry`]) with its global edge graph.
//!
//! The checks run in this order, so that a later check may rely on the
//! earlier ones (the first broken rule is the one reported):
//!
//! 1. structure: domains, ids, ring lengths, point indices, curved flags,
//!    repeated indices, embedded lines;
//! 2. point values (every point, used or not), then coincident used points;
//! 3. ring area, then one sweep over all ring edges and embedded segments
//!    for crossings and touchings (exact `orient2d`);
//! 4. ring orientation, then rings that meet at a shared point must not
//!    cross there (their inside wedges must nest or be disjoint);
//! 5. no two identical outer rings; inner rings inside their outer ring and
//!    not nested;
//! 6. the edge graph, with the shared-edge rules (use count, direction,
//!    same domain on both sides, curved flags), then no domain inside another
//!    domain's region (an overlap along a shared edge is reported by the
//!    edge-direction rule, which names the edge);
//! 7. embedded features strictly inside some domain.
//!
//! Every geometric decision is taken by exact predicates on input
//! coordinates (no epsilon, no computed intersection points), so the result
//! does not depend on rounding and is the same on every run.

use super::{
    EdgeKind, EdgeUse, Geometry, GeometryError, GraphEdge, ValidDomain, ValidGeometry, ValidRing,
};
use crate::predicates::{orient2d, Orientation};
use glam::DVec2;
use std::cmp::Ordering;
use std::collections::HashMap;

/// One ring of the input, with what validation learns about it.
struct RingInfo<'a> {
    /// Position of the domain in `Geometry::domains`.
    domain_index: usize,
    /// Domain id.
    domain: i32,
    /// Ring position within the domain.
    ring: usize,
    /// Point indices as given.
    points: &'a [u32],
    /// Bounding box.
    min: DVec2,
    max: DVec2,
}

/// A ring in counter-clockwise order with the position of each point, for
/// point-in-ring and cone tests.
struct CcwRing {
    points: Vec<u32>,
    position: HashMap<u32, usize>,
    min: DVec2,
    max: DVec2,
}

/// Where something lies with respect to a ring.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Side {
    Inside,
    Outside,
    /// Exactly on the ring (only for points).
    On,
    /// The same cycle of point indices (only for rings).
    Identical,
}

/// Where a segment comes from, for error messages.
#[derive(Debug, Clone, Copy)]
enum Source {
    /// Edge `edge` (as given) of ring `ring` (index into the ring list).
    Ring { ring: usize, edge: usize },
    /// Segment `segment` of embedded line `line`.
    Line { line: usize, segment: usize },
}

/// One straight segment for the crossing sweep.
struct Segment {
    p: u32,
    q: u32,
    source: Source,
    min: DVec2,
    max: DVec2,
}

struct Checker<'a> {
    geometry: &'a Geometry,
}

impl Checker<'_> {
    #[inline]
    fn at(&self, index: u32) -> DVec2 {
        let p = &self.geometry.points[index as usize];
        DVec2::new(p.x, p.y)
    }

    #[inline]
    fn orient(&self, a: u32, b: u32, c: u32) -> Orientation {
        orient2d(self.at(a), self.at(b), self.at(c))
    }

    /// For collinear `c`, `x`, `y` (all at distinct places): whether `x` and
    /// `y` lie in the same direction from `c`. Signs of floating-point
    /// differences are exact, so this is exact.
    fn same_direction(&self, c: u32, x: u32, y: u32) -> bool {
        let (c, x, y) = (self.at(c), self.at(x), self.at(y));
        x.x.partial_cmp(&c.x) == y.x.partial_cmp(&c.x)
            && x.y.partial_cmp(&c.y) == y.y.partial_cmp(&c.y)
    }

    /// Angular class of the direction `c -> p` measured counter-clockwise from
    /// `c -> r`: 0 = same direction, 1 = (0, pi), 2 = exactly pi, 3 = (pi, 2 pi).
    fn angle_class(&self, c: u32, r: u32, p: u32) -> u8 {
        match self.orient(c, r, p) {
            Orientation::CounterClockwise => 1,
            Orientation::Clockwise => 3,
            Orientation::Collinear => {
                if self.same_direction(c, r, p) {
                    0
                } else {
                    2
                }
            }
        }
    }

    /// Compares the directions `c -> p` and `c -> q` by their counter-clockwise
    /// angle from `c -> r`, exactly.
    fn cmp_angle(&self, c: u32, r: u32, p: u32, q: u32) -> Ordering {
        let (class_p, class_q) = (self.angle_class(c, r, p), self.angle_class(c, r, q));
        if class_p != class_q {
            return class_p.cmp(&class_q);
        }
        if class_p == 1 || class_p == 3 {
            // Within one open half-turn, q comes later exactly when it is to
            // the left of c -> p.
            match self.orient(c, p, q) {
                Orientation::CounterClockwise => Ordering::Less,
                Orientation::Clockwise => Ordering::Greater,
                Orientation::Collinear => Ordering::Equal,
            }
        } else {
            Ordering::Equal
        }
    }

    /// Whether the closed segments p-q and r-s (no shared point index, no
    /// coincident points) have any point in common.
    fn segments_meet(&self, p: u32, q: u32, r: u32, s: u32) -> bool {
        let o1 = self.orient(p, q, r);
        let o2 = self.orient(p, q, s);
        let o3 = self.orient(r, s, p);
        let o4 = self.orient(r, s, q);
        if o1 != o2 && o3 != o4 {
            return true;
        }
        let on = |a: u32, b: u32, x: u32| {
            let (a, b, x) = (self.at(a), self.at(b), self.at(x));
            x.x >= a.x.min(b.x) && x.x <= a.x.max(b.x) && x.y >= a.y.min(b.y) && x.y <= a.y.max(b.y)
        };
        (o1 == Orientation::Collinear && on(p, q, r))
            || (o2 == Orientation::Collinear && on(p, q, s))
            || (o3 == Orientation::Collinear && on(r, s, p))
            || (o4 == Orientation::Collinear && on(r, s, q))
    }

    /// Whether two segments conflict: they meet anywhere except at a shared
    /// point index, or are the same edge used by something other than two
    /// different rings, or fold back onto each other from a shared point.
    fn segments_conflict(&self, a: &Segment, b: &Segment) -> bool {
        let same_pair = (a.p == b.p && a.q == b.q) || (a.p == b.q && a.q == b.p);
        if same_pair {
            return match (a.source, b.source) {
                (Source::Ring { ring: ra, .. }, Source::Ring { ring: rb, .. }) => ra == rb,
                _ => true,
            };
        }
        let shared = if a.p == b.p || a.p == b.q {
            Some(a.p)
        } else if a.q == b.p || a.q == b.q {
            Some(a.q)
        } else {
            None
        };
        match shared {
            Some(c) => {
                // Two segments from one point meet elsewhere only when they
                // run in the same direction (one folds back over the other).
                let x = if a.p == c { a.q } else { a.p };
                let y = if b.p == c { b.q } else { b.p };
                self.orient(c, x, y) == Orientation::Collinear && self.same_direction(c, x, y)
            }
            None => self.segments_meet(a.p, a.q, b.p, b.q),
        }
    }

    /// Exact point-in-ring test (crossing number along the ray to +x, with
    /// half-open edge rule, decided by orient2d).
    fn point_in_ring(&self, p: DVec2, ring: &CcwRing) -> Side {
        if p.x < ring.min.x || p.x > ring.max.x || p.y < ring.min.y || p.y > ring.max.y {
            return Side::Outside;
        }
        let n = ring.points.len();
        let mut inside = false;
        for k in 0..n {
            let a = self.at(ring.points[k]);
            let b = self.at(ring.points[(k + 1) % n]);
            let o = orient2d(a, b, p);
            if o == Orientation::Collinear
                && p.x >= a.x.min(b.x)
                && p.x <= a.x.max(b.x)
                && p.y >= a.y.min(b.y)
                && p.y <= a.y.max(b.y)
            {
                return Side::On;
            }
            if (a.y > p.y) != (b.y > p.y) {
                let crosses = if b.y > a.y {
                    o == Orientation::CounterClockwise
                } else {
                    o == Orientation::Clockwise
                };
                if crosses {
                    inside = !inside;
                }
            }
        }
        if inside {
            Side::Inside
        } else {
            Side::Outside
        }
    }

    /// Whether the direction `u -> v` leaves the ring vertex `u` into the
    /// ring's inside. `v` must not lie along either ring edge at `u`.
    fn cone_inside(&self, u: u32, v: u32, ring: &CcwRing) -> bool {
        let m = ring.points.len();
        let i = ring.position[&u];
        let next = ring.points[(i + 1) % m];
        let prev = ring.points[(i + m - 1) % m];
        // Counter-clockwise ring: the inside at u is swept counter-clockwise
        // from u -> next to u -> prev.
        self.angle_class(u, next, v) != 0 && self.cmp_angle(u, next, v, prev) == Ordering::Less
    }

    /// Where ring `a` (point indices, any orientation) lies with respect to
    /// ring `b`, assuming the two do not cross (checked before).
    fn ring_side(&self, a: &[u32], b: &CcwRing) -> Side {
        for &v in a {
            if !b.position.contains_key(&v) {
                return match self.point_in_ring(self.at(v), b) {
                    Side::Outside => Side::Outside,
                    // On cannot happen once touchings are rejected.
                    _ => Side::Inside,
                };
            }
        }
        // Every point of a is a point of b: decide by the first edge of a
        // that is not an edge of b, from its direction at its first point.
        let (n, m) = (a.len(), b.points.len());
        for k in 0..n {
            let (u, v) = (a[k], a[(k + 1) % n]);
            let (iu, iv) = (b.position[&u], b.position[&v]);
            if (iu + 1) % m == iv || (iv + 1) % m == iu {
                continue;
            }
            return if self.cone_inside(u, v, b) {
                Side::Inside
            } else {
                Side::Outside
            };
        }
        Side::Identical
    }

    /// Inside wedges (start, end), swept counter-clockwise, of two rings at
    /// their shared point `c`: true when they nest or are disjoint (the rings
    /// touch at `c`), false when they overlap partly (the rings cross at `c`).
    fn wedges_laminar(&self, c: u32, first: (u32, u32), second: (u32, u32)) -> bool {
        let (s1, e1) = first;
        let (s2, e2) = second;
        let cmp = |p: u32, q: u32| self.cmp_angle(c, s1, p, q);
        let at_zero = |p: u32| self.angle_class(c, s1, p) == 0;
        // Angles a(.) are measured from s1, so the first wedge is [0, a(e1)].
        if cmp(s2, e2) == Ordering::Less {
            // Second wedge [a(s2), a(e2)] does not wrap past s1.
            cmp(e2, e1) != Ordering::Greater || at_zero(s2) || cmp(s2, e1) != Ordering::Less
        } else if at_zero(e2) {
            // Second wedge [a(s2), 2 pi]: disjoint or overlapping.
            cmp(s2, e1) != Ordering::Less
        } else {
            // Second wedge wraps over s1: it must hold the whole first wedge.
            cmp(e1, e2) != Ordering::Greater
        }
    }
}

/// An embedded line refers to existing points and has at least two of them.
pub(super) fn check_embedded_line_shape(
    line: usize,
    points: &[u32],
    point_count: usize,
) -> Result<(), GeometryError> {
    if let Some((position, &index)) = points
        .iter()
        .enumerate()
        .find(|(_, &i)| i as usize >= point_count)
    {
        return Err(GeometryError::EmbeddedLinePointOutOfRange {
            line,
            position,
            index,
            point_count,
        });
    }
    if points.len() < 2 {
        return Err(GeometryError::EmbeddedLineTooShort {
            line,
            points: points.len(),
        });
    }
    Ok(())
}

fn bounding_box(checker: &Checker, points: &[u32]) -> (DVec2, DVec2) {
    let mut min = DVec2::splat(f64::INFINITY);
    let mut max = DVec2::splat(f64::NEG_INFINITY);
    for &i in points {
        let p = checker.at(i);
        min = min.min(p);
        max = max.max(p);
    }
    (min, max)
}

fn box_within(inner_min: DVec2, inner_max: DVec2, outer_min: DVec2, outer_max: DVec2) -> bool {
    inner_min.x >= outer_min.x
        && inner_min.y >= outer_min.y
        && inner_max.x <= outer_max.x
        && inner_max.y <= outer_max.y
}

/// Rule group 1: structure and indices.
fn check_structure(g: &Geometry) -> Result<(), GeometryError> {
    let point_count = g.points.len();
    if g.domains.is_empty() {
        return Err(GeometryError::NoDomains);
    }
    let mut seen_ids: HashMap<i32, ()> = HashMap::new();
    let mut first_position: HashMap<u32, usize> = HashMap::new();
    for domain in &g.domains {
        let id = domain.id;
        if id <= 0 {
            return Err(GeometryError::InvalidDomainId { id });
        }
        if seen_ids.insert(id, ()).is_some() {
            return Err(GeometryError::DuplicateDomainId { id });
        }
        if domain.rings.is_empty() {
            return Err(GeometryError::DomainWithoutRings { domain: id });
        }
        for (ring, r) in domain.rings.iter().enumerate() {
            if let Some((position, &index)) = r
                .points
                .iter()
                .enumerate()
                .find(|(_, &i)| i as usize >= point_count)
            {
                return Err(GeometryError::RingPointOutOfRange {
                    domain: id,
                    ring,
                    position,
                    index,
                    point_count,
                });
            }
            if r.points.len() < 3 {
                return Err(GeometryError::RingTooShort {
                    domain: id,
                    ring,
                    points: r.points.len(),
                });
            }
            if !r.curved.is_empty() && r.curved.len() != r.points.len() {
                return Err(GeometryError::CurvedFlagCount {
                    domain: id,
                    ring,
                    flags: r.curved.len(),
                    edges: r.points.len(),
                });
            }
            first_position.clear();
            for (position, &index) in r.points.iter().enumerate() {
                if let Some(&first) = first_position.get(&index) {
                    return Err(GeometryError::RepeatedRingPoint {
                        domain: id,
                        ring,
                        index,
                        first,
                        second: position,
                    });
                }
                first_position.insert(index, position);
            }
        }
    }
    for (position, &index) in g.embedded.points.iter().enumerate() {
        if index as usize >= point_count {
            return Err(GeometryError::EmbeddedPointOutOfRange {
                position,
                index,
                point_count,
            });
        }
    }
    for (line, points) in g.embedded.lines.iter().enumerate() {
        check_embedded_line_shape(line, points, point_count)?;
        first_position.clear();
        for (position, &index) in points.iter().enumerate() {
            if let Some(&first) = first_position.get(&index) {
                return Err(GeometryError::RepeatedLinePoint {
                    line,
                    index,
                    first,
                    second: position,
                });
            }
            first_position.insert(index, position);
        }
    }
    Ok(())
}

/// Rule group 2a: every point (used or not) has finite coordinates and a
/// positive finite spacing.
fn check_point_values(g: &Geometry) -> Result<(), GeometryError> {
    for (i, p) in g.points.iter().enumerate() {
        let point = i as u32;
        if !p.x.is_finite() || !p.y.is_finite() {
            return Err(GeometryError::NonFiniteCoordinate {
                point,
                x: p.x,
                y: p.y,
            });
        }
        if !(p.spacing > 0.0 && p.spacing.is_finite()) {
            return Err(GeometryError::InvalidSpacing {
                point,
                spacing: p.spacing,
            });
        }
    }
    Ok(())
}

/// Rule group 2b: no two used point indices at the same place.
fn check_coincident(g: &Geometry, used: &[bool]) -> Result<(), GeometryError> {
    // `+ 0.0` turns -0.0 into 0.0, so that total_cmp sorts equal places together.
    let key = |i: u32| {
        let p = &g.points[i as usize];
        (p.x + 0.0, p.y + 0.0)
    };
    let mut order: Vec<u32> = (0..g.points.len() as u32)
        .filter(|&i| used[i as usize])
        .collect();
    order.sort_by(|&a, &b| {
        let (ka, kb) = (key(a), key(b));
        ka.0.total_cmp(&kb.0)
            .then(ka.1.total_cmp(&kb.1))
            .then(a.cmp(&b))
    });
    for pair in order.windows(2) {
        let (ka, kb) = (key(pair[0]), key(pair[1]));
        if ka == kb {
            return Err(GeometryError::CoincidentPoints {
                first: pair[0].min(pair[1]),
                second: pair[0].max(pair[1]),
                x: ka.0,
                y: ka.1,
            });
        }
    }
    Ok(())
}

/// Rule group 3b: one sweep over all segments, sorted by their lowest x;
/// a segment is compared only with the segments whose x-range reaches it and
/// whose y-range overlaps it (interval pruning). Work is bounded by the
/// square of the segment count, and is near-linear for rings whose edges are
/// short against the ring.
fn check_crossings(
    checker: &Checker,
    rings: &[RingInfo],
    lines: &[Vec<u32>],
) -> Result<(), GeometryError> {
    let mut segments = Vec::new();
    let mut push = |p: u32, q: u32, source: Source| {
        let (a, b) = (checker.at(p), checker.at(q));
        segments.push(Segment {
            p,
            q,
            source,
            min: a.min(b),
            max: a.max(b),
        });
    };
    for (r, info) in rings.iter().enumerate() {
        let n = info.points.len();
        for k in 0..n {
            push(
                info.points[k],
                info.points[(k + 1) % n],
                Source::Ring { ring: r, edge: k },
            );
        }
    }
    for (line, points) in lines.iter().enumerate() {
        for (segment, pair) in points.windows(2).enumerate() {
            push(pair[0], pair[1], Source::Line { line, segment });
        }
    }
    let mut order: Vec<usize> = (0..segments.len()).collect();
    order.sort_by(|&a, &b| {
        segments[a]
            .min
            .x
            .total_cmp(&segments[b].min.x)
            .then(a.cmp(&b))
    });
    let mut active: Vec<usize> = Vec::new();
    for &s in &order {
        let current = &segments[s];
        active.retain(|&a| segments[a].max.x >= current.min.x);
        for &a in &active {
            let other = &segments[a];
            if other.max.y < current.min.y || other.min.y > current.max.y {
                continue;
            }
            if checker.segments_conflict(other, current) {
                return Err(crossing_error(rings, other.source, current.source));
            }
        }
        active.push(s);
    }
    Ok(())
}

fn crossing_error(rings: &[RingInfo], a: Source, b: Source) -> GeometryError {
    match (a, b) {
        (Source::Ring { ring: ra, edge: ea }, Source::Ring { ring: rb, edge: eb }) => {
            if ra == rb {
                let info = &rings[ra];
                GeometryError::RingSelfIntersection {
                    domain: info.domain,
                    ring: info.ring,
                    first_edge: ea.min(eb),
                    second_edge: ea.max(eb),
                }
            } else {
                let ((ra, ea), (rb, eb)) = if ra < rb {
                    ((ra, ea), (rb, eb))
                } else {
                    ((rb, eb), (ra, ea))
                };
                GeometryError::RingsIntersect {
                    domain_a: rings[ra].domain,
                    ring_a: rings[ra].ring,
                    edge_a: ea,
                    domain_b: rings[rb].domain,
                    ring_b: rings[rb].ring,
                    edge_b: eb,
                }
            }
        }
        (Source::Ring { ring, edge }, Source::Line { line, segment })
        | (Source::Line { line, segment }, Source::Ring { ring, edge }) => {
            GeometryError::EmbeddedLineCrossesRing {
                line,
                segment,
                domain: rings[ring].domain,
                ring: rings[ring].ring,
                edge,
            }
        }
        (
            Source::Line {
                line: la,
                segment: sa,
            },
            Source::Line {
                line: lb,
                segment: sb,
            },
        ) => {
            let ((la, sa), (lb, sb)) = if (la, sa) <= (lb, sb) {
                ((la, sa), (lb, sb))
            } else {
                ((lb, sb), (la, sa))
            };
            GeometryError::EmbeddedLinesCross {
                line_a: la,
                segment_a: sa,
                line_b: lb,
                segment_b: sb,
            }
        }
    }
}

/// Orientation of a simple ring, exactly: the turn at its lowest (then
/// leftmost) point, which is a convex corner of any simple polygon.
fn ring_is_ccw(checker: &Checker, points: &[u32]) -> bool {
    let n = points.len();
    let mut lowest = 0;
    for k in 1..n {
        let (p, q) = (checker.at(points[k]), checker.at(points[lowest]));
        if p.y < q.y || (p.y == q.y && p.x < q.x) {
            lowest = k;
        }
    }
    checker.orient(
        points[(lowest + n - 1) % n],
        points[lowest],
        points[(lowest + 1) % n],
    ) == Orientation::CounterClockwise
}

/// Rule group 4b: rings meeting at a shared point touch there but do not cross.
fn check_shared_points(
    checker: &Checker,
    rings: &[RingInfo],
    ccw: &[bool],
) -> Result<(), GeometryError> {
    // (point, ring, inside wedge start, inside wedge end)
    let mut corners: Vec<(u32, usize, u32, u32)> = Vec::new();
    for (r, info) in rings.iter().enumerate() {
        let n = info.points.len();
        for k in 0..n {
            let prev = info.points[(k + n - 1) % n];
            let next = info.points[(k + 1) % n];
            let wedge = if ccw[r] { (next, prev) } else { (prev, next) };
            corners.push((info.points[k], r, wedge.0, wedge.1));
        }
    }
    corners.sort_unstable_by_key(|c| (c.0, c.1));
    for group in corners.chunk_by(|a, b| a.0 == b.0) {
        for (i, a) in group.iter().enumerate() {
            for b in &group[i + 1..] {
                if !checker.wedges_laminar(a.0, (a.2, a.3), (b.2, b.3)) {
                    return Err(GeometryError::RingsCrossAtPoint {
                        domain_a: rings[a.1].domain,
                        ring_a: rings[a.1].ring,
                        domain_b: rings[b.1].domain,
                        ring_b: rings[b.1].ring,
                        point: a.0,
                    });
                }
            }
        }
    }
    Ok(())
}

/// Rule group 5a: no two domains have the same outer ring.
fn check_identical_outer_rings(
    checker: &Checker,
    g: &Geometry,
    rings: &[RingInfo],
    ring_start: &[usize],
    ccw_rings: &[CcwRing],
) -> Result<(), GeometryError> {
    for a in 0..g.domains.len() {
        let outer_a = &ccw_rings[ring_start[a]];
        for b in a + 1..g.domains.len() {
            let outer_b = &ccw_rings[ring_start[b]];
            if outer_a.min == outer_b.min
                && outer_a.max == outer_b.max
                && outer_a.points.len() == outer_b.points.len()
                && checker.ring_side(rings[ring_start[b]].points, outer_a) == Side::Identical
            {
                return Err(GeometryError::IdenticalOuterRings {
                    first: g.domains[a].id,
                    second: g.domains[b].id,
                });
            }
        }
    }
    Ok(())
}

/// Rule group 5b: inner rings lie inside their outer ring and not inside
/// each other.
fn check_inner_rings(
    checker: &Checker,
    g: &Geometry,
    rings: &[RingInfo],
    ring_start: &[usize],
    ccw_rings: &[CcwRing],
) -> Result<(), GeometryError> {
    for (d, domain) in g.domains.iter().enumerate() {
        let first = ring_start[d];
        let count = domain.rings.len();
        let outer = &ccw_rings[first];
        for h in 1..count {
            if checker.ring_side(rings[first + h].points, outer) != Side::Inside {
                return Err(GeometryError::InnerRingOutside {
                    domain: domain.id,
                    ring: h,
                });
            }
        }
        for i in 1..count {
            for j in i + 1..count {
                let (ri, rj) = (&ccw_rings[first + i], &ccw_rings[first + j]);
                if box_within(rj.min, rj.max, ri.min, ri.max)
                    && checker.ring_side(rings[first + j].points, ri) != Side::Outside
                {
                    return Err(GeometryError::NestedInnerRings {
                        domain: domain.id,
                        outer: i,
                        inner: j,
                    });
                }
                if box_within(ri.min, ri.max, rj.min, rj.max)
                    && checker.ring_side(rings[first + i].points, rj) != Side::Outside
                {
                    return Err(GeometryError::NestedInnerRings {
                        domain: domain.id,
                        outer: j,
                        inner: i,
                    });
                }
            }
        }
    }
    Ok(())
}

/// Rule group 5c: no domain's outer ring lies in another domain's region
/// (inside its outer ring and not inside one of its holes). Rings do not
/// cross (checked before), so one ring lies wholly on one side of another.
fn check_domains_inside_domains(
    checker: &Checker,
    g: &Geometry,
    rings: &[RingInfo],
    ring_start: &[usize],
    ccw_rings: &[CcwRing],
) -> Result<(), GeometryError> {
    for (a, domain_a) in g.domains.iter().enumerate() {
        let outer_a = &ccw_rings[ring_start[a]];
        for (b, domain_b) in g.domains.iter().enumerate() {
            if a == b {
                continue;
            }
            let outer_b = &ccw_rings[ring_start[b]];
            if !box_within(outer_b.min, outer_b.max, outer_a.min, outer_a.max) {
                continue;
            }
            let ring_b = rings[ring_start[b]].points;
            if checker.ring_side(ring_b, outer_a) != Side::Inside {
                continue;
            }
            let in_a_hole = (1..domain_a.rings.len())
                .any(|h| checker.ring_side(ring_b, &ccw_rings[ring_start[a] + h]) != Side::Outside);
            if !in_a_hole {
                return Err(GeometryError::DomainInsideDomain {
                    inner: domain_b.id,
                    outer: domain_a.id,
                });
            }
        }
    }
    Ok(())
}

/// How an embedded feature is probed against the domains.
#[derive(Clone, Copy)]
enum Probe {
    /// A point that is not a ring point.
    Point(u32),
    /// The open segment u -> v between two ring points (it crosses no ring,
    /// so its direction at u tells which face it runs through).
    Direction(u32, u32),
}

fn strictly_in_some_domain(
    checker: &Checker,
    g: &Geometry,
    ring_start: &[usize],
    ccw_rings: &[CcwRing],
    probe: Probe,
) -> bool {
    let inside = |ring: &CcwRing| -> Side {
        match probe {
            Probe::Point(p) => checker.point_in_ring(checker.at(p), ring),
            Probe::Direction(u, v) => {
                if ring.position.contains_key(&u) {
                    if checker.cone_inside(u, v, ring) {
                        Side::Inside
                    } else {
                        Side::Outside
                    }
                } else {
                    checker.point_in_ring(checker.at(u), ring)
                }
            }
        }
    };
    g.domains.iter().enumerate().any(|(d, domain)| {
        let first = ring_start[d];
        inside(&ccw_rings[first]) == Side::Inside
            && (1..domain.rings.len()).all(|h| inside(&ccw_rings[first + h]) == Side::Outside)
    })
}

/// Rule group 7: embedded points and lines lie strictly inside some domain.
fn check_embedded_inside(
    checker: &Checker,
    g: &Geometry,
    ring_start: &[usize],
    ccw_rings: &[CcwRing],
    is_ring_point: &[bool],
) -> Result<(), GeometryError> {
    let in_domain = |probe| strictly_in_some_domain(checker, g, ring_start, ccw_rings, probe);
    for (position, &point) in g.embedded.points.iter().enumerate() {
        if !is_ring_point[point as usize] && !in_domain(Probe::Point(point)) {
            return Err(GeometryError::EmbeddedPointOutside { position, point });
        }
    }
    for (line, points) in g.embedded.lines.iter().enumerate() {
        // Segments cross no ring (checked before), so the vertices of a run
        // between ring points all lie in one face: testing the first vertex of
        // each run keeps long lines in large domains from costing
        // (line length x ring size).
        for (position, &point) in points.iter().enumerate() {
            let run_start = position == 0 || is_ring_point[points[position - 1] as usize];
            if run_start && !is_ring_point[point as usize] && !in_domain(Probe::Point(point)) {
                return Err(GeometryError::EmbeddedLineOutside {
                    line,
                    position,
                    point,
                });
            }
        }
        for (position, pair) in points.windows(2).enumerate() {
            let (u, v) = (pair[0], pair[1]);
            if is_ring_point[u as usize]
                && is_ring_point[v as usize]
                && !in_domain(Probe::Direction(u, v))
            {
                return Err(GeometryError::EmbeddedLineOutside {
                    line,
                    position,
                    point: u,
                });
            }
        }
    }
    Ok(())
}

/// Rule group 6: the global edge graph and the shared-edge rules.
fn build_edge_graph(
    g: &Geometry,
    reversed: &[bool],
    ring_start: &[usize],
) -> Result<(Vec<GraphEdge>, Vec<ValidDomain>), GeometryError> {
    let mut edges: Vec<GraphEdge> = Vec::new();
    let mut by_pair: HashMap<(u32, u32), u32> = HashMap::new();
    let mut domains = Vec::with_capacity(g.domains.len());
    for (d, domain) in g.domains.iter().enumerate() {
        let mut valid_rings = Vec::with_capacity(domain.rings.len());
        for (r, ring) in domain.rings.iter().enumerate() {
            let is_reversed = reversed[ring_start[d] + r];
            let n = ring.points.len();
            let mut points = ring.points.clone();
            if is_reversed {
                points.reverse();
            }
            let mut ring_edges = Vec::with_capacity(n);
            for j in 0..n {
                let (a, b) = (points[j], points[(j + 1) % n]);
                // Canonical edge j is input edge k, run backwards when reversed:
                // canonical point j is input point n-1-j.
                let k = if is_reversed { (2 * n - 2 - j) % n } else { j };
                let curved = ring.curved.get(k).copied().unwrap_or(false);
                let key = (a.min(b), a.max(b));
                let index = *by_pair.entry(key).or_insert_with(|| {
                    edges.push(GraphEdge {
                        a,
                        b,
                        left_domain: None,
                        right_domain: None,
                        curved,
                        kind: EdgeKind::Ring,
                        uses: Vec::new(),
                    });
                    (edges.len() - 1) as u32
                });
                let edge = &mut edges[index as usize];
                let forward = edge.a == a;
                edge.uses.push(EdgeUse {
                    domain: domain.id,
                    ring: r as u32,
                    edge: k as u32,
                    forward,
                });
                let side = if forward {
                    &mut edge.left_domain
                } else {
                    &mut edge.right_domain
                };
                if side.is_none() {
                    *side = Some(domain.id);
                }
                ring_edges.push((index, forward));
            }
            valid_rings.push(ValidRing {
                input_ring: r as u32,
                reversed: is_reversed,
                points,
                edges: ring_edges,
            });
        }
        domains.push(ValidDomain {
            id: domain.id,
            rings: valid_rings,
        });
    }
    let curved_flag = |u: &EdgeUse| {
        let d = g.domains.iter().find(|d| d.id == u.domain);
        d.and_then(|d| {
            d.rings[u.ring as usize]
                .curved
                .get(u.edge as usize)
                .copied()
        })
        .unwrap_or(false)
    };
    for edge in &edges {
        let (a, b) = (edge.a, edge.b);
        if edge.uses.len() > 2 {
            return Err(GeometryError::EdgeUsedTooOften {
                a,
                b,
                uses: edge.uses.len(),
            });
        }
        if let [first, second] = edge.uses[..] {
            if first.forward == second.forward {
                return Err(GeometryError::EdgeSameDirection {
                    a,
                    b,
                    domain_a: first.domain,
                    ring_a: first.ring as usize,
                    edge_a: first.edge as usize,
                    domain_b: second.domain,
                    ring_b: second.ring as usize,
                    edge_b: second.edge as usize,
                });
            }
            if first.domain == second.domain {
                return Err(GeometryError::EdgeSameDomainBothSides {
                    a,
                    b,
                    domain: first.domain,
                    ring_a: first.ring as usize,
                    ring_b: second.ring as usize,
                });
            }
            let (curved_first, curved_second) = (curved_flag(&first), curved_flag(&second));
            if curved_first != curved_second {
                let (c, s) = if curved_first {
                    (first, second)
                } else {
                    (second, first)
                };
                return Err(GeometryError::CurvedMismatch {
                    a,
                    b,
                    curved_domain: c.domain,
                    curved_ring: c.ring as usize,
                    curved_edge: c.edge as usize,
                    straight_domain: s.domain,
                    straight_ring: s.ring as usize,
                    straight_edge: s.edge as usize,
                });
            }
        }
    }
    for (line, points) in g.embedded.lines.iter().enumerate() {
        for (segment, pair) in points.windows(2).enumerate() {
            edges.push(GraphEdge {
                a: pair[0],
                b: pair[1],
                left_domain: None,
                right_domain: None,
                curved: false,
                kind: EdgeKind::Embedded {
                    line: line as u32,
                    segment: segment as u32,
                },
                uses: Vec::new(),
            });
        }
    }
    Ok((edges, domains))
}

pub(crate) fn validate(g: &Geometry) -> Result<ValidGeometry, GeometryError> {
    check_structure(g)?;
    check_point_values(g)?;

    let mut used = vec![false; g.points.len()];
    let mut is_ring_point = vec![false; g.points.len()];
    for domain in &g.domains {
        for ring in &domain.rings {
            for &i in &ring.points {
                used[i as usize] = true;
                is_ring_point[i as usize] = true;
            }
        }
    }
    for &i in g
        .embedded
        .points
        .iter()
        .chain(g.embedded.lines.iter().flatten())
    {
        used[i as usize] = true;
    }
    check_coincident(g, &used)?;

    let checker = Checker { geometry: g };
    let mut rings = Vec::new();
    let mut ring_start = Vec::with_capacity(g.domains.len());
    for (domain_index, domain) in g.domains.iter().enumerate() {
        ring_start.push(rings.len());
        for (ring, r) in domain.rings.iter().enumerate() {
            let (min, max) = bounding_box(&checker, &r.points);
            rings.push(RingInfo {
                domain_index,
                domain: domain.id,
                ring,
                points: &r.points,
                min,
                max,
            });
        }
    }
    for info in &rings {
        // Points are at distinct places, so points[0] != points[1]; the ring
        // has an area unless every point is on their line.
        let (p0, p1) = (info.points[0], info.points[1]);
        if info.points[2..]
            .iter()
            .all(|&p| checker.orient(p0, p1, p) == Orientation::Collinear)
        {
            return Err(GeometryError::ZeroAreaRing {
                domain: info.domain,
                ring: info.ring,
            });
        }
    }
    check_crossings(&checker, &rings, &g.embedded.lines)?;

    let ccw: Vec<bool> = rings
        .iter()
        .map(|info| ring_is_ccw(&checker, info.points))
        .collect();
    check_shared_points(&checker, &rings, &ccw)?;

    let ccw_rings: Vec<CcwRing> = rings
        .iter()
        .zip(&ccw)
        .map(|(info, &is_ccw)| {
            let mut points = info.points.to_vec();
            if !is_ccw {
                points.reverse();
            }
            let position = points.iter().enumerate().map(|(k, &p)| (p, k)).collect();
            CcwRing {
                points,
                position,
                min: info.min,
                max: info.max,
            }
        })
        .collect();
    check_identical_outer_rings(&checker, g, &rings, &ring_start, &ccw_rings)?;
    check_inner_rings(&checker, g, &rings, &ring_start, &ccw_rings)?;

    // Canonical form: outer counter-clockwise, inner clockwise.
    let reversed: Vec<bool> = rings
        .iter()
        .zip(&ccw)
        .map(|(info, &is_ccw)| (info.ring == 0) != is_ccw)
        .collect();
    debug_assert!(rings
        .iter()
        .enumerate()
        .all(|(r, info)| ring_start[info.domain_index] + info.ring == r));
    let (edges, domains) = build_edge_graph(g, &reversed, &ring_start)?;
    check_domains_inside_domains(&checker, g, &rings, &ring_start, &ccw_rings)?;

    check_embedded_inside(&checker, g, &ring_start, &ccw_rings, &is_ring_point)?;

    let mut min = [f64::INFINITY; 2];
    let mut max = [f64::NEG_INFINITY; 2];
    for (p, _) in g.points.iter().zip(&used).filter(|(_, &u)| u) {
        min = [min[0].min(p.x), min[1].min(p.y)];
        max = [max[0].max(p.x), max[1].max(p.y)];
    }
    let curved_edges = g
        .domains
        .iter()
        .flat_map(|d| &d.rings)
        .map(|r| r.curved.iter().filter(|&&c| c).count())
        .sum();
    Ok(ValidGeometry {
        points: g.points.clone(),
        edges,
        domains,
        embedded_points: g.embedded.points.clone(),
        curved_edges,
        min,
        max,
    })
}
