//! psmesh's quality method: frontal-Delaunay point placement (after Rebay,
//! as in Gmsh's "Frontal-Delaunay"), followed in the mesher by
//! worst-element smoothing and a clean-up of the triangles below the angle bar.
//!
//! Every triangle is measured by its circumradius R against the circumradius
//! h / sqrt(3) of the equilateral triangle of side h, h the mean spacing of
//! its corners. A triangle is *accepted* when that ratio is below
//! [`ACCEPT_RATIO`]. An unaccepted triangle is *active* when one of its edges
//! is a front edge: constrained (a boundary or an embedded segment) or shared
//! with an accepted triangle. The largest active triangle is taken first; its
//! new point goes on the perpendicular bisector of its front edge, inwards,
//! at the height that makes the new triangle on that edge equilateral of
//! side h, the mean spacing of its three corners ([`APEX_WEIGHT`]), but
//! never beyond the circumcircle of the active triangle:
//!
//! ```text
//!                 C (circumcentre of the active triangle)
//!                 |
//!                 x  new point, at height d = rho + sqrt(rho^2 - p^2)
//!                 |  with rho = clamp(h / sqrt 3, p, (p^2 + q^2) / 2q)
//!        a -------M------- b    front edge, half length p, |MC| = q
//!        ///// accepted or boundary /////
//! ```
//!
//! The point is inserted by Bowyer-Watson only when its cavity is
//! star-shaped (so it lies inside the domain, across no constrained edge),
//! does not split a constrained edge, and keeps every new edge at least
//! [`TOO_CLOSE_FACTOR`] x the spacing long, and does not land in a strip
//! narrower than 2 x [`STRIP_FACTOR`] x the spacing (two constrained edges
//! it would connect to, facing each other, both nearer than that): such a
//! strip is meshed wall to wall. Otherwise the triangle is accepted as it
//! is. The triangles the insertion creates are measured and
//! queued. Every pop removes a triangle or accepts one, and a node budget
//! bounds the loop. The order is the largest size class first (eight per
//! doubling of the ratio, [`SIZE_CLASS_BITS`]), and within a class the
//! Hilbert order of the triangles' centroids, ties to the lower id: nearly
//! the largest first, as a front needs, and each pop next to the last
//! one, whose part of the table is still in cache (a pop by the exact
//! ratio jumps across the domain every time). The result is
//! deterministic.

use super::InteriorCounts;
use crate::error::MeshError;
use crate::predicates::{orient2d, Orientation, GRID_BITS};
use crate::shape::min_angle_deg;
use crate::spacing::FieldCursor;
use crate::triangulation::{
    CavityEdgeView, HilbertGrid, Triangulation, VertexKind, CONSTRAINED, NO_NEIGHBOR,
};
use glam::DVec2;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// A triangle whose circumradius is below this times h / sqrt(3) (the
/// circumradius of the equilateral triangle of side h) is accepted.
pub const ACCEPT_RATIO: f64 = 1.2;

/// A new point closer than this times its spacing to a node it would connect
/// to is declined.
pub const TOO_CLOSE_FACTOR: f64 = 0.55;

/// The weight of the spacing at the apex in the side a new point is placed
/// for: 1/3, the mean spacing of the new triangle's three corners (the two
/// of its front edge and the apex). The apex's spacing is the field's at the
/// point placed for the front edge's spacing alone (one walk of the field
/// per point); the point moves by a fraction of its height from there, so
/// that value is within the gradation's few percent of the field's at the
/// final point, and every interior node gets the field's value at its final
/// position after the smoothing (`respace_interior`). Against the front
/// edge's spacing alone (weight 0), on the shared cases with the default
/// options: mean 2r/R 0.97063 -> 0.97250 on ratio_holes, 0.97452 ->
/// 0.97739 on ratio_ortho, 0.98292 -> 0.98430 on ratio_nested, and higher on
/// every frontal case; the smoothing after it moves ratio_ortho's nodes
/// fewer times (evaluations of the max-min search down by 18 %). Weights 1/4
/// and 0.4 gave less on ratio_holes (0.97227, 0.97124), and querying the
/// field again at the final point less everywhere.
pub const APEX_WEIGHT: f64 = 1.0 / 3.0;

/// A new point closer than this times its spacing to a constrained edge it
/// would connect to is declined (the front edge itself puts its point at
/// 0.87 x the spacing).
pub const NEAR_BOUNDARY_FACTOR: f64 = 0.4;

/// A new point closer than this times its spacing to two constrained edges
/// it would connect to, on opposite sides of it, is declined: it would lie in
/// a strip narrower than about twice this times the spacing, which is
/// meshed best wall to wall (triangles with one side on a wall and their
/// apex on the other), not with a middle row of nodes that halves the
/// triangles' size.
pub const STRIP_FACTOR: f64 = 0.65;

/// Two constrained edges are on opposite sides of a point when the unit
/// vectors from their nearest points to it have a dot product below this
/// (they face each other within 60 degrees).
const OPPOSITE_COS: f64 = -0.5;

/// The unit vector from the point of segment (a, b) nearest to `p` towards
/// `p`, and the distance, or `None` when `p` is on the segment.
fn away_from_segment(p: DVec2, a: DVec2, b: DVec2) -> Option<(DVec2, f64)> {
    let ab = b - a;
    let len2 = ab.length_squared();
    let s = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let d = p - (a + s * ab);
    let dist = d.length();
    (dist > 0.0 && dist.is_finite()).then(|| (d / dist, dist))
}

/// Counts of the frontal stage.
pub type FrontalCounts = InteriorCounts;

/// Circumcentre of (a, b, c) relative to `a`, or `None` for a flat triangle.
pub(crate) fn circumcenter(a: DVec2, b: DVec2, c: DVec2) -> Option<DVec2> {
    let (ab, ac) = (b - a, c - a);
    let d = 2.0 * ab.perp_dot(ac);
    if d == 0.0 || !d.is_finite() {
        return None;
    }
    let (lb, lc) = (ab.length_squared(), ac.length_squared());
    let offset = DVec2::new(ac.y * lb - ab.y * lc, ab.x * lc - ac.x * lb) / d;
    offset.is_finite().then_some(a + offset)
}

/// True when one of the triangles (p, a, b) that committing the cavity last
/// prepared would make has an angle below `limit_deg`.
pub(crate) fn creates_sliver(tri: &Triangulation, p: DVec2, limit_deg: f64) -> bool {
    tri.cavity_edges()
        .any(|(a, b, _)| min_angle_deg(p, tri.point(a), tri.point(b)) < limit_deg)
}

/// A new point is declined when a triangle it would make has a height below
/// this times its spacing: such a nearly flat triangle could tip over when
/// the mesh moves to the user's frame. (A height test, not an angle test:
/// the long thin triangles of the first cavities are fine.) No larger: a
/// fine boundary faced by a far node makes a fan of thin triangles, and the
/// cavity of a point placed next to that boundary reaches along it for
/// tens of spacings; its triangles' heights over the longest side fall to
/// about one over that reach, and at 1/100 the points along a fine wall
/// were declined there, leaving the thin triangles in place (a quarter of
/// the triangles the field asks for, and slivers for the guarantee).
pub const MIN_HEIGHT_FACTOR: f64 = 1e-4;

/// ... and below this in the local frame's units, whatever the spacing:
/// 2^12 cells of its grid ([`GRID_BITS`]).
const MIN_HEIGHT_LOCAL: f64 = 1.0 / (1u64 << (GRID_BITS - 12)) as f64;

/// True when the triangle (p, a, b) has a height below `min_height`.
fn is_flat(p: DVec2, a: DVec2, b: DVec2, min_height: f64) -> bool {
    let twice_area = (a - p).perp_dot(b - p).abs();
    // The longest side, one square root (the root of the largest square is
    // the largest root: both are rounded correctly).
    let longest = a
        .distance_squared(b)
        .max(a.distance_squared(p))
        .max(b.distance_squared(p))
        .sqrt();
    twice_area < min_height * longest
}

/// An entry of the front's queue: (key, triangle, generation of its slot),
/// the largest key first, ties to the lower id; the key is the triangle's
/// size class over the Hilbert index of its centroid ([`queue_key`]).
type Entry = (u64, Reverse<u32>, u32);

/// Size classes per doubling of the size ratio, as bits: 2^3 = 8, classes
/// 9 % apart. Within a class the front is taken in the Hilbert order of
/// the triangles' centroids. Finer classes (2^8 per doubling) order the
/// pops by size more exactly but scatter them: ratio_ortho's frontal stage
/// took 0.43 s against 0.35 s with 2^3, the meshes' smallest angles and
/// mean 2r/R the same within their spread over the class sizes tried (2^2
/// to 2^8).
const SIZE_CLASS_BITS: u32 = 3;

/// The active triangles, in the order of one max-heap of [`Entry`] but
/// split by size class: bucket k holds the entries of class k (the high
/// half of their key, [`Queue::bucket`]), each bucket a heap of its own.
/// A larger key never sits in a lower bucket, so the largest entry is the
/// top of the highest bucket that is not empty. Every pop works on one
/// bucket's heap, a small part of the queue that stays in cache, where a
/// single heap of a million entries misses at every level.
#[derive(Default)]
struct Queue {
    buckets: Vec<BinaryHeap<Entry>>,
    /// Bit k % 64 of word k / 64: bucket k holds an entry.
    occupied: Vec<u64>,
    /// The highest bucket that holds an entry (0 when none does).
    top: usize,
    len: usize,
}

impl Queue {
    /// The bucket of `key`: its size class, the high half.
    fn bucket(key: u64) -> usize {
        (key >> 32) as usize
    }

    fn push(&mut self, entry: Entry) {
        let k = Self::bucket(entry.0);
        if self.buckets.len() <= k {
            self.buckets.resize_with(k + 1, BinaryHeap::new);
            self.occupied.resize(k / 64 + 1, 0);
        }
        self.buckets[k].push(entry);
        self.occupied[k / 64] |= 1 << (k % 64);
        self.top = self.top.max(k);
        self.len += 1;
    }

    fn pop(&mut self) -> Option<Entry> {
        let k = self.top;
        let entry = self.buckets.get_mut(k)?.pop()?;
        self.len -= 1;
        if self.buckets[k].is_empty() {
            self.occupied[k / 64] &= !(1 << (k % 64));
            self.top = self.highest_occupied(k);
        }
        Some(entry)
    }

    /// The highest bucket at most `k` that holds an entry, or 0: a scan of
    /// the occupied bits, word by word, where one bucket after the other
    /// would probe every empty size class between two entries.
    fn highest_occupied(&self, k: usize) -> usize {
        let w = k / 64;
        let first = self.occupied[w] & (u64::MAX >> (63 - k % 64));
        if first != 0 {
            return w * 64 + 63 - first.leading_zeros() as usize;
        }
        (0..w)
            .rev()
            .find(|&i| self.occupied[i] != 0)
            .map_or(0, |i| {
                i * 64 + 63 - self.occupied[i].leading_zeros() as usize
            })
    }
}

/// The bit of [`Front::state`] that marks an accepted triangle.
const ACCEPTED: u32 = 1 << 31;

/// The bit of [`Front::state`] that marks a triangle with an entry of its
/// current generation in the queue: pushing it again would only add an
/// equal entry, which pops right after the first one and finds the
/// triangle taken or as the first left it.
const QUEUED: u32 = 1 << 30;

/// The bits of [`Front::state`] that hold the generation.
const GENERATION: u32 = QUEUED - 1;

/// Per-slot state of the front.
struct Front {
    /// Per slot: the generation of the triangle in it (bumped each time the
    /// slot gets a new triangle), with [`ACCEPTED`] once it is accepted and
    /// [`QUEUED`] while it waits in the queue: one array, so that checking
    /// a queued entry reads one place.
    state: Vec<u32>,
    /// Per slot: the queue key of the triangle in it (its size class and
    /// the Hilbert index of its centroid, [`queue_key`]), set when the slot
    /// gets a triangle that is not accepted: the triangle is queued again
    /// each time a neighbour is accepted, and its corners do not move.
    keys: Vec<u64>,
    queue: Queue,
    /// The Hilbert indices of the table's box.
    grid: HilbertGrid,
}

/// The queue key of a triangle of size ratio `ratio` whose centroid has
/// Hilbert index `order` (32 bits): its size class, floor(log2(ratio x
/// 2^16) x 2^[`SIZE_CLASS_BITS`]) up to the linear interpolation between
/// powers of two (read off the bits of the quantised ratio as a double: its
/// exponent and top mantissa bits), in the high half, `order` in the low.
/// The ratio is quantised to 2^-16 first, so that rounding noise (the same
/// geometry translated far from the origin) moves a triangle to another
/// class only at a class boundary; a larger ratio never gets a lower
/// class.
fn queue_key(ratio: f64, order: u32) -> u64 {
    let quantised = (ratio.min(1e12) * 65536.0) as u64;
    let class = if quantised == 0 {
        0
    } else {
        let bits = (quantised as f64).to_bits();
        (bits >> (52 - SIZE_CLASS_BITS)) - (1023 << SIZE_CLASS_BITS)
    };
    class << 32 | order as u64
}

impl Front {
    fn grow(&mut self, slots: usize) {
        if self.state.len() < slots {
            self.state.resize(slots, 0);
            self.keys.resize(slots, 0);
        }
    }

    fn is_accepted(&self, t: u32) -> bool {
        self.state[t as usize] & ACCEPTED != 0
    }

    fn accept(&mut self, t: u32) {
        self.state[t as usize] |= ACCEPTED;
    }

    /// The queue key of triangle `t` of size ratio `ratio`.
    fn key_of(&self, tri: &Triangulation, t: u32, ratio: f64) -> u64 {
        let [a, b, c] = tri.corners(t);
        queue_key(ratio, self.grid.index((a + b + c) / 3.0) as u32)
    }

    /// Slot `t` holds a new triangle of size ratio `ratio`. An accepted
    /// triangle is never queued (and never becomes unaccepted), so it gets
    /// no key: most new triangles are accepted, and the Hilbert index of
    /// their centroids would be computed for nothing.
    fn renew(&mut self, tri: &Triangulation, t: u32, ratio: f64) {
        let generation = self.state[t as usize].wrapping_add(1) & GENERATION;
        if ratio < ACCEPT_RATIO {
            self.state[t as usize] = generation | ACCEPTED;
        } else {
            self.state[t as usize] = generation;
            self.keys[t as usize] = self.key_of(tri, t, ratio);
        }
    }

    /// True when the queue entry (`t`, `generation`) just popped is `t`'s
    /// current one, not accepted since; it then no longer waits.
    fn take(&mut self, t: u32, generation: u32) -> bool {
        let state = &mut self.state[t as usize];
        if *state & !QUEUED != generation {
            return false;
        }
        *state = generation;
        true
    }

    /// True when side `i` of `t` is a front edge.
    fn is_front_edge(&self, tri: &Triangulation, t: u32, i: usize) -> bool {
        let nb = tri.triangle(t).n[i];
        tri.edge_flags(t, i) & CONSTRAINED != 0 || nb == NO_NEIGHBOR || self.is_accepted(nb)
    }

    /// Queues `t` when it is active (not accepted, with a front edge) and
    /// not queued already. A triangle outside the domains (domain 0) is
    /// accepted from the start and no cavity reaches it (its edges to the
    /// domains are constrained), so a caller need not read its domain: one
    /// array fewer to miss in for every neighbour it queues.
    fn push_if_active(&mut self, tri: &Triangulation, t: u32) {
        let state = self.state[t as usize];
        if state & (ACCEPTED | QUEUED) != 0 || !(0..3).any(|i| self.is_front_edge(tri, t, i)) {
            return;
        }
        self.state[t as usize] = state | QUEUED;
        self.queue
            .push((self.keys[t as usize], Reverse(t), state & GENERATION));
    }
}

/// R / (h / sqrt 3) of triangle `t` (infinite for a flat one).
fn size_ratio(tri: &Triangulation, t: u32) -> f64 {
    let [a, b, c] = tri.corners(t);
    let v = tri.triangle(t).v;
    let h = (tri.spacing(v[0]) + tri.spacing(v[1]) + tri.spacing(v[2])) / 3.0;
    match circumcenter(a, b, c) {
        Some(center) => center.distance(a) * 3f64.sqrt() / h,
        None => f64::INFINITY,
    }
}

/// No field walk is known for a vertex.
const NO_HINT: u32 = u32::MAX;

/// Cells per side of [`Cursors`].
const CURSOR_CELLS: usize = 64;

/// Field cursors by region: the front's queue pops triangles by size, from
/// all over the domain, so one cursor would walk the background from the
/// last point to the next across the domain; one cursor per cell of a
/// grid over the table keeps each walk short. (The field's value at a
/// point does not depend on where its walk starts.)
struct Cursors<'a> {
    lo: DVec2,
    scale: DVec2,
    cursors: Vec<FieldCursor<'a>>,
}

impl<'a> Cursors<'a> {
    fn new(tri: &Triangulation, field: &FieldCursor<'a>) -> Self {
        let (lo, hi) = table_box(tri);
        let size = (hi - lo).max(DVec2::splat(f64::MIN_POSITIVE));
        let scale = DVec2::splat(CURSOR_CELLS as f64) / size;
        let (lo, scale) = if lo.is_finite() && scale.is_finite() {
            (lo, scale)
        } else {
            (DVec2::ZERO, DVec2::ZERO)
        };
        Self {
            lo,
            scale,
            cursors: vec![*field; CURSOR_CELLS * CURSOR_CELLS],
        }
    }

    /// The field at `p`, walked from `start` (a [`FieldCursor::hint`])
    /// when known, else from the last point of its cell; and where the walk
    /// ended.
    fn at(&mut self, p: DVec2, start: Option<u32>) -> (f64, u32) {
        let q = ((p - self.lo) * self.scale)
            .clamp(DVec2::ZERO, DVec2::splat((CURSOR_CELLS - 1) as f64));
        let (i, j) = if q.is_finite() {
            (q.x as usize, q.y as usize)
        } else {
            (0, 0)
        };
        let cursor = &mut self.cursors[j * CURSOR_CELLS + i];
        if let Some(start) = start {
            cursor.set_hint(start);
        }
        (cursor.at(p), cursor.hint())
    }
}

/// The box of the table's vertices that are not removed (infinite bounds
/// the other way round when none is).
fn table_box(tri: &Triangulation) -> (DVec2, DVec2) {
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for v in 0..tri.vertex_count() as u32 {
        if tri.kind(v) != VertexKind::Removed {
            lo = lo.min(tri.point(v));
            hi = hi.max(tri.point(v));
        }
    }
    (lo, hi)
}

/// Inserts interior points by frontal-Delaunay placement until every
/// triangle is accepted or the vertex count reaches `max_nodes`; each new
/// point gets the spacing `field` gives at its position.
pub fn insert_frontal(
    tri: &mut Triangulation,
    field: &mut FieldCursor<'_>,
    max_nodes: usize,
) -> Result<FrontalCounts, MeshError> {
    let mut counts = FrontalCounts::default();
    let slots = tri.triangle_slots();
    // The arrays in step with the table are reserved as large as it is
    // (for its expected size), so that they do not move as they grow.
    let (slot_room, vertex_room) = tri.capacity();
    let (lo, hi) = table_box(tri);
    let mut front = Front {
        state: Vec::with_capacity(slot_room),
        keys: Vec::with_capacity(slot_room),
        queue: Queue::default(),
        grid: HilbertGrid::new(lo, hi),
    };
    front.grow(slots);
    let live: Vec<u32> = tri.live_triangles().collect();
    for &t in &live {
        if tri.domain(t) == 0 {
            front.accept(t);
        } else {
            front.renew(tri, t, size_ratio(tri, t));
        }
    }
    for &t in &live {
        front.push_if_active(tri, t);
    }
    drop(live);
    let pop_bound = 16usize
        .saturating_mul(max_nodes)
        .saturating_add(4 * front.queue.len);
    let mut pops = 0usize;
    let sqrt3 = 3f64.sqrt();
    let mut cursors = Cursors::new(tri, field);
    // Per vertex: where the field's walk for it ended (NO_HINT: not
    // known), the start for a point placed next to it.
    let mut hints: Vec<u32> = Vec::with_capacity(vertex_room);
    hints.resize(tri.vertex_count(), NO_HINT);
    while let Some((_, Reverse(t), generation)) = front.queue.pop() {
        pops += 1;
        if pops > pop_bound {
            counts.budget_exhausted = true;
            break;
        }
        // Queued with this generation and not accepted since (an entry
        // queued with ACCEPTED never passes: entries are only queued for
        // triangles not accepted).
        if !front.take(t, generation) {
            continue;
        }
        let tr = tri.triangle(t);
        if !tr.is_alive() {
            continue;
        }
        // The front edge: a side towards an accepted triangle first (the
        // front proper), then a constrained side; the lowest index wins.
        let side = (0..3)
            .find(|&i| {
                let nb = tr.n[i];
                nb != NO_NEIGHBOR
                    && front.is_accepted(nb)
                    && tri.edge_flags(t, i) & CONSTRAINED == 0
            })
            .or_else(|| (0..3).find(|&i| front.is_front_edge(tri, t, i)));
        let Some(i) = side else { continue };
        let corners = tri.corners(t);
        let spacings = tr.v.map(|v| tri.spacing(v));
        let (a, b) = (corners[(i + 1) % 3], corners[(i + 2) % 3]);
        let Some(center) = circumcenter(corners[0], corners[1], corners[2]) else {
            front.accept(t);
            continue;
        };
        let radius = center.distance(a);
        let mid = 0.5 * (a + b);
        let edge = b - a;
        let half = 0.5 * edge.length();
        let inward = DVec2::new(-edge.y, edge.x) / edge.length();
        let q = (center - mid).dot(inward); // signed: negative past the edge
        let h_edge = 0.5 * (spacings[(i + 1) % 3] + spacings[(i + 2) % 3]);
        // The point at the height for side h (the module's figure); the
        // largest height stays inside the circumcircle, so the point is in
        // t's cavity.
        let point_for = |h: f64| {
            let mut rho = (h / sqrt3).max(half);
            if q > 0.0 {
                rho = rho.min((half * half + q * q) / (2.0 * q));
            }
            let ideal = rho + (rho * rho - half * half).max(0.0).sqrt();
            let height = ideal.min(0.95 * (q + radius));
            (height, mid + height * inward)
        };
        let (ea, eb) = (tr.v[(i + 1) % 3], tr.v[(i + 2) % 3]);
        let start = [ea, eb]
            .map(|u| hints.get(u as usize).copied().unwrap_or(NO_HINT))
            .into_iter()
            .find(|&h| h != NO_HINT);
        // First placed for the front edge's spacing, the point moves to the
        // height for the mean spacing of the new triangle's three corners,
        // (2 h_edge + h(first)) / 3: where the field grows away from the
        // front, a side of h_edge would leave the triangle smaller than its
        // corners ask for (see `APEX_WEIGHT`).
        let (_, first) = point_for(h_edge);
        let (spacing, ended) = cursors.at(first, start);
        let (height, p) = point_for((1.0 - APEX_WEIGHT) * h_edge + APEX_WEIGHT * spacing);
        for u in [ea, eb] {
            if let Some(h) = hints.get_mut(u as usize) {
                if *h == NO_HINT {
                    *h = ended;
                }
            }
        }
        // Declined when a node it would connect to is too close, a new
        // triangle too flat, a constrained edge it would connect to too
        // near, or two such edges facing each other both nearer than
        // STRIP_FACTOR x its spacing (a strip to mesh wall to wall); tested
        // edge by edge as the cavity grows, the directions from the near
        // constrained edges seen so far kept (a few suffice).
        let min_height = (MIN_HEIGHT_FACTOR * spacing).max(MIN_HEIGHT_LOCAL);
        let strip = STRIP_FACTOR * spacing;
        let mut walls = [DVec2::ZERO; 4];
        let mut wall_count = 0usize;
        let declines = |e: &CavityEdgeView| {
            if e.splits {
                return true; // only interior points here
            }
            let limit = TOO_CLOSE_FACTOR * spacing.min(e.spacing_a);
            if p.distance_squared(e.a) < limit * limit || is_flat(p, e.a, e.b, min_height) {
                return true;
            }
            if e.flags & CONSTRAINED == 0 {
                return false;
            }
            if (e.b - e.a).perp_dot(p - e.a).abs()
                < NEAR_BOUNDARY_FACTOR * spacing * e.a.distance(e.b)
            {
                return true;
            }
            match away_from_segment(p, e.a, e.b) {
                Some((dir, dist)) if dist < strip => {
                    if walls[..wall_count]
                        .iter()
                        .any(|w| w.dot(dir) < OPPOSITE_COS)
                    {
                        return true;
                    }
                    if wall_count < walls.len() {
                        walls[wall_count] = dir;
                        wall_count += 1;
                    }
                    false
                }
                _ => false,
            }
        };
        let placed = height > 0.0
            && p.is_finite()
            && orient2d(a, b, p) == Orientation::CounterClockwise
            && tri.vertex_count() < max_nodes
            && tri.prepare_cavity_unless(p, t, declines);
        if !placed {
            if tri.vertex_count() >= max_nodes {
                counts.budget_exhausted = true;
                break;
            }
            counts.rejected_too_close += 1;
            front.accept(t);
            for k in 0..3 {
                let nb = tr.n[k];
                if nb != NO_NEIGHBOR {
                    front.push_if_active(tri, nb);
                }
            }
            continue;
        }
        let v = tri.push_vertex(p, spacing, VertexKind::Interior);
        tri.commit_cavity(v);
        counts.inserted += 1;
        if hints.len() <= v as usize {
            hints.resize(v as usize + 1, NO_HINT);
        }
        hints[v as usize] = ended;
        front.grow(tri.triangle_slots());
        for &n in tri.new_triangles() {
            front.renew(tri, n, size_ratio(tri, n));
        }
        for &n in tri.new_triangles() {
            debug_assert_eq!(tri.triangle(n).v[0], v);
            front.push_if_active(tri, n);
            // A new accepted triangle (v, a, b) may make the triangle
            // across (a, b) active; its other two neighbours are new
            // triangles, queued by this loop anyway.
            if front.is_accepted(n) {
                let outside = tri.triangle(n).n[0];
                if outside != NO_NEIGHBOR {
                    front.push_if_active(tri, outside);
                }
            }
        }
    }
    Ok(counts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circumcenter_of_right_triangle_is_hypotenuse_midpoint() {
        let c = circumcenter(DVec2::ZERO, DVec2::new(2.0, 0.0), DVec2::new(0.0, 2.0)).unwrap();
        assert!((c - DVec2::new(1.0, 1.0)).length() < 1e-15);
        assert!(circumcenter(DVec2::ZERO, DVec2::X, DVec2::new(2.0, 0.0)).is_none());
    }

    #[test]
    fn queue_pops_in_the_order_of_one_heap() {
        // Keys over many size classes with ties, pushes between pops.
        let mut z = 0x1234_5678_9ABC_DEF0u64;
        let mut next = || {
            z ^= z << 13;
            z ^= z >> 7;
            z ^= z << 17;
            z
        };
        let mut queue = Queue::default();
        let mut heap = BinaryHeap::new();
        for round in 0..2000u32 {
            for _ in 0..(next() % 4) {
                let r = next();
                let key = match r % 4 {
                    0 => 0,
                    1 => r % 16,
                    2 => 78_643 + r % 1000, // ratios near 1.2, tied often
                    _ => (r >> 8) % (1 << 40),
                };
                let entry = (key, Reverse((next() % 50) as u32), round);
                queue.push(entry);
                heap.push(entry);
            }
            if next() % 3 != 0 {
                assert_eq!(queue.pop(), heap.pop());
            }
        }
        while let Some(entry) = heap.pop() {
            assert_eq!(queue.pop(), Some(entry));
        }
        assert_eq!(queue.pop(), None);
        assert_eq!(queue.len, 0);
    }
}
