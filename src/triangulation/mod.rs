//! The triangle table (the paper's Voronoi-vertex table, III.B and Table I):
//! every triangle stores its three forming points and its three neighbours.
//!
//! ```text
//!              v[2]
//!              /\
//!   n[1] -->  /  \  <-- n[0]       n[i] is the triangle across the edge
//!            /    \                opposite v[i]; vertices run
//!       v[0] ------ v[1]           counter-clockwise.
//!              ^
//!              n[2]
//! ```
//!
//! Topology code takes indices; geometry is looked up with [`Triangulation::point`]
//! (local frame, see [`crate::predicates::LocalFrame`]). Triangle slots freed by
//! removal are marked with [`NO_VERTEX`] and reused; [`Triangulation::compact`]
//! squeezes them out.
//!
//! Every edge may carry flags ([`CONSTRAINED`], [`TRANSPARENT`]) stored per
//! triangle side; both triangles of an edge hold the same flags.

mod batch;
mod extract;
mod insert;
mod locate;
mod ops;
mod remove;
mod reorder;
mod verify;

pub(crate) use insert::CavityEdgeView;
#[cfg(test)]
use insert::InsertError;
pub use locate::Location;
pub use ops::Fan;
pub use remove::NewTriangle;
pub(crate) use reorder::HilbertGrid;

use glam::DVec2;

/// No triangle across this edge (the mesh boundary).
pub const NO_NEIGHBOR: u32 = u32::MAX;
/// No vertex (marks a deleted triangle slot).
pub const NO_VERTEX: u32 = u32::MAX;

/// Edge flag: a constrained edge (a piece of a ring edge or an embedded line);
/// insertion cavities and flips never cross it.
pub const CONSTRAINED: u8 = 1;
/// Edge flag: a constrained edge that does not separate domains (an embedded line).
pub const TRANSPARENT: u8 = 2;

/// What a vertex of the triangle table stands for. The table stores one per
/// vertex, so no stage keeps an array in step with it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VertexKind {
    /// A corner of the bounding rectangle (III.B); never in the output.
    Rectangle,
    /// An input data point.
    Input,
    /// A point added on a boundary edge by eq. (5) and eq. (6).
    Boundary,
    /// A pseudo-point added on a lost edge (III.E.1).
    Pseudo,
    /// An interior point (III.F).
    Interior,
    /// A vertex removed again (a pseudo-point taken out by a removal mode).
    Removed,
}

impl VertexKind {
    /// True for vertices that smoothing must not move.
    pub fn is_fixed(self) -> bool {
        !matches!(self, VertexKind::Interior)
    }
}

/// One entry of the triangle table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Triangle {
    /// Forming points, counter-clockwise.
    pub v: [u32; 3],
    /// `n[i]`: the triangle across the edge opposite `v[i]`, or [`NO_NEIGHBOR`].
    pub n: [u32; 3],
}

impl Triangle {
    /// A deleted slot.
    pub const DEAD: Triangle = Triangle {
        v: [NO_VERTEX; 3],
        n: [NO_NEIGHBOR; 3],
    };

    /// True for a slot that holds a triangle.
    #[inline]
    pub fn is_alive(&self) -> bool {
        self.v[0] != NO_VERTEX
    }

    /// Position (0..3) of vertex `vertex` in this triangle.
    #[inline]
    pub fn index_of(&self, vertex: u32) -> Option<usize> {
        self.v.iter().position(|&x| x == vertex)
    }

    /// Position (0..3) of the side shared with neighbour `t`.
    #[inline]
    pub fn side_towards(&self, t: u32) -> Option<usize> {
        self.n.iter().position(|&x| x == t)
    }
}

/// Next index counter-clockwise in a triangle.
#[inline]
pub(crate) fn ccw(i: usize) -> usize {
    if i == 2 {
        0
    } else {
        i + 1
    }
}

/// Next index clockwise in a triangle.
#[inline]
pub(crate) fn cw(i: usize) -> usize {
    if i == 0 {
        2
    } else {
        i - 1
    }
}

/// The triangle table with its vertices. Its fields are private: stages
/// read it through accessors and change it only through the local operations
/// of this module (insert, split, flip, delete, replace a region), so the
/// links stay symmetric whatever a stage does.
#[derive(Debug, Clone)]
pub struct Triangulation {
    /// Vertex positions in the local frame. Vertices 0..4 are the corners of
    /// the bounding rectangle (III.B).
    points: Vec<DVec2>,
    /// Point spacing of every vertex.
    spacing: Vec<f64>,
    /// What every vertex stands for.
    kind: Vec<VertexKind>,
    /// The triangle table.
    triangles: Vec<Triangle>,
    /// `flags[t][i]`: flags of the side opposite `triangles[t].v[i]`.
    flags: Vec<[u8; 3]>,
    /// Domain id of every triangle (0 while unknown or outside every domain).
    domain: Vec<i32>,
    /// One live triangle incident to each vertex, or [`NO_NEIGHBOR`].
    vertex_triangle: Vec<u32>,
    /// Free triangle slots.
    free: Vec<u32>,
    /// Last triangle touched: where the next walk starts (III.D step 1).
    last: u32,
    /// Per-triangle cavity marks (see `insert`).
    mark: Vec<u32>,
    stamp: u32,
    /// Deterministic pseudo-random state for the stochastic walk.
    rng: u64,
    scratch: insert::Scratch,
}

/// The arrays of a finished table (see [`Triangulation::into_parts`]).
#[derive(Debug)]
pub struct TableParts {
    /// Vertex positions, by vertex id.
    pub points: Vec<DVec2>,
    /// Point spacing, by vertex id.
    pub spacing: Vec<f64>,
    /// The triangle table, by triangle id.
    pub triangles: Vec<Triangle>,
    /// Domain id, by triangle id.
    pub domain: Vec<i32>,
}

/// Number of corner vertices of the bounding rectangle.
pub const RECTANGLE_VERTICES: u32 = 4;

impl Triangulation {
    /// The initial diagram of III.B: a rectangle enclosing `[min, max]` with a
    /// margin, split into two triangles (Table I).
    pub fn with_bounds(min: DVec2, max: DVec2) -> Self {
        let size = (max - min).max_element().max(f64::MIN_POSITIVE);
        let margin = size; // generous: boundary points never come near the corners
        let lo = min - DVec2::splat(margin);
        let hi = max + DVec2::splat(margin);
        let points = vec![
            DVec2::new(lo.x, lo.y),
            DVec2::new(hi.x, lo.y),
            DVec2::new(hi.x, hi.y),
            DVec2::new(lo.x, hi.y),
        ];
        // t0 = (0, 1, 2), t1 = (0, 2, 3); they share the diagonal 0-2, which is
        // opposite vertex 1 in t0 and opposite vertex 3 in t1.
        let triangles = vec![
            Triangle {
                v: [0, 1, 2],
                n: [NO_NEIGHBOR, 1, NO_NEIGHBOR],
            },
            Triangle {
                v: [0, 2, 3],
                n: [NO_NEIGHBOR, NO_NEIGHBOR, 0],
            },
        ];
        Self {
            points,
            spacing: vec![size; 4],
            kind: vec![VertexKind::Rectangle; 4],
            flags: vec![[0; 3]; 2],
            domain: vec![0; 2],
            vertex_triangle: vec![0, 0, 0, 1],
            triangles,
            free: Vec::new(),
            last: 0,
            mark: vec![0; 2],
            stamp: 0,
            rng: 0x9E37_79B9_7F4A_7C15,
            scratch: insert::Scratch::default(),
        }
    }

    /// Number of vertices (including removed ones and the rectangle corners).
    #[inline]
    pub fn vertex_count(&self) -> usize {
        self.points.len()
    }

    /// Number of live triangles.
    #[cfg(test)]
    pub fn live_triangle_count(&self) -> usize {
        self.triangles.len() - self.free.len()
    }

    /// Appends a vertex of kind `kind` without inserting it into the triangulation.
    pub fn push_vertex(&mut self, p: DVec2, spacing: f64, kind: VertexKind) -> u32 {
        self.points.push(p);
        self.spacing.push(spacing);
        self.kind.push(kind);
        self.vertex_triangle.push(NO_NEIGHBOR);
        (self.points.len() - 1) as u32
    }

    /// Takes back the last vertex pushed, `v`, which no triangle uses any
    /// more; false (and nothing changed) when `v` is not the last vertex
    /// or a triangle still names it.
    pub(crate) fn pop_vertex(&mut self, v: u32) -> bool {
        if v as usize + 1 != self.points.len() || self.vertex_triangle[v as usize] != NO_NEIGHBOR {
            return false;
        }
        self.points.pop();
        self.spacing.pop();
        self.kind.pop();
        self.vertex_triangle.pop();
        true
    }

    /// Reserves room for `extra_vertices` more vertices and about twice as many triangles.
    pub fn reserve(&mut self, extra_vertices: usize) {
        self.points.reserve(extra_vertices);
        self.spacing.reserve(extra_vertices);
        self.kind.reserve(extra_vertices);
        self.vertex_triangle.reserve(extra_vertices);
        self.triangles.reserve(2 * extra_vertices);
        self.flags.reserve(2 * extra_vertices);
        self.domain.reserve(2 * extra_vertices);
        self.mark.reserve(2 * extra_vertices);
    }

    /// Position of vertex `v`.
    #[inline]
    pub fn point(&self, v: u32) -> DVec2 {
        self.points[v as usize]
    }

    /// Positions of all vertices, by vertex id.
    #[inline]
    pub fn points(&self) -> &[DVec2] {
        &self.points
    }

    /// Moves every vertex to `positions[v]`. The caller guarantees that every
    /// live triangle stays counter-clockwise (smoothing checks each move; the
    /// change of frame re-checks after it).
    pub fn set_positions(&mut self, positions: &[DVec2]) {
        self.points.copy_from_slice(positions);
    }

    /// Moves vertex `v` to `p` (same guarantee as [`Triangulation::set_positions`]).
    #[inline]
    pub fn set_position(&mut self, v: u32, p: DVec2) {
        self.points[v as usize] = p;
    }

    /// Multiplies every point spacing by `factor` (the change of frame: a
    /// power of two, so exact).
    pub fn scale_spacing(&mut self, factor: f64) {
        self.spacing.iter_mut().for_each(|s| *s *= factor);
    }

    /// Point spacing of vertex `v`.
    #[inline]
    pub fn spacing(&self, v: u32) -> f64 {
        self.spacing[v as usize]
    }

    /// The vertices' positions and kinds, and their spacings to write:
    /// for a pass that sets every vertex's spacing from its position (in
    /// parts, on threads) with no copy of either.
    pub fn spacings_to_set(&mut self) -> (&[DVec2], &[VertexKind], &mut [f64]) {
        (&self.points, &self.kind, &mut self.spacing)
    }

    /// Sets the point spacing of vertex `v` (the gradation lowers it).
    #[inline]
    pub fn set_spacing(&mut self, v: u32, spacing: f64) {
        self.spacing[v as usize] = spacing;
    }

    /// What vertex `v` stands for.
    #[inline]
    pub fn kind(&self, v: u32) -> VertexKind {
        self.kind[v as usize]
    }

    /// Marks vertex `v` as a `kind` (a pseudo-point removed again).
    #[inline]
    pub fn set_kind(&mut self, v: u32, kind: VertexKind) {
        self.kind[v as usize] = kind;
    }

    /// Number of vertices of kind `kind`.
    pub fn count_kind(&self, kind: VertexKind) -> usize {
        self.kind.iter().filter(|&&k| k == kind).count()
    }

    /// Triangle slots and vertices the table has room for without growing
    /// (after [`Triangulation::reserve`]): a stage that keeps arrays in
    /// step with the table reserves them as large.
    #[inline]
    pub(crate) fn capacity(&self) -> (usize, usize) {
        (self.triangles.capacity(), self.points.capacity())
    }

    /// Number of triangle slots (live and dead); triangle ids are below it.
    #[inline]
    pub fn triangle_slots(&self) -> usize {
        self.triangles.len()
    }

    /// Entry `t` of the triangle table (forming points and neighbours).
    #[inline]
    pub fn triangle(&self, t: u32) -> Triangle {
        self.triangles[t as usize]
    }

    /// The whole triangle table, by triangle id (dead slots included).
    #[inline]
    pub fn triangles(&self) -> &[Triangle] {
        &self.triangles
    }

    /// Domain id of triangle `t` (0 while unknown).
    #[inline]
    pub fn domain(&self, t: u32) -> i32 {
        self.domain[t as usize]
    }

    /// Tags triangle `t` with domain `domain`.
    #[inline]
    pub fn set_domain(&mut self, t: u32, domain: i32) {
        self.domain[t as usize] = domain;
    }

    /// Flags of the side opposite `v[i]` of triangle `t`.
    #[inline]
    pub fn edge_flags(&self, t: u32, i: usize) -> u8 {
        self.flags[t as usize][i]
    }

    /// The three corner positions of triangle `t`.
    #[inline]
    pub fn corners(&self, t: u32) -> [DVec2; 3] {
        let v = self.triangles[t as usize].v;
        [self.point(v[0]), self.point(v[1]), self.point(v[2])]
    }

    /// True when the side opposite `v[i]` of `t` is constrained.
    #[cfg(test)]
    pub fn is_constrained(&self, t: u32, i: usize) -> bool {
        self.flags[t as usize][i] & CONSTRAINED != 0
    }

    /// Sets `flags` on the edge opposite `v[i]` of `t`, on both of its triangles.
    pub fn set_edge_flags(&mut self, t: u32, i: usize, flags: u8) {
        self.flags[t as usize][i] = flags;
        let nb = self.triangles[t as usize].n[i];
        if nb != NO_NEIGHBOR {
            if let Some(j) = self.triangles[nb as usize].side_towards(t) {
                self.flags[nb as usize][j] = flags;
            }
        }
    }

    /// Allocates a triangle slot (reusing a freed one first).
    fn alloc_triangle(&mut self) -> u32 {
        if let Some(t) = self.free.pop() {
            t
        } else {
            self.triangles.push(Triangle::DEAD);
            self.flags.push([0; 3]);
            self.domain.push(0);
            self.mark.push(0);
            (self.triangles.len() - 1) as u32
        }
    }

    /// Frees a triangle slot. Neighbours still pointing at it must be fixed by
    /// the operation that calls this.
    fn kill_triangle(&mut self, t: u32) {
        self.triangles[t as usize] = Triangle::DEAD;
        self.flags[t as usize] = [0; 3];
        self.domain[t as usize] = 0;
        self.free.push(t);
    }

    /// In triangle `nb`, replaces the neighbour link `old` by `new`.
    #[inline]
    fn relink(&mut self, nb: u32, old: u32, new: u32) {
        if nb == NO_NEIGHBOR {
            return;
        }
        let tri = &mut self.triangles[nb as usize];
        for k in 0..3 {
            if tri.n[k] == old {
                tri.n[k] = new;
                return;
            }
        }
    }

    /// Iterator over the live triangle indices.
    pub fn live_triangles(&self) -> impl Iterator<Item = u32> + '_ {
        self.triangles
            .iter()
            .enumerate()
            .filter(|(_, t)| t.is_alive())
            .map(|(i, _)| i as u32)
    }

    /// Removes dead slots, renumbering triangles (order of survivors kept).
    pub fn compact(&mut self) {
        let n = self.triangles.len();
        let mut new_index = vec![NO_NEIGHBOR; n];
        let mut next = 0u32;
        for (i, t) in self.triangles.iter().enumerate() {
            if t.is_alive() {
                new_index[i] = next;
                next += 1;
            }
        }
        let mut w = 0usize;
        for r in 0..n {
            if !self.triangles[r].is_alive() {
                continue;
            }
            let mut tri = self.triangles[r];
            for k in 0..3 {
                if tri.n[k] != NO_NEIGHBOR {
                    tri.n[k] = new_index[tri.n[k] as usize];
                }
            }
            self.triangles[w] = tri;
            self.flags[w] = self.flags[r];
            self.domain[w] = self.domain[r];
            w += 1;
        }
        self.triangles.truncate(w);
        self.flags.truncate(w);
        self.domain.truncate(w);
        self.mark.clear();
        self.mark.resize(w, 0);
        self.stamp = 0;
        self.free.clear();
        for vt in self.vertex_triangle.iter_mut() {
            if *vt != NO_NEIGHBOR {
                *vt = new_index[*vt as usize];
            }
        }
        self.last = if w > 0 { 0 } else { NO_NEIGHBOR };
        self.repair_vertex_triangles();
    }

    /// Moves the last live triangles into the free slots and drops the dead
    /// slots at the end, so that none is dead: the triangles of
    /// [`Triangulation::compact`] in another order, in time proportional to
    /// the free slots (where `compact` reads the whole table). The lowest
    /// free slot takes the last live triangle, and so on. No vertex may name
    /// a dead slot as its triangle (a vertex whose triangles all went names
    /// none, as `replace_region` leaves it).
    pub(crate) fn fill_free_slots(&mut self) {
        let mut holes = std::mem::take(&mut self.free);
        holes.sort_unstable();
        holes.dedup();
        let mut next = 0usize;
        loop {
            while self.triangles.last().is_some_and(|t| !t.is_alive()) {
                self.pop_slot();
            }
            let Some(&hole) = holes.get(next) else {
                break;
            };
            next += 1;
            let from = self.triangles.len().wrapping_sub(1);
            if hole as usize >= from || self.triangles[hole as usize].is_alive() {
                continue; // gone with the end, or the last slot itself
            }
            self.move_slot(from as u32, hole);
            self.pop_slot();
        }
        if self.last as usize >= self.triangles.len() {
            self.last = if self.triangles.is_empty() {
                NO_NEIGHBOR
            } else {
                0
            };
        }
    }

    /// Triangle `from` moved into the dead slot `to`: its record, flags,
    /// domain and mark, its neighbours' links and its corners' triangle.
    fn move_slot(&mut self, from: u32, to: u32) {
        let (f, t) = (from as usize, to as usize);
        let tr = self.triangles[f];
        self.triangles[t] = tr;
        self.flags[t] = self.flags[f];
        self.domain[t] = self.domain[f];
        if f < self.mark.len() && t < self.mark.len() {
            self.mark[t] = self.mark[f];
        }
        for nb in tr.n {
            if nb != NO_NEIGHBOR {
                for link in self.triangles[nb as usize].n.iter_mut() {
                    if *link == from {
                        *link = to;
                    }
                }
            }
        }
        for v in tr.v {
            if self.vertex_triangle[v as usize] == from {
                self.vertex_triangle[v as usize] = to;
            }
        }
        if self.last == from {
            self.last = to;
        }
    }

    /// Drops the last slot (dead, or moved away by `move_slot`).
    fn pop_slot(&mut self) {
        self.triangles.pop();
        self.flags.pop();
        self.domain.pop();
        let len = self.triangles.len();
        if self.mark.len() > len {
            self.mark.truncate(len);
        }
    }

    /// Takes the table apart array by array, so that the output can be built
    /// without the table and the output both whole in memory.
    pub fn into_parts(self) -> TableParts {
        TableParts {
            points: self.points,
            spacing: self.spacing,
            triangles: self.triangles,
            domain: self.domain,
        }
    }

    /// Frees the insertion scratch space (cavity marks, buffers, free list)
    /// once no point will be inserted any more; the table stays valid.
    pub fn release_scratch(&mut self) {
        self.mark = Vec::new();
        self.stamp = 0;
        self.scratch = insert::Scratch::default();
        self.free.shrink_to_fit();
    }

    /// Recomputes the incident triangle of every vertex from the table.
    fn repair_vertex_triangles(&mut self) {
        for vt in self.vertex_triangle.iter_mut() {
            *vt = NO_NEIGHBOR;
        }
        for (i, t) in self.triangles.iter().enumerate() {
            if t.is_alive() {
                for &v in &t.v {
                    self.vertex_triangle[v as usize] = i as u32;
                }
            }
        }
    }

    /// Deterministic pseudo-random number (xorshift64*).
    #[inline]
    fn next_random(&mut self) -> u64 {
        let mut x = self.rng;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.rng = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
}

#[cfg(test)]
mod tests;
