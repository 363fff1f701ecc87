//! Inserting many vertices at once in a biased randomised insertion order
//! (BRIO): rounds of doubling size drawn pseudo-randomly, each round sorted
//! along a Hilbert curve.
//!
//! Inserting the points of a boundary in their order along it is the worst
//! order for Bowyer-Watson: the points of a long chain are nearly collinear,
//! every new one sees a fan of long thin triangles whose circumcircles all
//! hold it, and the cavities (and the time) grow with the number of points
//! already inserted, so the stage is quadratic. In random order the expected
//! cavity has a constant size; the Hilbert order within a round keeps each
//! point location walk short. The order depends only on the vertex ids and
//! positions, so the result is the same on every run.

use super::Triangulation;
use crate::error::MeshError;
use glam::DVec2;

/// A deterministic hash of a vertex id (splitmix64's finaliser).
fn mix(v: u32) -> u64 {
    let mut z = (v as u64).wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Triangulation {
    /// Inserts the vertices `vertices` (already pushed with
    /// [`Triangulation::push_vertex`]) in BRIO order; errors as
    /// [`Triangulation::insert_for_stage`].
    pub fn insert_all_for_stage(
        &mut self,
        vertices: std::ops::Range<u32>,
        stage: &'static str,
    ) -> Result<(), MeshError> {
        let count = vertices.len();
        if count == 0 {
            return Ok(());
        }
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for v in vertices.clone() {
            lo = lo.min(self.point(v));
            hi = hi.max(self.point(v));
        }
        let grid = super::reorder::HilbertGrid::new(lo, hi);
        // Round of a vertex: the number of trailing zero bits of its hash,
        // capped, read backwards, so that round 0 (inserted first) holds
        // about 1/2^k of the points and the last round about half of them.
        let rounds = (usize::BITS - count.leading_zeros()).max(1);
        let mut keyed: Vec<(u32, u64, u32)> = vertices
            .map(|v| {
                let round = (mix(v).trailing_zeros()).min(rounds - 1);
                (rounds - 1 - round, grid.index(self.point(v)), v)
            })
            .collect();
        keyed.sort_unstable();
        for &(_, _, v) in &keyed {
            self.insert_for_stage(v, stage)?;
        }
        Ok(())
    }
}

/// [`Triangulation::insert_positions`] inserts one point in this many in
/// BRIO rounds before the rest. The sparse triangulation they make is read
/// again by every later insertion near it, so it is kept small enough to
/// stay in cache: on the 4M-triangle disk one in 16 took the batch 2.0 s
/// (5.1 times its time at 1M), one in 256 takes it 1.43 s (4.3 times), for
/// 7.0 new triangles an insertion instead of 6.2.
const SPARSE_SHARE: usize = 256;

/// What [`Triangulation::insert_positions`] did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct BatchCounts {
    /// Points inserted (the others fell outside every domain or on an
    /// existing vertex).
    pub inserted: usize,
    /// True when the vertex count reached the budget before the end.
    pub budget_exhausted: bool,
}

impl Triangulation {
    /// Inserts the points `point_of(0..count)` as vertices of kind `kind`
    /// and spacing `spacing` (one in [`SPARSE_SHARE`] in BRIO rounds, then
    /// the rest along the Hilbert curve), each only where it falls strictly
    /// inside a triangle of a domain (not on a vertex, not outside every
    /// domain); a vertex is pushed only when its point is inserted, so
    /// declined points leave no trace. Stops when the vertex count reaches
    /// `max_nodes`. Errors as [`Triangulation::insert_for_stage`].
    pub fn insert_positions(
        &mut self,
        count: usize,
        point_of: impl Fn(usize) -> DVec2,
        spacing: f64,
        kind: super::VertexKind,
        max_nodes: usize,
        stage: &'static str,
    ) -> Result<BatchCounts, MeshError> {
        use super::locate::Location;
        let mut counts = BatchCounts::default();
        if count == 0 {
            return Ok(counts);
        }
        // The Hilbert curve of the box of every vertex and point, the one
        // `reorder_spatially` will use: the vertices come out nearly in its
        // order, and so do the triangles, so the renumbering moves little.
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for &p in &self.points[super::RECTANGLE_VERTICES as usize..] {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        for i in 0..count {
            let p = point_of(i);
            lo = lo.min(p);
            hi = hi.max(p);
        }
        let grid = super::reorder::HilbertGrid::new(lo, hi);
        // BRIO rounds for one point in SPARSE_SHARE (chosen by hash), enough
        // to spread vertices over the whole domain; then the rest in one
        // round along the Hilbert curve, so that consecutive insertions touch
        // triangles close together in memory as well as in the plane.
        let sparse = (count / SPARSE_SHARE).max(1);
        let rounds = (usize::BITS - sparse.leading_zeros()).max(1);
        // (round << 32 | Hilbert index, point), 16 bytes a point.
        let mut keyed: Vec<(u64, u32)> = (0..count)
            .map(|i| {
                let hash = mix(i as u32);
                let round = if hash % SPARSE_SHARE as u64 == 0 {
                    rounds
                        - 1
                        - (hash / SPARSE_SHARE as u64)
                            .trailing_zeros()
                            .min(rounds - 1)
                } else {
                    rounds
                };
                let key = (round as u64) << 32 | grid.index(point_of(i));
                (key, i as u32)
            })
            .collect();
        keyed.sort_unstable();
        for &(_, i) in &keyed {
            if self.vertex_count() >= max_nodes {
                counts.budget_exhausted = true;
                break;
            }
            let p = point_of(i as usize);
            let t = match self.locate(p) {
                Location::Inside(t) if self.domain(t) != 0 => t,
                _ => continue,
            };
            let v = self.push_vertex(p, spacing, kind);
            if let Err(e) = self.insert_vertex_in(v, t) {
                return Err(self.stage_error(v, e, stage));
            }
            counts.inserted += 1;
        }
        Ok(counts)
    }
}
