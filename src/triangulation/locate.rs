//! Walking point location (III.D step 1): from the last triangle touched,
//! step across an edge that has the point on its far side ("right-hand rule"
//! with exact orientation), choosing among such edges pseudo-randomly so the
//! walk cannot cycle. A walk longer than the table falls back to a scan.

use super::{ccw, cw, Triangulation, NO_NEIGHBOR};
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
