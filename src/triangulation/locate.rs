//! Walking point location (III.D step 1): from the last triangle touched,
//! step across an edge that has the point on its far side ("right-hand rule"
//! with exact orientation), choosing among such edges pseudo-randomly so the
//! walk cannot cycle. A walk longer than the table falls back to a scan.

use super::{ccw, cw, Fan, Triangulation, NO_NEIGHBOR};
use crate::predicates::{orient2d, Orientation};
use glam::DVec2;

/// Where a point lies in the triangulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location {
    /// Strictly inside triangle `t`.
    Inside(u32),
    /// On the side opposite `v[i]` of triangle `t` (strictly between its ends).
    OnEdge(u32, usize),
    /// Exactly on vertex `v`.
    OnVertex(u32),
    /// Outside the triangulated region.
    Outside,
}

impl Triangulation {
    /// Locates `p`, starting the walk at the last triangle touched.
    pub fn locate(&mut self, p: DVec2) -> Location {
        let start = if self.last != NO_NEIGHBOR
            && (self.last as usize) < self.triangles.len()
            && self.triangles[self.last as usize].is_alive()
        {
            self.last
        } else {
            match self.live_triangles().next() {
                Some(t) => t,
                None => return Location::Outside,
            }
        };
        self.locate_from(p, start)
    }

    /// Locates `p`, starting the walk at triangle `start`.
    pub fn locate_from(&mut self, p: DVec2, start: u32) -> Location {
        let mut t = start;
        let max_steps = 4 * self.triangles.len() + 64;
        'walk: for _ in 0..max_steps {
            let tri = self.triangles[t as usize];
            let first = (self.next_random() % 3) as usize;
            let mut i = first;
            for _ in 0..3 {
                let a = self.point(tri.v[ccw(i)]);
                let b = self.point(tri.v[cw(i)]);
                if orient2d(a, b, p) == Orientation::Clockwise {
                    let nb = tri.n[i];
                    if nb == NO_NEIGHBOR {
                        return Location::Outside;
                    }
                    t = nb;
                    continue 'walk;
                }
                i = ccw(i);
            }
            self.last = t;
            return self.classify(t, p);
        }
        self.locate_by_scan(p)
    }

    /// Locates `p` by walking the segment from vertex `from` to `p`: from
    /// the triangle of `from`'s fan whose corner holds the segment's
    /// direction, across each side the segment crosses, and on from a
    /// vertex the segment passes exactly. Exact and free of random choices,
    /// so the triangle found depends on the table and the segment alone
    /// (not on the table's slot order or an earlier walk); and, unlike the
    /// visibility walk, never stopped at the boundary of a table that is
    /// not convex while the segment lies inside the table. `Outside` when
    /// the segment leaves the table (or, as a guard, after more steps than
    /// the table has triangles, which a segment cannot take).
    pub(crate) fn locate_along(&self, from: u32, p: DVec2) -> Location {
        let bound = 4 * self.triangles.len() + 64;
        let mut steps = 0usize;
        let mut v = from;
        let mut fan = Fan::default();
        'vertex: while steps < bound {
            let q = self.point(v);
            if q == p {
                return Location::OnVertex(v);
            }
            // The triangle of v's fan whose corner at v holds the direction
            // to p (or whose side from v the segment runs along).
            self.fan_into(v, &mut fan);
            let mut entry = None;
            for &t in &fan.triangles {
                steps += 1;
                let tri = self.triangles[t as usize];
                let Some(k) = tri.index_of(v) else {
                    return Location::Outside;
                };
                let (a, b) = (tri.v[ccw(k)], tri.v[cw(k)]);
                let (pa, pb) = (self.point(a), self.point(b));
                let (oa, ob) = (orient2d(q, pa, p), orient2d(q, pb, p));
                // Along the side (v, u): p on it, at u, or beyond u.
                for (u, pu, o, side) in [(a, pa, oa, cw(k)), (b, pb, ob, ccw(k))] {
                    if o != Orientation::Collinear || (pu - q).dot(p - q) <= 0.0 {
                        continue;
                    }
                    if pu == p {
                        return Location::OnVertex(u);
                    }
                    let d = pu - q;
                    let before = if d.x.abs() >= d.y.abs() {
                        (p.x - q.x).abs() < d.x.abs() && (p.x > q.x) == (pu.x > q.x)
                    } else {
                        (p.y - q.y).abs() < d.y.abs() && (p.y > q.y) == (pu.y > q.y)
                    };
                    if before {
                        return Location::OnEdge(t, side);
                    }
                    v = u;
                    continue 'vertex;
                }
                if oa == Orientation::CounterClockwise && ob == Orientation::Clockwise {
                    if orient2d(pa, pb, p) != Orientation::Clockwise {
                        return self.classify(t, p);
                    }
                    entry = Some((a, b, tri.n[k]));
                    break;
                }
            }
            // No corner holds it: the segment leaves the table at v.
            let Some((mut right, mut left, mut across)) = entry else {
                return Location::Outside;
            };
            // Across sides: `right` and `left` are the ends of the side just
            // crossed, on the right and on the left of the segment.
            loop {
                steps += 1;
                if across == NO_NEIGHBOR || steps > bound {
                    return Location::Outside;
                }
                let t = across;
                let tri = self.triangles[t as usize];
                let (Some(ir), Some(il)) = (tri.index_of(right), tri.index_of(left)) else {
                    return Location::Outside;
                };
                let iz = 3 - ir - il;
                let z = tri.v[iz];
                let (pr, pl, pz) = (self.point(right), self.point(left), self.point(z));
                if orient2d(pr, pz, p) != Orientation::Clockwise
                    && orient2d(pz, pl, p) != Orientation::Clockwise
                {
                    return self.classify(t, p);
                }
                match orient2d(q, p, pz) {
                    Orientation::Collinear => {
                        v = z;
                        continue 'vertex;
                    }
                    Orientation::CounterClockwise => {
                        left = z;
                        across = tri.n[il];
                    }
                    Orientation::Clockwise => {
                        right = z;
                        across = tri.n[ir];
                    }
                }
            }
        }
        Location::Outside
    }

    /// Classifies `p`, known to be inside or on the closed triangle `t`.
    fn classify(&self, t: u32, p: DVec2) -> Location {
        let tri = self.triangles[t as usize];
        let mut on = [false; 3];
        let mut count = 0;
        for (i, flag) in on.iter_mut().enumerate() {
            let a = self.point(tri.v[ccw(i)]);
            let b = self.point(tri.v[cw(i)]);
            if orient2d(a, b, p) == Orientation::Collinear {
                *flag = true;
                count += 1;
            }
        }
        match count {
            0 => Location::Inside(t),
            1 => Location::OnEdge(t, on.iter().position(|&x| x).unwrap_or(0)),
            _ => {
                // On two sides: the vertex they share (the one not opposite either).
                let i = on.iter().position(|&x| !x).unwrap_or(0);
                Location::OnVertex(tri.v[i])
            }
        }
    }

    /// Exhaustive location, used only when a walk exceeds its step bound.
    fn locate_by_scan(&mut self, p: DVec2) -> Location {
        for t in 0..self.triangles.len() as u32 {
            let tri = self.triangles[t as usize];
            if !tri.is_alive() {
                continue;
            }
            let inside = (0..3).all(|i| {
                orient2d(self.point(tri.v[ccw(i)]), self.point(tri.v[cw(i)]), p)
                    != Orientation::Clockwise
            });
            if inside {
                self.last = t;
                return self.classify(t, p);
            }
        }
        Location::Outside
    }
}
