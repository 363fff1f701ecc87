//! Local operations on the table: edge flip, edge lookup, vertex fans and
//! Lawson legalisation (one loop, [`Triangulation::lawson`], for every stage).
//!
//! ```text
//!  flip of the side (a, b) shared by t = (p, a, b) and u = (q, b, a):
//!
//!        b                    b
//!       /|\                  / \
//!      / | \                / u'\
//!     p t|u q     ==>      p-----q
//!      \ | /                \ t'/
//!       \|/                  \ /
//!        a                    a
//!   t' = (p, a, q), u' = (q, b, p)
//! ```

use super::{ccw, cw, Triangle, Triangulation, CONSTRAINED, NO_NEIGHBOR};
use crate::error::MeshError;
use crate::predicates::{incircle, orient2d, CircleSide, Orientation};
use glam::DVec2;

/// The triangles around a vertex, counter-clockwise.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Fan {
    /// Triangles in counter-clockwise order around the vertex.
    pub triangles: Vec<u32>,
    /// True when the fan closes (an interior vertex); false when it starts and
    /// ends at the mesh boundary.
    pub closed: bool,
}

impl Triangulation {
    /// True when the side opposite `v[i]` of `t` is shared with a triangle
    /// whose far vertex lies strictly inside the circumcircle of `t`.
    pub fn edge_is_illegal(&self, t: u32, i: usize) -> bool {
        let tri = self.triangles[t as usize];
        let u = tri.n[i];
        if u == NO_NEIGHBOR {
            return false;
        }
        let Some(j) = self.triangles[u as usize].side_towards(t) else {
            return false;
        };
        let q = self.point(self.triangles[u as usize].v[j]);
        let [a, b, c] = self.corners(t);
        incircle(a, b, c, q) == CircleSide::Inside
    }

    /// Flips the side opposite `v[i]` of `t` (see the module diagram). Returns
    /// the two new triangles `(t', u')`, or `None` when the quadrilateral is
    /// not strictly convex or the side is on the boundary.
    pub fn flip(&mut self, t: u32, i: usize) -> Option<(u32, u32)> {
        let tt = self.triangles[t as usize];
        let u = tt.n[i];
        if u == NO_NEIGHBOR {
            return None;
        }
        let uu = self.triangles[u as usize];
        let j = uu.side_towards(t)?;
        let (p, a, b) = (tt.v[i], tt.v[ccw(i)], tt.v[cw(i)]);
        let q = uu.v[j];
        if uu.v[ccw(j)] != b || uu.v[cw(j)] != a {
            return None;
        }
        let (pp, pa, pb, pq) = (self.point(p), self.point(a), self.point(b), self.point(q));
        if orient2d(pp, pa, pq) != Orientation::CounterClockwise
            || orient2d(pq, pb, pp) != Orientation::CounterClockwise
        {
            return None;
        }
        let ft = self.flags[t as usize];
        let fu = self.flags[u as usize];
        let t_bp = tt.n[ccw(i)];
        let t_pa = tt.n[cw(i)];
        let u_aq = uu.n[ccw(j)];
        let u_qb = uu.n[cw(j)];
        self.triangles[t as usize].v = [p, a, q];
        self.triangles[t as usize].n = [u_aq, u, t_pa];
        self.flags[t as usize] = [fu[ccw(j)], 0, ft[cw(i)]];
        self.triangles[u as usize].v = [q, b, p];
        self.triangles[u as usize].n = [t_bp, t, u_qb];
        self.flags[u as usize] = [ft[ccw(i)], 0, fu[cw(j)]];
        self.relink(u_aq, u, t);
        self.relink(t_bp, t, u);
        self.vertex_triangle[p as usize] = t;
        self.vertex_triangle[a as usize] = t;
        self.vertex_triangle[q as usize] = u;
        self.vertex_triangle[b as usize] = u;
        Some((t, u))
    }

    /// The side (t, i) on the segment (x, y) when a vertex at `p` may
    /// split it ([`Triangulation::split_side`]): the four (or two)
    /// triangles the split makes turn counter-clockwise (p is on the
    /// segment up to rounding, or on its curve: then p lies in the two
    /// triangles' quadrilateral, and no other triangle is crossed).
    pub fn side_for_split(&self, x: u32, y: u32, p: DVec2) -> Option<(u32, usize)> {
        let (t, i) = self.find_edge(x, y).or_else(|| self.find_edge(y, x))?;
        let tr = self.triangle(t);
        let (a, b, apex) = (tr.v[(i + 1) % 3], tr.v[(i + 2) % 3], tr.v[i]);
        let ccw = |u: u32, w: u32| {
            orient2d(p, self.point(u), self.point(w)) == Orientation::CounterClockwise
        };
        if !(ccw(b, apex) && ccw(apex, a)) {
            return None;
        }
        let across = tr.n[i];
        if across != NO_NEIGHBOR {
            let j = self.triangle(across).side_towards(t)?;
            let apex2 = self.triangle(across).v[j];
            if !(ccw(a, apex2) && ccw(apex2, b)) {
                return None;
            }
        }
        Some((t, i))
    }

    /// The triangle holding the directed edge a -> b and the side index of
    /// that edge in it.
    pub fn find_edge(&self, a: u32, b: u32) -> Option<(u32, usize)> {
        let start = self.vertex_triangle[a as usize];
        if start == NO_NEIGHBOR {
            return None;
        }
        let bound = self.triangles.len() + 1;
        // Rotate counter-clockwise, then clockwise from the start if the fan is open.
        for dir in 0..2 {
            let mut t = start;
            for _ in 0..bound {
                let tri = self.triangles[t as usize];
                let k = tri.index_of(a)?;
                if tri.v[ccw(k)] == b {
                    return Some((t, cw(k)));
                }
                let next = if dir == 0 {
                    tri.n[ccw(k)]
                } else {
                    tri.n[cw(k)]
                };
                if next == NO_NEIGHBOR {
                    break;
                }
                if next == start {
                    return None;
                }
                t = next;
            }
        }
        None
    }

    /// The triangles around vertex `v`, counter-clockwise (empty for an
    /// isolated vertex).
    pub fn fan(&self, v: u32) -> Fan {
        let mut fan = Fan::default();
        self.fan_into(v, &mut fan);
        fan
    }

    /// [`Triangulation::fan`] into a reused buffer.
    pub fn fan_into(&self, v: u32, fan: &mut Fan) {
        fan.triangles.clear();
        fan.closed = false;
        let start = self.vertex_triangle[v as usize];
        if start == NO_NEIGHBOR {
            return;
        }
        let bound = self.triangles.len() + 1;
        // Counter-clockwise from the start; an interior vertex comes back to it.
        let mut t = start;
        for _ in 0..bound {
            fan.triangles.push(t);
            let tri = self.triangles[t as usize];
            let Some(k) = tri.index_of(v) else { return };
            let next = tri.n[ccw(k)];
            if next == start {
                fan.closed = true;
                return;
            }
            if next == NO_NEIGHBOR {
                break;
            }
            t = next;
        }
        // Open fan: add the triangles clockwise of the start, in front.
        let ccw_part = fan.triangles.len();
        let mut t = start;
        for _ in 0..bound {
            let tri = self.triangles[t as usize];
            let Some(k) = tri.index_of(v) else { break };
            let prev = tri.n[cw(k)];
            if prev == NO_NEIGHBOR {
                break;
            }
            fan.triangles.push(prev);
            t = prev;
        }
        fan.triangles[ccw_part..].reverse();
        let cw_part = fan.triangles.len() - ccw_part;
        fan.triangles.rotate_right(cw_part);
    }

    /// The ring of an interior vertex `v`: the other corners of its
    /// triangles, counter-clockwise from its first triangle (`ring[k]` and
    /// `ring[k + 1]` with `v` forming one, as [`Triangulation::fan_into`]
    /// orders them), into a reused buffer. False when `v`'s fan is not
    /// closed or has fewer than three triangles. One walk, no list of the
    /// triangles.
    pub fn ring_into(&self, v: u32, ring: &mut Vec<u32>) -> bool {
        ring.clear();
        let start = self.vertex_triangle[v as usize];
        if start == NO_NEIGHBOR {
            return false;
        }
        let bound = self.triangles.len() + 1;
        let mut t = start;
        for _ in 0..bound {
            let tri = &self.triangles[t as usize];
            // ccw of v's corner.
            let k = if tri.v[0] == v {
                1
            } else if tri.v[1] == v {
                2
            } else if tri.v[2] == v {
                0
            } else {
                return false;
            };
            ring.push(tri.v[k]);
            let next = tri.n[k];
            if next == start {
                return ring.len() >= 3;
            }
            if next == NO_NEIGHBOR {
                return false;
            }
            t = next;
        }
        false
    }

    /// Restores the Delaunay property of every unconstrained edge by Lawson
    /// flips. Returns the number of flips; a flip budget of
    /// [`FLIPS_PER_TRIANGLE`] per triangle that runs out (which would be a
    /// bug: Lawson's flips terminate) is reported as
    /// [`MeshError::LimitReached`] for `stage`.
    pub fn legalize(&mut self, stage: &'static str) -> Result<usize, MeshError> {
        // About 1.5 interior edges per triangle: reserve once, no doubling.
        let mut stack: Vec<(u32, u8)> = Vec::with_capacity(self.triangles.len() * 3 / 2 + 16);
        for t in 0..self.triangles.len() as u32 {
            let tri = self.triangles[t as usize];
            if !tri.is_alive() {
                continue;
            }
            for i in 0..3 {
                if tri.n[i] != NO_NEIGHBOR && tri.n[i] > t {
                    stack.push((t, i as u8));
                }
            }
        }
        self.settle(&mut stack, stage, None)
    }

    /// [`Triangulation::legalize`] for a Delaunay table in which only the
    /// vertices `moved` have moved: the sides of their triangles are the
    /// only ones whose Delaunay test can have changed. With `touched`, the
    /// triangles the flips rewrote are appended to it (each flip's two).
    /// Few moved vertices are visited fan by fan
    /// ([`Triangulation::legalize_fans`]); many, by one pass over the table
    /// ([`Triangulation::legalize_scanned`], on up to `threads` threads
    /// for a large table). Both end at the Delaunay
    /// table of the new positions (the same triangles, up to ties of
    /// cocircular points, not always in the same slots, so that later
    /// stages that go by slot may differ), and which one runs depends on
    /// the counts alone.
    pub fn legalize_around(
        &mut self,
        moved: &[u32],
        stage: &'static str,
        touched: Option<&mut Vec<u32>>,
        threads: usize,
    ) -> Result<usize, MeshError> {
        if moved.len().saturating_mul(SCAN_BELOW_TRIANGLES_PER_MOVED) >= self.triangles.len() {
            self.legalize_scanned(moved, stage, touched, threads)
        } else {
            self.legalize_fans(moved, stage, touched)
        }
    }

    /// [`Triangulation::legalize_around`] from the fans of the moved
    /// vertices: every side of their triangles on the Lawson stack, each
    /// once.
    pub(super) fn legalize_fans(
        &mut self,
        moved: &[u32],
        stage: &'static str,
        touched: Option<&mut Vec<u32>>,
    ) -> Result<usize, MeshError> {
        let mut stack: Vec<(u32, u8)> = Vec::with_capacity(moved.len() * 18);
        let mut fan = Fan::default();
        for &v in moved {
            self.fan_into(v, &mut fan);
            for &t in &fan.triangles {
                stack.extend_from_slice(&[(t, 0), (t, 1), (t, 2)]);
            }
        }
        self.drop_repeated_sides(&mut stack);
        self.settle(&mut stack, stage, touched)
    }

    /// [`Triangulation::legalize_around`] by one pass over the triangles,
    /// for many moved vertices: the sides whose Delaunay test involves a
    /// moved vertex (a side of a triangle with a moved corner) are tested
    /// once each, in slot order, and only those found illegal go on the
    /// Lawson stack, the first popped first. Walking every moved vertex's
    /// fan and dropping the repeated sides costs more than the tests
    /// themselves once the moved vertices are a good part of the table
    /// (the quality method's smoothing moves most nodes of a graded mesh,
    /// and flips a few dozen sides: on ratio_ortho the fans' way took 4 %
    /// of the meshing time). A side left off the stack is legal, and stays
    /// so until a flip rewrites one of its triangles, which pushes it again.
    pub(super) fn legalize_scanned(
        &mut self,
        moved: &[u32],
        stage: &'static str,
        touched: Option<&mut Vec<u32>>,
        threads: usize,
    ) -> Result<usize, MeshError> {
        let mut is_moved = vec![false; self.points.len()];
        for &v in moved {
            if let Some(m) = is_moved.get_mut(v as usize) {
                *m = true;
            }
        }
        let slots = self.triangles.len();
        let parts = if slots >= SCAN_PARALLEL_FROM {
            threads.clamp(1, 8)
        } else {
            1
        };
        // The slots in `parts` runs, each scanned on a thread of its own
        // (a thread that cannot be started, or fails, leaves its run to this
        // one); the runs' sides in slot order, as one scan finds them.
        let run = slots.div_ceil(parts).max(1);
        let table = &*self;
        let is_moved = &is_moved;
        let scan = move |from: usize| table.illegal_sides(is_moved, from..(from + run).min(slots));
        let mut stack: Vec<(u32, u8)> = if parts == 1 {
            scan(0)
        } else {
            std::thread::scope(|scope| {
                let others: Vec<_> = (1..parts)
                    .map(|k| {
                        std::thread::Builder::new()
                            .name("psmesh-flips".into())
                            .spawn_scoped(scope, move || scan(k * run))
                    })
                    .collect();
                let mut found = scan(0);
                for (k, handle) in others.into_iter().enumerate() {
                    let part = handle.ok().and_then(|h| h.join().ok());
                    found.extend(part.unwrap_or_else(|| scan((k + 1) * run)));
                }
                found
            })
        };
        stack.reverse();
        self.settle(&mut stack, stage, touched)
    }

    /// The sides of the triangles in `slots` whose Delaunay test involves a
    /// vertex marked in `is_moved` and fails, by slot: each side once,
    /// from its lower slot or from the only one of its two triangles with a
    /// moved corner (see [`Triangulation::legalize_scanned`]).
    fn illegal_sides(&self, is_moved: &[bool], slots: std::ops::Range<usize>) -> Vec<(u32, u8)> {
        let has_moved = |t: &Triangle| t.v.iter().any(|&v| is_moved[v as usize]);
        let mut sides = Vec::new();
        for t in slots {
            let tri = &self.triangles[t];
            if !tri.is_alive() || !has_moved(tri) {
                continue;
            }
            let t = t as u32;
            for i in 0..3 {
                let u = tri.n[i];
                if u == NO_NEIGHBOR || self.flags[t as usize][i] & CONSTRAINED != 0 {
                    continue;
                }
                if (u > t || !has_moved(&self.triangles[u as usize])) && self.edge_is_illegal(t, i)
                {
                    sides.push((t, i as u8));
                }
            }
        }
        sides
    }

    /// Keeps, of the entries of a Lawson stack that name one side (from
    /// either of its triangles), only the one popped first, and drops the
    /// sides no pass could flip (constrained or on the boundary). The pass
    /// then makes the same flips in the same order: when a dropped copy would
    /// have been popped, either neither triangle of its side has changed and
    /// the kept copy has already found the side legal, or one has, and every
    /// side of a triangle a flip rewrites is pushed again by that flip and
    /// settled before the pass gets back down the stack to the copy.
    fn drop_repeated_sides(&self, stack: &mut Vec<(u32, u8)>) {
        let mut seen = vec![0u8; self.triangles.len()];
        let mut kept = stack.len();
        for k in (0..stack.len()).rev() {
            let (t, i) = stack[k];
            let bit = 1u8 << i;
            if seen[t as usize] & bit != 0 {
                continue;
            }
            let tri = &self.triangles[t as usize];
            let u = tri.n[i as usize];
            seen[t as usize] |= bit;
            if u == NO_NEIGHBOR || self.flags[t as usize][i as usize] & CONSTRAINED != 0 {
                continue;
            }
            if let Some(j) = self.triangles[u as usize].side_towards(t) {
                seen[u as usize] |= 1u8 << j;
            }
            kept -= 1;
            stack[kept] = (t, i);
        }
        stack.drain(..kept);
    }

    /// [`Triangulation::lawson`] over every side of `stack`, a flip budget
    /// that runs out reported as [`MeshError::LimitReached`] for `stage`.
    fn settle(
        &mut self,
        stack: &mut Vec<(u32, u8)>,
        stage: &'static str,
        touched: Option<&mut Vec<u32>>,
    ) -> Result<usize, MeshError> {
        self.lawson(stack, Focus::All, touched)
            .map_err(|flips| MeshError::LimitReached {
                stage,
                detail: format!("Delaunay flips did not settle after {flips} flips"),
            })
    }

    /// The one Lawson loop: pops sides from `stack`, flips each that is
    /// unconstrained and not locally Delaunay, and pushes the sides the flip
    /// exposed. With [`Focus::All`] an entry `(t, i)` is side `i` of `t` and
    /// a flip exposes the four outer sides; with [`Focus::Around`]`(v)` an
    /// entry names a triangle of `v` whose side opposite `v` is examined, and
    /// a flip exposes the two new sides opposite `v` (the star of a point
    /// just inserted). Triangles a flip changes are appended to `touched`.
    /// Returns the flip count, or `Err(flips)` when the budget of
    /// [`FLIPS_PER_TRIANGLE`] per triangle ran out.
    pub(crate) fn lawson(
        &mut self,
        stack: &mut Vec<(u32, u8)>,
        focus: Focus,
        mut touched: Option<&mut Vec<u32>>,
    ) -> Result<usize, usize> {
        let budget = FLIPS_PER_TRIANGLE.saturating_mul(self.triangles.len() + 16);
        let mut flips = 0usize;
        while let Some((t, side)) = stack.pop() {
            let tri = self.triangles[t as usize];
            let i = match focus {
                Focus::All => side as usize,
                Focus::Around(v) => match tri.index_of(v) {
                    Some(i) => i,
                    None => continue,
                },
            };
            if !tri.is_alive() || tri.n[i] == NO_NEIGHBOR {
                continue;
            }
            if self.flags[t as usize][i] & CONSTRAINED != 0 || !self.edge_is_illegal(t, i) {
                continue;
            }
            if let Some((t1, t2)) = self.flip(t, i) {
                flips += 1;
                if flips > budget {
                    return Err(flips);
                }
                match focus {
                    Focus::All => stack.extend_from_slice(&[(t1, 0), (t1, 2), (t2, 0), (t2, 2)]),
                    Focus::Around(_) => stack.extend_from_slice(&[(t1, 0), (t2, 0)]),
                }
                if let Some(list) = touched.as_deref_mut() {
                    list.extend_from_slice(&[t1, t2]);
                }
            }
        }
        Ok(flips)
    }
}

/// [`Triangulation::legalize_around`] scans the table
/// ([`Triangulation::legalize_scanned`]) when it has fewer than this many
/// triangle slots per moved vertex: a vertex's fan is about six
/// triangles, each side in two of them.
const SCAN_BELOW_TRIANGLES_PER_MOVED: usize = 16;

/// [`Triangulation::legalize_scanned`] scans on several threads from this
/// many triangle slots on.
pub(super) const SCAN_PARALLEL_FROM: usize = 65_536;

/// Flip budget of a Lawson pass, per triangle of the table.
pub const FLIPS_PER_TRIANGLE: usize = 64;

/// Which sides a Lawson pass examines (see [`Triangulation::lawson`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Focus {
    /// Every side pushed.
    All,
    /// The sides opposite this vertex.
    Around(u32),
}
