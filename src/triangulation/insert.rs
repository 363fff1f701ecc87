//! Bowyer-Watson insertion (III.D steps 2-4).
//!
//! ```text
//!   cavity: triangles whose circumcircle          re-triangulation: every
//!   strictly contains p, grown from the           boundary edge (a, b) of the
//!   triangle holding p across edges that          cavity gives a triangle
//!   are not constrained                           (p, a, b)
//!
//!        a-------b                                      a-------b
//!       / \  x  / \                                    / \     / \
//!      /  x\   / x \                                  /   \   /   \
//!     c-----\ / ----d                                c-----\ /-----d
//!      \  x  p   x /                                  \----- p ----/
//!       \   / \   /                                    \   / \   /
//!        e-------f                                      e-------f
//! ```
//!
//! Insertion is split into [`Triangulation::prepare_cavity`], which only
//! reads the table, and [`Triangulation::commit_cavity`], so that a caller
//! can look at the would-be neighbours of p (the cavity's boundary vertices)
//! and decline the point. In an unconstrained Delaunay triangulation the
//! cavity is always star-shaped from p. Next to constrained edges it may not
//! be; then insertion falls back to splitting the triangle and flipping
//! (Lawson), which is always valid.

use super::ops::Focus;
use super::{ccw, cw, Location, Triangle, Triangulation, CONSTRAINED, NO_NEIGHBOR};
use crate::error::MeshError;
use crate::predicates::{incircle, orient2d, CircleSide, Orientation};
use glam::DVec2;

/// Why a point was not inserted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InsertError {
    /// The point coincides with existing vertex `existing`.
    Duplicate {
        /// The vertex already there.
        existing: u32,
    },
    /// The point lies outside the triangulated region.
    Outside,
    /// The Lawson flips after a split did not settle within their budget
    /// (a bug: they always terminate); the table is valid but not Delaunay.
    FlipsDidNotSettle {
        /// Flips made before the budget ran out.
        flips: usize,
    },
}

/// One edge of the cavity boundary, counter-clockwise as seen from inside.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct CavityEdge {
    pub a: u32,
    pub b: u32,
    /// Triangle outside the cavity across (a, b), or NO_NEIGHBOR.
    pub outside: u32,
    pub flags: u8,
    pub domain: i32,
}

/// A side of a cavity triangle that may be a boundary edge of the cavity,
/// as [`Triangulation::prepare_cavity_unless`] shows it to its caller:
/// the new triangle would be (p, a, b).
#[derive(Debug, Clone, Copy)]
pub(crate) struct CavityEdgeView {
    /// Position of the edge's first end (counter-clockwise from inside).
    pub a: DVec2,
    /// Position of its second end.
    pub b: DVec2,
    /// Point spacing of the first end (each vertex of the cavity's
    /// boundary is the first end of one of its edges).
    pub spacing_a: f64,
    /// The edge's flags.
    pub flags: u8,
    /// True for a constrained edge on whose line p lies: the cavity grows
    /// across it and splits it ([`Triangulation::cavity_splits_constrained`]).
    pub splits: bool,
}

/// Cavities with at most this many boundary edges are searched linearly on
/// commit.
const SMALL_CAVITY: usize = 16;

/// Reused buffers: no allocation per insertion once warmed up.
#[derive(Debug, Clone, Default)]
pub(crate) struct Scratch {
    pub cavity: Vec<u32>,
    pub stack: Vec<u32>,
    pub boundary: Vec<CavityEdge>,
    /// Vertices at the ends of constrained edges that p splits: the new
    /// edges from p to them stay constrained.
    pub split_ends: Vec<(u32, u8)>,
    /// New triangle whose boundary edge starts at a given vertex.
    pub starts_at: Vec<(u32, u32)>,
    pub new_triangles: Vec<u32>,
    pub flip_stack: Vec<(u32, u8)>,
}

impl Triangulation {
    /// Inserts vertex `v` (already pushed with [`Triangulation::push_vertex`])
    /// at its position: walk, cavity, re-triangulation.
    pub fn insert_vertex(&mut self, v: u32) -> Result<(), InsertError> {
        let p = self.point(v);
        let t = match self.locate(p) {
            Location::Inside(t) | Location::OnEdge(t, _) => t,
            Location::OnVertex(existing) => return Err(InsertError::Duplicate { existing }),
            Location::Outside => return Err(InsertError::Outside),
        };
        self.insert_vertex_in(v, t)
    }

    /// [`Triangulation::insert_vertex`] for a stage of the mesher: each
    /// [`InsertError`] becomes the [`MeshError`] that names `stage`.
    pub fn insert_for_stage(&mut self, v: u32, stage: &'static str) -> Result<(), MeshError> {
        self.insert_vertex(v)
            .map_err(|e| self.stage_error(v, e, stage))
    }

    /// The [`MeshError`] naming `stage` for the failed insertion of `v`.
    pub(super) fn stage_error(&self, v: u32, e: InsertError, stage: &'static str) -> MeshError {
        match e {
            InsertError::Duplicate { existing } => MeshError::CoincidentNodes {
                x: self.point(v).x,
                y: self.point(v).y,
                detail: format!("a generated node coincides with node {existing}"),
            },
            InsertError::Outside => MeshError::Internal {
                stage,
                detail: "a point fell outside the bounding rectangle".into(),
            },
            InsertError::FlipsDidNotSettle { flips } => MeshError::LimitReached {
                stage,
                detail: format!("Delaunay flips did not settle after {flips} flips"),
            },
        }
    }

    /// Inserts vertex `v`, known to lie in the closed triangle `t` and not on
    /// one of its vertices.
    pub fn insert_vertex_in(&mut self, v: u32, t: u32) -> Result<(), InsertError> {
        if !self.prepare_cavity(self.point(v), t) {
            self.insert_by_flips(v, t)
        } else {
            self.commit_cavity(v);
            Ok(())
        }
    }

    /// Computes the cavity of point `p` starting at triangle `t` (which must
    /// contain it) without changing the table. Returns false when the cavity
    /// is not star-shaped from `p` (possible only next to constrained edges).
    pub(crate) fn prepare_cavity(&mut self, p: DVec2, t: u32) -> bool {
        self.prepare_cavity_unless(p, t, |_| false)
    }

    /// [`Triangulation::prepare_cavity`] for a caller that declines `p`
    /// when one of the cavity's boundary edges fails a test of its own, or
    /// when the cavity splits a constrained edge: `declines` sees every edge
    /// that can end on the boundary, and every constrained edge the growth
    /// crosses (`splits`), as soon as the growth meets it, and the first
    /// one it declines stops the growth (then false, with the cavity left
    /// unfinished). Each boundary edge of a cavity that is star-shaped is
    /// seen (once); an edge seen may yet turn out inside a cavity that is
    /// not (a constrained edge reached from both sides), which the caller
    /// declines anyway. So the answer is `prepare_cavity(p, t)` and no edge
    /// declined, without growing to the end a cavity that a near edge
    /// already rules out: a point in the circumcircles of a long fan of
    /// thin triangles, or on the line of a row of constrained edges.
    pub(crate) fn prepare_cavity_unless(
        &mut self,
        p: DVec2,
        t: u32,
        mut declines: impl FnMut(&CavityEdgeView) -> bool,
    ) -> bool {
        if self.mark.len() < self.triangles.len() {
            self.mark.resize(self.triangles.len(), 0); // after release_scratch
        }
        self.stamp = self.stamp.wrapping_add(2);
        if self.stamp == 0 || self.stamp == u32::MAX {
            self.mark.iter_mut().for_each(|m| *m = 0);
            self.stamp = 2;
        }
        let inside = self.stamp;
        let outside = self.stamp + 1;
        let sc = &mut self.scratch;
        sc.cavity.clear();
        sc.stack.clear();
        sc.boundary.clear();
        sc.split_ends.clear();
        // The table's arrays as slices, read once: the loops below touch
        // them a few dozen times per point.
        let triangles = &self.triangles[..];
        let flags = &self.flags[..];
        let points = &self.points[..];
        let spacing = &self.spacing[..];
        let mark = &mut self.mark[..];
        let point = |v: u32| points[v as usize];
        // Side `i` of `tri` as the caller's test sees it.
        let view = |tri: &Triangle, i: usize, f: u8| {
            let (a, b) = (tri.v[ccw(i)], tri.v[cw(i)]);
            CavityEdgeView {
                a: point(a),
                b: point(b),
                spacing_a: spacing[a as usize],
                flags: f,
                splits: false,
            }
        };
        mark[t as usize] = inside;
        sc.cavity.push(t);
        sc.stack.push(t);
        let mut ok = true;
        // Phase 1: grow the cavity across unconstrained edges (and across a
        // constrained edge only when p lies on it, which splits it).
        while let Some(c) = sc.stack.pop() {
            let tri = triangles[c as usize];
            let side_flags = flags[c as usize];
            for (i, &f) in side_flags.iter().enumerate() {
                let nb = tri.n[i];
                if nb == NO_NEIGHBOR {
                    if declines(&view(&tri, i, f)) {
                        return false;
                    }
                    continue;
                }
                let m = mark[nb as usize];
                if m == inside {
                    continue;
                }
                if m == outside {
                    if declines(&view(&tri, i, f)) {
                        return false;
                    }
                    continue;
                }
                if f & CONSTRAINED != 0 {
                    let (a, b) = (tri.v[ccw(i)], tri.v[cw(i)]);
                    if orient2d(point(a), point(b), p) != Orientation::Collinear {
                        if declines(&view(&tri, i, f)) {
                            return false;
                        }
                        continue;
                    }
                    // p lies on this constrained edge: it is split in two.
                    let mut split = view(&tri, i, f);
                    split.splits = true;
                    if declines(&split) {
                        return false;
                    }
                    sc.split_ends.push((a, f));
                    sc.split_ends.push((b, f));
                } else {
                    let v = triangles[nb as usize].v;
                    if incircle(point(v[0]), point(v[1]), point(v[2]), p) != CircleSide::Inside {
                        mark[nb as usize] = outside;
                        if declines(&view(&tri, i, f)) {
                            return false;
                        }
                        continue;
                    }
                }
                mark[nb as usize] = inside;
                sc.cavity.push(nb);
                sc.stack.push(nb);
            }
        }
        // Phase 2: the boundary edges, each checked to face p.
        for &c in &sc.cavity {
            let tri = triangles[c as usize];
            let side_flags = flags[c as usize];
            let domain = self.domain[c as usize];
            for (i, &f) in side_flags.iter().enumerate() {
                let nb = tri.n[i];
                let (a, b) = (tri.v[ccw(i)], tri.v[cw(i)]);
                let internal = nb != NO_NEIGHBOR && mark[nb as usize] == inside;
                if internal {
                    if f & CONSTRAINED != 0 {
                        let on = orient2d(point(a), point(b), p) == Orientation::Collinear;
                        if !on {
                            ok = false; // a constrained edge would be swallowed
                        }
                    }
                    continue;
                }
                if orient2d(point(a), point(b), p) != Orientation::CounterClockwise {
                    ok = false;
                }
                sc.boundary.push(CavityEdge {
                    a,
                    b,
                    outside: nb,
                    flags: f,
                    domain,
                });
            }
        }
        if sc.boundary.len() != sc.cavity.len() + 2 {
            ok = false; // not a topological disc
        }
        ok
    }

    /// The vertices on the boundary of the cavity last prepared: the future
    /// neighbours of the new point.
    pub(crate) fn cavity_vertices(&self) -> impl Iterator<Item = u32> + '_ {
        self.scratch.boundary.iter().map(|e| e.a)
    }

    /// True when the cavity last prepared splits a constrained edge (its point
    /// lies on one): a stage that adds only interior points declines it.
    pub(crate) fn cavity_splits_constrained(&self) -> bool {
        !self.scratch.split_ends.is_empty()
    }

    /// The triangles of the cavity last prepared (before a commit: the
    /// triangles the new point's fan replaces).
    pub(crate) fn cavity_triangles(&self) -> &[u32] {
        &self.scratch.cavity
    }

    /// The boundary edges (a, b) of the cavity last prepared, with their
    /// flags: each becomes the triangle (p, a, b) on commit.
    pub(crate) fn cavity_edges(&self) -> impl Iterator<Item = (u32, u32, u8)> + '_ {
        self.scratch.boundary.iter().map(|e| (e.a, e.b, e.flags))
    }

    /// Re-triangulates the cavity last prepared around vertex `v`, which must
    /// be at the point the cavity was prepared for.
    pub(crate) fn commit_cavity(&mut self, v: u32) {
        let mut sc = std::mem::take(&mut self.scratch);
        sc.new_triangles.clear();
        sc.starts_at.clear();
        let reuse = sc.cavity.len();
        for (k, e) in sc.boundary.iter().enumerate() {
            let t = if k < reuse {
                sc.cavity[k]
            } else {
                self.alloc_triangle()
            };
            sc.new_triangles.push(t);
            sc.starts_at.push((e.a, t));
        }
        // A cavity has a handful of boundary edges: a linear search beats
        // sorting them; a large one is sorted and searched by halving.
        let sorted = sc.starts_at.len() > SMALL_CAVITY;
        if sorted {
            sc.starts_at.sort_unstable_by_key(|&(a, _)| a);
        }
        let find = |starts: &[(u32, u32)], a: u32| -> u32 {
            if !sorted {
                return starts
                    .iter()
                    .find(|&&(x, _)| x == a)
                    .map_or(NO_NEIGHBOR, |&(_, t)| t);
            }
            match starts.binary_search_by_key(&a, |&(x, _)| x) {
                Ok(k) => starts[k].1,
                Err(_) => NO_NEIGHBOR,
            }
        };
        for (k, e) in sc.boundary.iter().enumerate() {
            let t = sc.new_triangles[k];
            // (v, a, b): side 0 = (a, b) faces outside, side 1 = (b, v), side 2 = (v, a).
            // side 1 (b, v) is shared with the triangle whose boundary edge starts at b
            let next = find(&sc.starts_at, e.b);
            let tri = &mut self.triangles[t as usize];
            tri.v = [v, e.a, e.b];
            tri.n[0] = e.outside;
            tri.n[1] = next;
            let mut f = [e.flags, 0, 0];
            for &(end, flags) in &sc.split_ends {
                if end == e.b {
                    f[1] = flags;
                }
                if end == e.a {
                    f[2] = flags;
                }
            }
            self.flags[t as usize] = f;
            self.domain[t as usize] = e.domain;
            if next != NO_NEIGHBOR {
                // the next triangle's side 2 = (v, b) is shared with our side 1
                self.triangles[next as usize].n[2] = t;
            }
            if e.outside != NO_NEIGHBOR {
                let o = &mut self.triangles[e.outside as usize];
                for j in 0..3 {
                    if o.v[ccw(j)] == e.b && o.v[cw(j)] == e.a {
                        o.n[j] = t;
                        break;
                    }
                }
            }
            self.vertex_triangle[e.a as usize] = t;
        }
        if let Some(&t) = sc.new_triangles.first() {
            self.vertex_triangle[v as usize] = t;
            self.last = t;
        }
        self.scratch = sc;
    }

    /// Triangles created by the last commit (or flip insertion).
    pub(crate) fn new_triangles(&self) -> &[u32] {
        &self.scratch.new_triangles
    }

    /// Fallback insertion: split the triangle holding `v` (or the two sharing
    /// the edge it lies on), then restore the constrained Delaunay property by
    /// Lawson flips across unconstrained edges.
    pub(crate) fn insert_by_flips(&mut self, v: u32, t: u32) -> Result<(), InsertError> {
        let p = self.point(v);
        let tri = self.triangles[t as usize];
        let mut on_side = None;
        for i in 0..3 {
            if orient2d(self.point(tri.v[ccw(i)]), self.point(tri.v[cw(i)]), p)
                == Orientation::Collinear
            {
                on_side = Some(i);
            }
        }
        self.split_and_flip(v, t, on_side)
    }

    /// Splits side `i` of triangle `t` (and the triangle across it, if any)
    /// at vertex `v`, which the caller has placed on that side, up to
    /// rounding: both halves keep the side's flags, so a constrained segment
    /// becomes two. Then the Lawson flips around `v`, as in
    /// [`Triangulation::insert_by_flips`]. The caller checks that `v` is
    /// strictly inside the two angles at the side's ends, so that the four
    /// new triangles are counter-clockwise.
    pub(crate) fn split_side(&mut self, v: u32, t: u32, i: usize) -> Result<(), InsertError> {
        self.split_and_flip(v, t, Some(i))
    }

    fn split_and_flip(
        &mut self,
        v: u32,
        t: u32,
        on_side: Option<usize>,
    ) -> Result<(), InsertError> {
        let mut created: Vec<u32> = Vec::with_capacity(4);
        match on_side {
            None => self.split_triangle(v, t, &mut created),
            Some(i) => self.split_edge(v, t, i, &mut created),
        }
        // Lawson flips across the sides opposite v.
        let mut stack = std::mem::take(&mut self.scratch.flip_stack);
        stack.clear();
        for &c in &created {
            stack.push((c, 0));
        }
        let mut all_new = created.clone();
        let settled = self.lawson(&mut stack, Focus::Around(v), Some(&mut all_new));
        all_new.sort_unstable();
        all_new.dedup();
        self.scratch.flip_stack = stack;
        self.scratch.new_triangles.clear();
        self.scratch.new_triangles.extend_from_slice(&all_new);
        self.vertex_triangle[v as usize] = created[0];
        self.last = created[0];
        match settled {
            Ok(_) => Ok(()),
            Err(flips) => Err(InsertError::FlipsDidNotSettle { flips }),
        }
    }

    /// Splits triangle `t` into three around interior vertex `v`.
    ///
    /// ```text
    ///            c                       c
    ///           / \                     /|\
    ///          /   \                   / | \
    ///         /  v  \      ==>        / t1|t \     t  = (v, b, c)
    ///        /   .   \               /  .v.  \    t1 = (v, c, a)
    ///       /         \             / .  t2 . \   t2 = (v, a, b)
    ///      a-----------b           a-----------b
    /// ```
    fn split_triangle(&mut self, v: u32, t: u32, created: &mut Vec<u32>) {
        let tri = self.triangles[t as usize];
        let f = self.flags[t as usize];
        let d = self.domain[t as usize];
        let t1 = self.alloc_triangle();
        let t2 = self.alloc_triangle();
        let [a, b, c] = tri.v;
        // t: (v, b, c) opposite-v side = old side 0; t1: (v, c, a) = old side 1; t2: (v, a, b) = old side 2
        self.triangles[t as usize] = super::Triangle {
            v: [v, b, c],
            n: [tri.n[0], t1, t2],
        };
        self.triangles[t1 as usize] = super::Triangle {
            v: [v, c, a],
            n: [tri.n[1], t2, t],
        };
        self.triangles[t2 as usize] = super::Triangle {
            v: [v, a, b],
            n: [tri.n[2], t, t1],
        };
        self.flags[t as usize] = [f[0], 0, 0];
        self.flags[t1 as usize] = [f[1], 0, 0];
        self.flags[t2 as usize] = [f[2], 0, 0];
        self.domain[t1 as usize] = d;
        self.domain[t2 as usize] = d;
        self.relink(tri.n[1], t, t1);
        self.relink(tri.n[2], t, t2);
        self.vertex_triangle[a as usize] = t1;
        self.vertex_triangle[b as usize] = t;
        self.vertex_triangle[c as usize] = t;
        created.extend_from_slice(&[t, t1, t2]);
    }

    /// Splits the edge opposite `v[i]` of `t` (and the triangle across it) at
    /// vertex `v`; a constrained edge stays constrained in both halves.
    ///
    /// ```text
    ///            apex                      apex
    ///            /  \                      /|\
    ///           / t  \                    / | \         t  = (v, b, apex)
    ///          /      \                  /t1| t \        t1 = (v, apex, a)
    ///         a---v----b       ==>       a---v---b       nb = (v, a, apex2)
    ///          \  nb  /                   \nb| t3/        t3 = (v, apex2, b)
    ///           \    /                     \ | /
    ///            apex2                     apex2
    /// ```
    fn split_edge(&mut self, v: u32, t: u32, i: usize, created: &mut Vec<u32>) {
        let tri = self.triangles[t as usize];
        let ft = self.flags[t as usize];
        let dt = self.domain[t as usize];
        let edge_flags = ft[i];
        let apex = tri.v[i];
        let a = tri.v[ccw(i)];
        let b = tri.v[cw(i)];
        let nb = tri.n[i];
        // t becomes (v, b, apex), t1 = (v, apex, a)
        let t1 = self.alloc_triangle();
        let n_ab = tri.n[cw(i)]; // across (apex, a)
        let n_ba = tri.n[ccw(i)]; // across (b, apex)
        self.triangles[t as usize] = super::Triangle {
            v: [v, b, apex],
            n: [n_ba, t1, NO_NEIGHBOR],
        };
        self.triangles[t1 as usize] = super::Triangle {
            v: [v, apex, a],
            n: [n_ab, NO_NEIGHBOR, t],
        };
        self.flags[t as usize] = [ft[ccw(i)], 0, edge_flags];
        self.flags[t1 as usize] = [ft[cw(i)], edge_flags, 0];
        self.domain[t1 as usize] = dt;
        self.relink(n_ab, t, t1);
        self.vertex_triangle[a as usize] = t1;
        self.vertex_triangle[b as usize] = t;
        self.vertex_triangle[apex as usize] = t;
        created.extend_from_slice(&[t, t1]);
        if nb == NO_NEIGHBOR {
            return;
        }
        let other = self.triangles[nb as usize];
        let fo = self.flags[nb as usize];
        let d_o = self.domain[nb as usize];
        let j = match other.side_towards(t) {
            Some(j) => j,
            None => return,
        };
        let apex2 = other.v[j]; // other = (apex2, b, a)
        let n_o_b = other.n[cw(j)]; // across (apex2, b), side opposite a
        let n_o_a = other.n[ccw(j)]; // across (a, apex2), side opposite b
                                     // nb becomes (v, a, apex2), t3 = (v, apex2, b)
        let t3 = self.alloc_triangle();
        self.triangles[nb as usize] = super::Triangle {
            v: [v, a, apex2],
            n: [n_o_a, t3, t1],
        };
        self.triangles[t3 as usize] = super::Triangle {
            v: [v, apex2, b],
            n: [n_o_b, t, nb],
        };
        self.flags[nb as usize] = [fo[ccw(j)], 0, edge_flags];
        self.flags[t3 as usize] = [fo[cw(j)], edge_flags, 0];
        self.domain[t3 as usize] = d_o;
        self.relink(n_o_b, nb, t3);
        // close the links across the split halves
        self.triangles[t as usize].n[2] = t3; // t side (v, b) <-> t3 side (b, v)
        self.triangles[t1 as usize].n[1] = nb; // t1 side (a, v) <-> nb side (v, a)
        self.vertex_triangle[apex2 as usize] = nb;
        created.extend_from_slice(&[nb, t3]);
    }
}
