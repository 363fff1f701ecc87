//! The exact helpers of validation: orientation of input points, point in
//! ring, cones and wedges at shared points, ring orientation, boxes.

use super::{CcwRing, Segment, Side, Source};
use crate::geometry::{Geometry, Meeting};
use crate::predicates::{orient2d, LocalFrame, Orientation};
use glam::DVec2;
use std::cmp::Ordering;

/// Exact geometric questions about the input points, asked of the points
/// times a power of two ([`Checker::scale`]): multiplying by a power of two
/// is exact, so every answer is the one for the input coordinates, and the
/// predicates' products stay far from overflow (input at 1e250) and
/// underflow (input at 1e-250).
pub(super) struct Checker<'a> {
    pub(super) geometry: &'a Geometry,
    /// A power of two that brings the largest used coordinate into [0.25, 0.5).
    pub(super) scale: f64,
    /// When set, the questions are asked of the points in this frame
    /// instead (the mesher's, rounded to its grid): the resolution check.
    pub(super) frame: Option<LocalFrame>,
}

impl Checker<'_> {
    #[inline]
    pub(super) fn at(&self, index: u32) -> DVec2 {
        let p = &self.geometry.points[index as usize];
        match &self.frame {
            None => DVec2::new(p.x * self.scale, p.y * self.scale),
            Some(frame) => frame.to_local(p.x, p.y),
        }
    }

    #[inline]
    pub(super) fn orient(&self, a: u32, b: u32, c: u32) -> Orientation {
        orient2d(self.at(a), self.at(b), self.at(c))
    }

    /// For collinear `c`, `x`, `y` (all at distinct places): whether `x` and
    /// `y` lie in the same direction from `c`. Signs of floating-point
    /// differences are exact, so this is exact.
    pub(super) fn same_direction(&self, c: u32, x: u32, y: u32) -> bool {
        let (c, x, y) = (self.at(c), self.at(x), self.at(y));
        x.x.partial_cmp(&c.x) == y.x.partial_cmp(&c.x)
            && x.y.partial_cmp(&c.y) == y.y.partial_cmp(&c.y)
    }

    /// Angular class of the direction `c -> p` measured counter-clockwise from
    /// `c -> r`: 0 = same direction, 1 = (0, pi), 2 = exactly pi, 3 = (pi, 2 pi).
    pub(super) fn angle_class(&self, c: u32, r: u32, p: u32) -> u8 {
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
    pub(super) fn cmp_angle(&self, c: u32, r: u32, p: u32, q: u32) -> Ordering {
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
    pub(super) fn segments_meet(&self, p: u32, q: u32, r: u32, s: u32) -> bool {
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
    pub(super) fn segments_conflict(&self, a: &Segment, b: &Segment) -> bool {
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

    /// How two conflicting segments (see [`Checker::segments_conflict`])
    /// meet: the same edge, or running along each other, is an overlap;
    /// passing through each other at one point inside both is a crossing;
    /// anything else (an end point on the other segment) a touching.
    pub(super) fn meeting(&self, a: &Segment, b: &Segment) -> Meeting {
        let shares_a_point = a.p == b.p || a.p == b.q || a.q == b.p || a.q == b.q;
        if shares_a_point {
            // The same pair, or folding back from the shared point.
            return Meeting::Overlaps;
        }
        let o1 = self.orient(a.p, a.q, b.p);
        let o2 = self.orient(a.p, a.q, b.q);
        let o3 = self.orient(b.p, b.q, a.p);
        let o4 = self.orient(b.p, b.q, a.q);
        let strictly_apart = |x: Orientation, y: Orientation| {
            x != Orientation::Collinear && y != Orientation::Collinear && x != y
        };
        if o1 == Orientation::Collinear && o2 == Orientation::Collinear {
            Meeting::Overlaps
        } else if strictly_apart(o1, o2) && strictly_apart(o3, o4) {
            Meeting::Crosses
        } else {
            Meeting::Touches
        }
    }

    /// Exact point-in-ring test (crossing number along the ray to +x, with
    /// half-open edge rule, decided by orient2d).
    pub(super) fn point_in_ring(&self, p: DVec2, ring: &CcwRing) -> Side {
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
    pub(super) fn cone_inside(&self, u: u32, v: u32, ring: &CcwRing) -> bool {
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
    pub(super) fn ring_side(&self, a: &[u32], b: &CcwRing) -> Side {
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
    pub(super) fn wedges_laminar(&self, c: u32, first: (u32, u32), second: (u32, u32)) -> bool {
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

pub(super) fn bounding_box(checker: &Checker, points: &[u32]) -> (DVec2, DVec2) {
    let mut min = DVec2::splat(f64::INFINITY);
    let mut max = DVec2::splat(f64::NEG_INFINITY);
    for &i in points {
        let p = checker.at(i);
        min = min.min(p);
        max = max.max(p);
    }
    (min, max)
}

pub(super) fn box_within(
    inner_min: DVec2,
    inner_max: DVec2,
    outer_min: DVec2,
    outer_max: DVec2,
) -> bool {
    inner_min.x >= outer_min.x
        && inner_min.y >= outer_min.y
        && inner_max.x <= outer_max.x
        && inner_max.y <= outer_max.y
}

/// Orientation of a simple ring, exactly: the turn at its lowest (then
/// leftmost) point, which is a convex corner of any simple polygon.
pub(super) fn ring_is_ccw(checker: &Checker, points: &[u32]) -> bool {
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
