//! Laplacian smoothing (III.F.4, eq. (14)) that never inverts a triangle,
//! followed by Delaunay flips.
//!
//! Each free node moves to P0 + beta (C - P0), C the mean of the centroids
//! of its triangles. Boundary, input, embedded and pseudo-points never move. A move that
//! would make any of the node's triangles clockwise or flat (exact orient2d),
//! or bring it closer than [`MIN_DISTANCE_FACTOR`] x the smaller spacing to a
//! neighbour, is not made. After the sweeps, unconstrained edges that are
//! not locally Delaunay are flipped.
//!
//! The quality method instead moves nodes one at a time and only where a
//! move improves its star: [`smooth_worst`] (Laplacian trials that never
//! make the star's worst triangle worse) before the guarantee, and
//! [`optimize_angles`] (a local max-min search of each star's smallest
//! angle around the worst triangles, then a gradient ascent of its summed
//! radius ratio) after it.

use crate::error::MeshError;
use crate::predicates::{orient2d, Orientation};
use crate::shape::sine_min_angle_and_radius_ratio;
use crate::triangulation::{
    Fan, NewTriangle, Triangulation, VertexKind, CONSTRAINED, RECTANGLE_VERTICES,
};
use glam::DVec2;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// A smoothing move may not bring two nodes closer than this times the
/// smaller of their spacings.
pub const MIN_DISTANCE_FACTOR: f64 = 0.5;

/// Counts of the smoothing stage.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SmoothCounts {
    /// Moves made.
    pub moves: usize,
    /// Moves refused.
    pub refused: usize,
    /// Edge flips.
    pub flips: usize,
    /// Nodes inserted (the boundary row's, [`grow_short_rows`]).
    pub inserted: usize,
}

impl SmoothCounts {
    /// The counts of this run and `other` together.
    pub fn plus(self, other: SmoothCounts) -> SmoothCounts {
        SmoothCounts {
            moves: self.moves + other.moves,
            refused: self.refused + other.refused,
            flips: self.flips + other.flips,
            inserted: self.inserted + other.inserted,
        }
    }
}

/// Passes over the triangles that undo moves which broke a triangle; each
/// pass undoes at least one move, and practice needs two or three.
const MAX_UNDO_PASSES: usize = 64;

/// Runs `iterations` sweeps of eq. (14) with factor `relaxation`, then
/// restores the Delaunay property by flips.
///
/// Each sweep is a Jacobi step: every free node's target is computed from the
/// positions at the start of the sweep, so the result does not depend on the
/// order nodes are visited in (and a sweep can be split over threads). The
/// sweep then checks every triangle with the new positions and undoes the
/// moves of its nodes where it became clockwise, flat, or has an edge shorter
/// than [`MIN_DISTANCE_FACTOR`] x the smaller spacing; that repeats until
/// every triangle passes.
pub fn smooth(
    tri: &mut Triangulation,
    iterations: u32,
    relaxation: f64,
) -> Result<SmoothCounts, MeshError> {
    let mut counts = SmoothCounts::default();
    if iterations == 0 {
        return Ok(counts);
    }
    let n = tri.vertex_count();
    let mut sum = vec![DVec2::ZERO; n];
    let mut degree = vec![0u32; n];
    let mut moved = vec![false; n];
    let mut target = tri.points().to_vec();
    for _ in 0..iterations {
        sum.iter_mut().for_each(|s| *s = DVec2::ZERO);
        degree.iter_mut().for_each(|d| *d = 0);
        for t in tri.triangles() {
            if !t.is_alive() {
                continue;
            }
            let c = (tri.point(t.v[0]) + tri.point(t.v[1]) + tri.point(t.v[2])) / 3.0;
            for &v in &t.v {
                sum[v as usize] += c;
                degree[v as usize] += 1;
            }
        }
        for v in RECTANGLE_VERTICES as usize..n {
            let p0 = tri.point(v as u32);
            target[v] = p0;
            moved[v] = false;
            if tri.kind(v as u32).is_fixed() || degree[v] < 3 {
                continue;
            }
            let mean = sum[v] / degree[v] as f64;
            let to = p0 + relaxation * (mean - p0); // eq. (14)
            if to != p0 {
                target[v] = to;
                moved[v] = true;
            }
        }
        let mut settled = false;
        for _ in 0..MAX_UNDO_PASSES {
            let mut undone = 0usize;
            for t in tri.triangles() {
                if !t.is_alive() || !t.v.iter().any(|&v| moved[v as usize]) {
                    continue;
                }
                let [a, b, c] = t.v.map(|v| target[v as usize]);
                let mut ok = orient2d(a, b, c) == Orientation::CounterClockwise;
                if ok {
                    for i in 0..3 {
                        let (u, w) = (t.v[i] as usize, t.v[(i + 1) % 3] as usize);
                        let shortest =
                            MIN_DISTANCE_FACTOR * tri.spacing(u as u32).min(tri.spacing(w as u32));
                        if (moved[u] || moved[w])
                            && target[u].distance_squared(target[w]) < shortest * shortest
                        {
                            ok = false;
                        }
                    }
                }
                if !ok {
                    for &v in &t.v {
                        let v = v as usize;
                        if moved[v] {
                            moved[v] = false;
                            target[v] = tri.point(v as u32);
                            undone += 1;
                        }
                    }
                }
            }
            counts.refused += undone;
            if undone == 0 {
                settled = true;
                break;
            }
        }
        if !settled {
            // Give up this sweep's moves rather than risk an invalid mesh.
            target.copy_from_slice(tri.points());
            moved.iter_mut().for_each(|m| *m = false);
        }
        counts.moves += moved.iter().filter(|&&m| m).count();
        tri.set_positions(&target);
    }
    // The sweep buffers go before the flips' own work list is built.
    drop((sum, degree, moved, target));
    counts.flips += tri.legalize("smoothing")?;
    Ok(counts)
}
/// A node's move in [`smooth_worst`] is kept only when the smallest angle of
/// its star grows by at least this many degrees, or stays and the summed
/// radius ratio of the star grows by at least [`MIN_RATIO_GAIN`]: no move
/// makes the worst triangle of a star worse. The margins keep rounding noise
/// (the same input translated far from the origin) from deciding a move.
const MIN_GAIN_DEG: f64 = 1e-3;

/// A node whose star's smallest angle is at least this many degrees is
/// left where it is: its triangles are already near equilateral, and
/// [`smooth_worst`] spends its work where the bar is at stake.
pub const GOOD_STAR_DEG: f64 = 57.0;

/// See [`MIN_GAIN_DEG`].
const MIN_RATIO_GAIN: f64 = 1e-6;

/// The sine of the smallest angle and the sum of the radius ratios of the
/// triangles (v, ring[k], ring[k+1]) with `v` at `p`, `ring` given by its
/// positions `pts` and its edge lengths `edges` (`edges[k]` from `pts[k]`
/// to the next), and the index of the triangle with the smallest angle; or
/// `None` when one of them is not strictly counter-clockwise (exact
/// orient2d) or has a smallest angle whose sine is below `floor_sine`. The
/// triangles are taken from `start` on, so that a trial stops at its first
/// triangle below the floor, the one most likely to fail first; each side
/// from `p` is measured once for its two triangles, and the ratios go
/// through `ratios` to be summed in ring order. The same figures, bit for
/// bit, as `sine_min_angle_and_radius_ratio` of each triangle.
fn star_shape(
    p: DVec2,
    pts: &[DVec2],
    edges: &[f64],
    floor_sine: f64,
    start: usize,
    ratios: &mut [f64],
) -> Option<(f64, f64, usize)> {
    let m = pts.len();
    let mut worst_sine = f64::INFINITY;
    let mut worst_k = start;
    let mut k = start;
    // |pts[k] - p|, the side of triangle k from `p` to `pts[k]`.
    let mut la = (pts[k] - p).length();
    for _ in 0..m {
        let next = if k + 1 == m { 0 } else { k + 1 };
        let (a, b) = (pts[k], pts[next]);
        // As in `sine_min_angle_and_radius_ratio(p, a, b)`.
        let (ab, ca) = (a - p, p - b);
        let pb = -ca;
        let (left, right) = (ab.x * pb.y, ab.y * pb.x);
        // ab.perp_dot(pb): counter-clockwise for certain when it clears
        // the rounding bound of its own evaluation (Shewchuk's A bound, a
        // cyclic turn of orient2d's); else the exact test decides.
        let det = left - right;
        if det <= ORIENT_BOUND * (left.abs() + right.abs())
            && orient2d(p, a, b) != Orientation::CounterClockwise
        {
            return None;
        }
        let twice_area = det.abs();
        let (l0, l1, l2) = (la, edges[k], ca.length());
        let product = l0 * l1 * l2;
        let shortest = min_of(min_of(l0, l1), l2);
        let sine = min_of(twice_area * shortest / product, 1.0);
        if sine < floor_sine {
            return None;
        }
        ratios[k] = min_of(
            4.0 * twice_area * twice_area / ((l0 + l1 + l2) * product),
            1.0,
        );
        if sine < worst_sine {
            worst_sine = sine;
            worst_k = k;
        }
        la = l2;
        k = next;
    }
    let ratio_sum = ratios[..m].iter().fold(0.0, |sum, &r| sum + r);
    Some((worst_sine, ratio_sum, worst_k))
}

/// `a.min(b)` for the figures of the hot loops, one compare: the same
/// value whenever `b` is not NaN and the two are not zeros of opposite
/// signs (lengths, squared lengths and sines here; a NaN `a` gives `b`, as
/// `f64::min` does).
#[inline]
fn min_of(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

/// Shewchuk's first error bound of orient2d, (3 + 16 eps) eps: a
/// determinant evaluated in floating point above this times the sum of
/// its two products' magnitudes has the sign of the exact one.
const ORIENT_BOUND: f64 = (3.0 + 16.0 * f64::EPSILON / 2.0) * (f64::EPSILON / 2.0);

/// Degrees of a smallest angle from its sine (at most 60 degrees, where
/// the sine is monotone).
fn degrees_of_sine(sine: f64) -> f64 {
    sine.min(1.0).asin().to_degrees()
}

/// Where the nodes are for a search: the table's positions, but those of
/// the block of nodes from `start` that a pass is moving (not yet written
/// back) from `local`.
#[derive(Clone, Copy)]
struct Positions<'a> {
    tri: &'a Triangulation,
    start: u32,
    local: &'a [DVec2],
}

impl<'a> Positions<'a> {
    /// The table's positions alone.
    fn of(tri: &'a Triangulation) -> Self {
        Self {
            tri,
            start: 0,
            local: &[],
        }
    }

    #[inline]
    fn point(&self, v: u32) -> DVec2 {
        match self.local.get(v.wrapping_sub(self.start) as usize) {
            Some(&p) => p,
            None => self.tri.point(v),
        }
    }
}

/// Nodes per block of the Gauss-Seidel passes ([`smooth_worst`],
/// [`optimize_angles`]) from [`LARGE_BLOCKS_FROM`] nodes on: consecutive
/// indices, so a block is a compact patch of the table (the nodes are in
/// Hilbert order). A sweep first takes each
/// block's inner nodes (those whose neighbours are all in the block), block
/// by block, by index within one: an inner node's star holds nodes of its
/// own block alone, so blocks can be swept at once; then the others, the
/// cut nodes, one by one by index. The result is that of this order,
/// whatever the thread count. About a tenth of the nodes are cut nodes.
const BLOCK_NODES: usize = 4096;

/// Nodes per block from [`ONE_BLOCK_BELOW`] up to [`LARGE_BLOCKS_FROM`]
/// nodes: a table of 4,096 to 16,384 nodes is 2 to 8 blocks, so that both
/// cores of a small machine share its sweeps (one block of the whole
/// table left the second core idle while the smoothing took half of such
/// a job's time), with one node in about twelve a cut node (ratio_holes:
/// 912 of 11,696 in the first sweep; ratio_ortho's blocks of 4,096: 13,200
/// of 142,153).
const SMALL_BLOCK_NODES: usize = 2048;

/// Below this many due nodes a pass sweeps its blocks on the calling
/// thread alone: starting threads would cost more than the searches.
const PARALLEL_MIN_NODES: usize = 1024;

/// A table with fewer free and fixed nodes than this is one block: its
/// sweeps are the plain Gauss-Seidel sweeps by index (no cut nodes), and
/// threads would not pay for themselves there.
const ONE_BLOCK_BELOW: usize = 4096;

/// From this many nodes on, a table's blocks are [`BLOCK_NODES`] long.
const LARGE_BLOCKS_FROM: usize = 16_384;

/// The nodes per block of `tri`'s sweeps: all of them below
/// [`ONE_BLOCK_BELOW`], then [`SMALL_BLOCK_NODES`], from
/// [`LARGE_BLOCKS_FROM`] on [`BLOCK_NODES`]. The count of nodes alone
/// decides, never the threads, so the order of the sweeps is the same on
/// any machine.
fn block_len(tri: &Triangulation) -> usize {
    let n = tri
        .vertex_count()
        .saturating_sub(RECTANGLE_VERTICES as usize);
    if n < ONE_BLOCK_BELOW {
        n.max(1)
    } else if n < LARGE_BLOCKS_FROM {
        SMALL_BLOCK_NODES
    } else {
        BLOCK_NODES
    }
}

/// True when every node of `ring` lies in the block of `len` nodes from
/// `start`.
#[inline]
fn ring_inside(ring: &[u32], start: u32, len: usize) -> bool {
    ring.iter().all(|&u| (u.wrapping_sub(start) as usize) < len)
}

/// The per-node array `values` cut into the blocks' parts of `len` nodes (the nodes below
/// [`RECTANGLE_VERTICES`] in none), so that a sweep can hand each block's
/// part to the thread that sweeps it.
fn block_parts<T>(values: &mut [T], len: usize) -> Vec<&mut [T]> {
    values[RECTANGLE_VERTICES as usize..]
        .chunks_mut(len)
        .collect()
}

/// `work` on every item (block k's parts of the sweep's arrays, the block
/// of `len` nodes from `block_start(k, len)`), with the table and the
/// block's first node, on as many threads as `scratch`
/// has entries when `parallel` (the calling one included), each thread
/// with its own scratch, taking the next item not yet taken (a block's
/// work does not depend on which thread does it); the results in the
/// items' order. A thread that cannot be started leaves its share to the
/// others; a panic in a worker reaches the caller as a panic.
fn for_blocks<S: Send, W: Send, R: Send>(
    tri: &Triangulation,
    len: usize,
    scratch: &mut [S],
    items: Vec<W>,
    parallel: bool,
    work: impl Fn(&Triangulation, u32, &mut S, W) -> R + Sync,
) -> Result<Vec<R>, MeshError> {
    let work = |s: &mut S, (b, w): (usize, W)| work(tri, block_start(b, len), s, w);
    let items: Vec<(usize, W)> = items.into_iter().enumerate().collect();
    let Some((first, others)) = scratch.split_first_mut() else {
        return Err(MeshError::Internal {
            stage: "smoothing",
            detail: "no scratch for the blocks' sweep".into(),
        });
    };
    if !parallel || others.is_empty() || items.len() < 2 {
        return Ok(items.into_iter().map(|w| work(first, w)).collect());
    }
    let count = items.len();
    let slots: Vec<Mutex<Option<(usize, W)>>> =
        items.into_iter().map(|w| Mutex::new(Some(w))).collect();
    let results: Vec<Mutex<Option<R>>> = (0..count).map(|_| Mutex::new(None)).collect();
    let taken = AtomicUsize::new(0);
    let (work, slots, results, taken) = (&work, &slots, &results, &taken);
    let run = move |s: &mut S| loop {
        let k = taken.fetch_add(1, Ordering::Relaxed);
        if k >= count {
            break;
        }
        let item = slots[k].lock().ok().and_then(|mut slot| slot.take());
        if let Some(item) = item {
            let found = work(s, item);
            if let Ok(mut slot) = results[k].lock() {
                *slot = Some(found);
            }
        }
    };
    std::thread::scope(|scope| {
        for s in others.iter_mut() {
            // A thread that cannot be started leaves its share to the others.
            let _ = std::thread::Builder::new()
                .name("psmesh-smooth".into())
                .spawn_scoped(scope, move || run(s));
        }
        run(first);
    });
    // The scope has joined every worker (a panic in one is passed on), so
    // every block has its result.
    results
        .iter()
        .map(|slot| {
            slot.lock()
                .ok()
                .and_then(|mut found| found.take())
                .ok_or_else(|| MeshError::Internal {
                    stage: "smoothing",
                    detail: "a block of the sweep has no result".into(),
                })
        })
        .collect()
}

/// What one block's sweep of its inner nodes did: the moves (node, new
/// position) in sweep order, the due cut nodes it left (by index), and the
/// count of refused searches.
#[derive(Default)]
struct BlockMoves {
    moves: Vec<(u32, DVec2)>,
    cut: Vec<u32>,
    refused: usize,
}

/// The rings of one block's nodes as [`smooth_worst`]'s sweeps find them
/// ([`star_ring`]), kept for its later sweeps: no flip comes between
/// them, so a node's ring stays as it was, and a node due again (its star
/// changed: a node of it moved) is not walked round again. Only the nodes
/// swept get an entry, so a mesh with little to smooth keeps little.
#[derive(Default)]
struct BlockRings {
    /// Per node of the block, from the first sweep that needs one: where
    /// its ring starts in `nodes` and how many nodes it has ([`UNKNOWN`]
    /// before it is found; length 0 for a node whose star is not closed).
    at: Vec<(u32, u32)>,
    nodes: Vec<u32>,
}

/// A [`BlockRings`] entry not yet found.
const UNKNOWN: (u32, u32) = (u32::MAX, 0);

impl BlockRings {
    /// [`star_ring`] of `v`, the node `k` of a block of `len` nodes, into
    /// `ring`: from the store when found before.
    fn ring_into(
        &mut self,
        tri: &Triangulation,
        v: u32,
        k: usize,
        len: usize,
        ring: &mut Vec<u32>,
    ) -> bool {
        if self.at.is_empty() {
            self.at.resize(len, UNKNOWN);
        }
        let (from, count) = self.at[k];
        if (from, count) != UNKNOWN {
            ring.clear();
            ring.extend_from_slice(&self.nodes[from as usize..(from + count) as usize]);
            return count > 0;
        }
        let closed = star_ring(tri, v, ring);
        let count = if closed { ring.len() as u32 } else { 0 };
        self.at[k] = (self.nodes.len() as u32, count);
        if closed {
            self.nodes.extend_from_slice(ring);
        }
        closed
    }
}

/// The first node of the block `block` of `len` nodes.
#[inline]
fn block_start(block: usize, len: usize) -> u32 {
    RECTANGLE_VERTICES + (block * len) as u32
}

/// The positions of the block of `len` nodes from `start`, in the buffer
/// `spare` (taken; the sweep gives it back).
fn block_positions(
    tri: &Triangulation,
    start: u32,
    len: usize,
    spare: &mut Vec<DVec2>,
) -> Vec<DVec2> {
    let mut local = std::mem::take(spare);
    local.clear();
    local.extend((0..len as u32).map(|k| tri.point(start + k)));
    local
}

/// The blocks' inner nodes swept ([`for_blocks`], `parts` their parts of
/// the sweep's arrays), then their moves made in the table: the moved
/// nodes appended to `moved` and the cut nodes to `cut` (both in block
/// order, so by index); returns the refused searches.
#[allow(clippy::too_many_arguments)]
fn sweep_inner<S: Send, W: Send>(
    tri: &mut Triangulation,
    len: usize,
    scratch: &mut [S],
    parts: Vec<W>,
    parallel: bool,
    work: impl Fn(&Triangulation, u32, &mut S, W) -> BlockMoves + Sync,
    moved: &mut Vec<u32>,
    cut: &mut Vec<u32>,
) -> Result<usize, MeshError> {
    let found = for_blocks(tri, len, scratch, parts, parallel, work)?;
    let mut refused = 0;
    for block in found {
        refused += block.refused;
        for (v, p) in block.moves {
            tri.set_position(v, p);
            moved.push(v);
        }
        cut.extend(block.cut);
    }
    Ok(refused)
}

/// The scratch of one thread's [`laplacian_trial`]s.
#[derive(Default)]
struct TrialScratch {
    /// The positions of the block being swept ([`Positions::local`]).
    local: Vec<DVec2>,
    ring: Vec<u32>,
    pts: Vec<DVec2>,
    edges: Vec<f64>,
    ratios: Vec<f64>,
    limits2: Vec<f64>,
}

/// What [`laplacian_trial`] found for a node.
enum Trial {
    /// Its star is not tried: not closed, or good already.
    Skipped,
    /// Both trial positions were refused.
    Refused,
    /// The node goes here.
    Move(DVec2),
}

/// [`smooth_worst`]'s trials of free node `v`, its ring ([`star_ring`])
/// in `s.ring`: at the mean of its neighbours, then half way there (see
/// [`smooth_worst`]); stars whose smallest angle has a sine of at least
/// `good_star_sine` are skipped.
fn laplacian_trial(at: Positions<'_>, v: u32, good_star_sine: f64, s: &mut TrialScratch) -> Trial {
    let tri = at.tri;
    let p0 = at.point(v);
    // The ring's positions and edges, gathered once for every trial.
    let m = s.ring.len();
    s.pts.clear();
    s.pts.extend(s.ring.iter().map(|&u| at.point(u)));
    s.edges.clear();
    s.edges
        .extend(s.pts.windows(2).map(|w| (w[1] - w[0]).length()));
    s.edges.push((s.pts[0] - s.pts[m - 1]).length());
    if s.ratios.len() < m {
        s.ratios.resize(m, 0.0);
    }
    let Some((sine0, sum0, worst_k)) =
        star_shape(p0, &s.pts, &s.edges, f64::NEG_INFINITY, 0, &mut s.ratios)
    else {
        return Trial::Skipped;
    };
    // degrees_of_sine(sine0) >= GOOD_STAR_DEG, without the asin.
    if sine0 >= good_star_sine {
        return Trial::Skipped;
    }
    let mean = s.pts.iter().copied().sum::<DVec2>() / m as f64;
    let spacing = tri.spacing(v);
    s.limits2.clear();
    s.limits2.extend(s.ring.iter().map(|&u| {
        let limit = MIN_DISTANCE_FACTOR * spacing.min(tri.spacing(u));
        limit * limit
    }));
    for step in [1.0, 0.5] {
        let p = p0 + step * (mean - p0);
        if p == p0 || !p.is_finite() {
            continue;
        }
        let short = s
            .pts
            .iter()
            .zip(&s.limits2)
            .any(|(&q, &limit2)| p.distance_squared(q) < limit2);
        if short {
            continue;
        }
        // A trial whose smallest angle is below the star's is refused at
        // its first such triangle, the worst at p0 tried first.
        if let Some((sine, sum, _)) = star_shape(p, &s.pts, &s.edges, sine0, worst_k, &mut s.ratios)
        {
            // sine >= sine0, so the smallest angle has not shrunk (the asin
            // is monotone): the summed ratio decides, or a gain of the
            // angle itself.
            if sum > sum0 + MIN_RATIO_GAIN
                || (sine > sine0 && degrees_of_sine(sine) > degrees_of_sine(sine0) + MIN_GAIN_DEG)
            {
                return Trial::Move(p);
            }
        }
    }
    Trial::Refused
}

/// One block's part of a [`smooth_worst`] sweep: its due inner free
/// nodes in index order, each tried by [`laplacian_trial`] with the
/// block's moves so far (`due`, `next` and `moved` are the block's parts of
/// the sweep's arrays; a move marks its ring for the next sweep, and its
/// ring nodes ahead for this one). Its due cut nodes are left for the
/// sweep's cut phase.
#[allow(clippy::too_many_arguments)]
fn sweep_block(
    tri: &Triangulation,
    start: u32,
    good_star_sine: f64,
    due: &mut [bool],
    next: &mut [bool],
    moved: &mut [bool],
    rings: &mut BlockRings,
    s: &mut TrialScratch,
) -> BlockMoves {
    let len = due.len();
    let mut local = block_positions(tri, start, len, &mut s.local);
    let mut out = BlockMoves::default();
    for k in 0..len {
        let v = start + k as u32;
        if !due[k] || tri.kind(v).is_fixed() {
            continue;
        }
        if !rings.ring_into(tri, v, k, len, &mut s.ring) {
            next[k] = false;
            continue;
        }
        if !ring_inside(&s.ring, start, len) {
            out.cut.push(v);
            continue;
        }
        // Tried now: the next sweep tries it again only when its star
        // changes from here on (a trial of an unchanged star would be
        // refused again).
        next[k] = false;
        let at = Positions {
            tri,
            start,
            local: &local,
        };
        match laplacian_trial(at, v, good_star_sine, s) {
            Trial::Move(p) => {
                local[k] = p;
                out.moves.push((v, p));
                moved[k] = true;
                next[k] = true;
                for &u in &s.ring {
                    let j = (u - start) as usize;
                    next[j] = true;
                    if u > v {
                        due[j] = true; // still ahead in this sweep
                    }
                }
            }
            Trial::Refused => out.refused += 1,
            Trial::Skipped => {}
        }
    }
    s.local = local;
    out
}

/// Worst-element smoothing for the quality method: `iterations`
/// Gauss-Seidel sweeps over the free nodes, in the order of
/// [`BLOCK_NODES`]: each block's inner nodes by index, block by block,
/// then the cut nodes by index (deterministic). Each node is tried at the
/// mean of its neighbours (the Laplacian position), then half way there; a
/// trial is kept only when every triangle of the node's star stays strictly
/// counter-clockwise (exact orient2d) and the star's smallest angle does
/// not shrink, growing either it or the star's mean radius ratio, and no
/// neighbour comes closer than [`MIN_DISTANCE_FACTOR`] x the smaller
/// spacing. So no move inverts or flattens a triangle, and no move makes
/// the worst triangle of a star worse. The first sweep tries the nodes of
/// the triangles below [`GOOD_STAR_DEG`] (or, with `only`, those nodes and
/// their neighbours), each later one the nodes whose star has changed (a
/// node of it moved) since their last trial. The blocks' inner nodes are
/// swept on up to `threads` threads (from [`PARALLEL_MIN_NODES`] due
/// nodes), with the same result for any thread count. Delaunay flips
/// follow, around the nodes that moved. Without `only`, the nodes of the
/// triangles below [`OPTIMIZE_BELOW_DEG`] at the start are appended to
/// `seeds` (the start of [`optimize_angles`], found in the same pass over
/// the triangles).
pub fn smooth_worst(
    tri: &mut Triangulation,
    iterations: u32,
    only: Option<&[u32]>,
    seeds: &mut Vec<u32>,
    threads: usize,
) -> Result<SmoothCounts, MeshError> {
    let mut counts = SmoothCounts::default();
    let n = tri.vertex_count() as u32;
    if iterations == 0 {
        if only.is_none() {
            // The seeds alone.
            let seed_sine = OPTIMIZE_BELOW_DEG.to_radians().sin();
            for t in tri.live_triangles() {
                let [a, b, c] = tri.corners(t);
                if sine_min_angle_and_radius_ratio(a, b, c).0 < seed_sine {
                    seeds.extend_from_slice(&tri.triangle(t).v);
                }
            }
        }
        return Ok(counts);
    }
    let mut fan = Fan::default();
    // The smallest sine whose degrees_of_sine is at least GOOD_STAR_DEG
    // (found from the rounded sine by steps of one unit in the last place, on
    // the bits of a positive double: bounded, a few at most),
    // so that the test needs no asin and decides as it would with one.
    let mut good_star_sine = GOOD_STAR_DEG.to_radians().sin();
    for _ in 0..64 {
        if degrees_of_sine(good_star_sine) < GOOD_STAR_DEG {
            good_star_sine = f64::from_bits(good_star_sine.to_bits() + 1);
        } else if degrees_of_sine(f64::from_bits(good_star_sine.to_bits() - 1)) >= GOOD_STAR_DEG {
            good_star_sine = f64::from_bits(good_star_sine.to_bits() - 1);
        } else {
            break;
        }
    }
    // The nodes to try in this sweep: at first every node of a triangle
    // below GOOD_STAR_DEG (one pass over the triangles: a star with none is
    // left alone anyway), or those of `only` and their neighbours; then
    // those next to a node that moved (a star nothing moved in stays as it
    // was judged).
    let mut due = vec![false; n as usize];
    if only.is_none() {
        let good_sine = GOOD_STAR_DEG.to_radians().sin();
        let seed_sine = OPTIMIZE_BELOW_DEG.to_radians().sin();
        for t in tri.live_triangles() {
            let [a, b, c] = tri.corners(t);
            let sine = sine_min_angle_and_radius_ratio(a, b, c).0;
            if sine < good_sine {
                for v in tri.triangle(t).v {
                    due[v as usize] = true;
                }
                if sine < seed_sine {
                    seeds.extend_from_slice(&tri.triangle(t).v);
                }
            }
        }
    }
    for &v in only.unwrap_or(&[]) {
        due[v as usize] = true;
        tri.fan_into(v, &mut fan);
        for &t in &fan.triangles {
            for u in tri.triangle(t).v {
                due[u as usize] = true;
            }
        }
    }
    let mut due_next = vec![false; n as usize];
    let mut was_moved = vec![false; n as usize];
    let mut scratch: Vec<TrialScratch> = (0..threads.max(1))
        .map(|_| TrialScratch::default())
        .collect();
    let (mut cut, mut moved_now): (Vec<u32>, Vec<u32>) = (Vec::new(), Vec::new());
    let len = block_len(tri);
    let mut rings: Vec<BlockRings> = (0..(n as usize).saturating_sub(RECTANGLE_VERTICES as usize))
        .step_by(len)
        .map(|_| BlockRings::default())
        .collect();
    for _ in 0..iterations {
        let mut moved_this_sweep = 0usize;
        let parallel = due.iter().filter(|&&d| d).count() >= PARALLEL_MIN_NODES;
        // The blocks' inner nodes, at once.
        let parts: Vec<_> = block_parts(&mut due, len)
            .into_iter()
            .zip(block_parts(&mut due_next, len))
            .zip(block_parts(&mut was_moved, len))
            .zip(rings.iter_mut())
            .collect();
        cut.clear();
        moved_now.clear();
        counts.refused += sweep_inner(
            tri,
            len,
            &mut scratch,
            parts,
            parallel,
            |tri, start, s, (((due, next), moved), rings)| {
                sweep_block(tri, start, good_star_sine, due, next, moved, rings, s)
            },
            &mut moved_now,
            &mut cut,
        )?;
        moved_this_sweep += moved_now.len();
        // Then the cut nodes, one by one by index.
        let s = &mut scratch[0];
        for &v in &cut {
            due_next[v as usize] = false;
            let k = (v - RECTANGLE_VERTICES) as usize;
            if !rings[k / len].ring_into(tri, v, k % len, len, &mut s.ring) {
                continue;
            }
            match laplacian_trial(Positions::of(tri), v, good_star_sine, s) {
                Trial::Move(p) => {
                    tri.set_position(v, p);
                    moved_this_sweep += 1;
                    was_moved[v as usize] = true;
                    due_next[v as usize] = true;
                    for &u in &s.ring {
                        due_next[u as usize] = true;
                        if u > v {
                            due[u as usize] = true;
                        }
                    }
                }
                Trial::Refused => counts.refused += 1,
                Trial::Skipped => {}
            }
        }
        counts.moves += moved_this_sweep;
        if moved_this_sweep == 0 {
            break;
        }
        std::mem::swap(&mut due, &mut due_next);
        due_next.iter_mut().for_each(|d| *d = false);
    }
    drop((due, due_next, cut, moved_now, scratch, rings));
    let moved: Vec<u32> = (0..n).filter(|&v| was_moved[v as usize]).collect();
    drop(was_moved);
    counts.flips += tri.legalize_around(&moved, "smoothing", None, threads)?;
    Ok(counts)
}

/// [`optimize_angles`] works on the stars of the triangles whose smallest
/// angle is below this, in degrees: well above any bar, so that the worst
/// triangles of a good mesh are raised too, and below the bulk of a frontal
/// mesh (whose median triangle is above 55 degrees), so that the pass
/// touches few nodes.
pub const OPTIMIZE_BELOW_DEG: f64 = 50.0;

/// [`best_position`] raises a star's smallest angle up to this, in degrees;
/// above it the star's summed radius ratio decides (a larger smallest angle
/// there would cost its neighbours more radius ratio than it gains).
pub const OPTIMIZE_CAP_DEG: f64 = 42.5;

/// Rounds of [`optimize_angles`]: each visits the nodes next to a node that
/// moved in the round before.
const OPTIMIZE_ROUNDS: usize = 4;

/// Star evaluations of one node's pattern search in [`optimize_angles`]
/// when its star's smallest angle is below [`OPTIMIZE_CAP_DEG`] (its
/// candidates included).
const OPTIMIZE_EVALUATIONS: usize = 48;

/// Gradient steps of one node's search in [`optimize_angles`] when its star
/// is at [`OPTIMIZE_CAP_DEG`] already (its summed radius ratio at stake
/// only), each a line search of at most [`OPTIMIZE_LINE_TRIALS`] trials.
const OPTIMIZE_RATIO_STEPS: usize = 3;

/// See [`OPTIMIZE_RATIO_STEPS`].
const OPTIMIZE_LINE_TRIALS: usize = 4;

/// A move made for the summed radius ratio alone has the next round of
/// [`optimize_angles`] try its neighbours only when it raised the sum by at
/// least this much (a smaller change leaves their stars as they were
/// judged, near enough). At 3e-3 the pass took 3.5 % more of ratio_holes'
/// meshing instructions for a mean 2r/R higher by 1e-4 at most on the
/// shared cases.
const OPTIMIZE_PROPAGATE_GAIN: f64 = 1e-2;

/// A move of [`best_position`] that keeps its star's capped smallest angle
/// must raise the star's summed radius ratio by at least this much: no node
/// is moved for a gain no figure shows.
const OPTIMIZE_RATIO_GAIN: f64 = 1e-4;

/// The pattern search's first step, times the star's mean edge length; it
/// halves down to [`OPTIMIZE_LAST_STEP`].
const OPTIMIZE_FIRST_STEP: f64 = 0.125;

/// See [`OPTIMIZE_FIRST_STEP`].
const OPTIMIZE_LAST_STEP: f64 = 1.0 / 1024.0;

/// The objective of [`best_position`] at `x` (relative to the node's old
/// position, as the ring `q`), when it beats `best`: the squared sine of
/// the star's smallest angle, capped at `cap2`, and, when that is at the
/// cap, the sum of the star's radius ratios (else 0: below the cap a tie
/// of the smallest angle decides nothing). `None` when it does not beat
/// `best` (a larger capped smallest angle, or the same at the cap and a
/// larger sum), when a triangle is not counter-clockwise in floating point,
/// or when `x` comes closer to a ring node than its `limit2` (squared). The
/// smallest angle lies opposite the shortest side, its sine is 2A times
/// that side over the product of the three: no square root, and a trial
/// stops at its first triangle below `best`. Plain floating point: the
/// search's objective; the point it keeps is checked exactly.
fn star_objective(
    x: DVec2,
    s: &StarScratch,
    cap2: f64,
    best: (f64, f64, usize),
) -> Option<(f64, f64, usize)> {
    // The sum decides only at the cap: while the best so far is below it,
    // the sum is computed once a trial reaches it.
    let at_cap = best.0 >= cap2;
    let m = s.corners.len();
    let mut worst2 = cap2;
    let mut worst_k = best.2;
    if at_cap {
        let mut sum = 0.0;
        let mut u = s.q[m - 1] - x;
        let mut lu = u.length_squared();
        let mut ru = lu.sqrt();
        // The triangle (x, q[k - 1], q[k]), `c` the corner of q[k].
        for c in &s.corners {
            let w = c.q - x;
            let cross = u.perp_dot(w);
            let lw = w.length_squared();
            if cross <= 0.0 || lw < c.limit2 {
                return None;
            }
            let product2 = lu * lw * c.edge2;
            let sine2 = cross * cross * min_of(min_of(lu, lw), c.edge2) / product2;
            if sine2 < best.0 {
                return None;
            }
            let rw = lw.sqrt();
            sum += radius_ratio(cross, ru, rw, c.edge);
            ru = rw;
            u = w;
            lu = lw;
        }
        // Every triangle is at or above best.0 >= cap2: the capped smallest
        // angle is the cap, and it does not beat the best's; the sum decides.
        return (sum > best.1).then_some((worst2, sum, worst_k));
    }
    // Below the cap the smallest angle alone decides: the triangles from
    // the one that limited the best so far (`best.2`), where a trial that
    // does not beat it most likely fails first.
    let mut k = best.2;
    let mut tightest = f64::INFINITY;
    let mut u = s.q[if k == 0 { m - 1 } else { k - 1 }] - x;
    let mut lu = u.length_squared();
    for _ in 0..m {
        let c = &s.corners[k];
        let w = c.q - x;
        let cross = u.perp_dot(w);
        let lw = w.length_squared();
        if cross <= 0.0 || lw < c.limit2 {
            return None;
        }
        let product2 = lu * lw * c.edge2;
        let sine2 = cross * cross * min_of(min_of(lu, lw), c.edge2) / product2;
        if sine2 < best.0 {
            return None;
        }
        worst2 = min_of(sine2, worst2);
        if sine2 < tightest {
            tightest = sine2;
            worst_k = k;
        }
        u = w;
        lu = lw;
        k = if k + 1 == m { 0 } else { k + 1 };
    }
    if worst2 < cap2 {
        // Below the cap a tie of the smallest angle decides nothing.
        return (worst2 > best.0).then_some((worst2, 0.0, worst_k));
    }
    // The first trial at the cap beats the best whatever its sum.
    let mut sum = 0.0;
    let mut u = s.q[m - 1] - x;
    let mut ru = u.length();
    for c in &s.corners {
        let w = c.q - x;
        let rw = w.length();
        sum += radius_ratio(u.perp_dot(w), ru, rw, c.edge);
        u = w;
        ru = rw;
    }
    Some((worst2, sum, worst_k))
}

/// 2r/R of a triangle of twice the area `cross` and sides `l0`, `l1`, `l2`:
/// 4 (2A)^2 / (perimeter l0 l1 l2), as in `sine_min_angle_and_radius_ratio`.
#[inline]
fn radius_ratio(cross: f64, l0: f64, l1: f64, l2: f64) -> f64 {
    min_of(4.0 * cross * cross / ((l0 + l1 + l2) * (l0 * l1 * l2)), 1.0)
}

/// The gradient at `x` of the summed radius ratio of [`star_objective`]'s
/// star (its triangles counter-clockwise at `x`): per triangle (x, a, b),
/// with 2A its doubled area, P its perimeter and l_a, l_b its sides at x,
/// 2r/R (2 grad(2A) / 2A - grad(l_a + l_b) / P - grad(l_a) / l_a -
/// grad(l_b) / l_b), grad(2A) = (b - a) turned a quarter counter-clockwise
/// and grad(l_a) = (x - a) / l_a. One pass, the cost of one evaluation.
fn ratio_gradient(x: DVec2, s: &StarScratch) -> DVec2 {
    let mut g = DVec2::ZERO;
    let mut a = s.q[s.q.len() - 1];
    let mut da = x - a;
    let mut la = da.length();
    for c in &s.corners {
        let b = c.q;
        let db = x - b;
        let lb = db.length();
        let cross = (a - x).perp_dot(b - x);
        let perimeter = la + lb + c.edge;
        let ratio = 4.0 * cross * cross / (perimeter * la * lb * c.edge);
        // A ratio rounded up to 1 is at its maximum.
        if ratio < 1.0 {
            let (ga, gb) = (da / la, db / lb);
            g += ratio * (2.0 * (b - a).perp() / cross - (ga + gb) / perimeter - ga / la - gb / lb);
        }
        a = b;
        da = db;
        la = lb;
    }
    g
}

/// The ring of `v`'s star in counter-clockwise order (the other corners of
/// its triangles, `ring[k]` and `ring[k + 1]` with `v` forming one), or
/// false when `v` is fixed or its fan is not closed.
fn star_ring(tri: &Triangulation, v: u32, ring: &mut Vec<u32>) -> bool {
    !tri.kind(v).is_fixed() && tri.ring_into(v, ring)
}

/// A ring node of [`star_objective`]'s star: its position `q` (relative to
/// the node's old position), the squared length and the length of the ring
/// edge from the ring node before it to it, and the squared distance the
/// node may come to it.
#[derive(Clone, Copy)]
struct Corner {
    q: DVec2,
    edge2: f64,
    edge: f64,
    limit2: f64,
}

/// Scratch of [`optimize_angles`]' search for one node, with the pass's
/// thresholds as squared sines and what the last search found.
#[derive(Default)]
struct StarScratch {
    /// The positions of the block being swept ([`Positions::local`]).
    local: Vec<DVec2>,
    ring: Vec<u32>,
    q: Vec<DVec2>,
    corners: Vec<Corner>,
    old_sines: Vec<f64>,
    /// The sine of [`OPTIMIZE_BELOW_DEG`] and the squared sine of
    /// [`OPTIMIZE_CAP_DEG`].
    below_sine: f64,
    cap2: f64,
    /// The last position returned: whether its star's smallest angle was
    /// below the cap, and the gain of its summed radius ratio.
    at_stake: bool,
    ratio_gain: f64,
}

impl StarScratch {
    /// The scratch of [`optimize_angles`]' thresholds (those of the
    /// boundary row's passes too).
    fn for_optimisation() -> Self {
        let cap = OPTIMIZE_CAP_DEG.to_radians().sin();
        StarScratch {
            below_sine: OPTIMIZE_BELOW_DEG.to_radians().sin(),
            cap2: cap * cap,
            ..StarScratch::default()
        }
    }
}

/// The best position found for free node `v`, by the objective of
/// [`star_objective`]: the star's smallest angle (max-min) up to
/// [`OPTIMIZE_CAP_DEG`], then the star's summed radius ratio; `None` when
/// no position raises the smallest angle by [`MIN_GAIN_DEG`], or keeps it
/// and raises the summed ratio by [`OPTIMIZE_RATIO_GAIN`]. Candidates: the
/// mean of the ring, the mean of the apices that make each ring edge's
/// triangle equilateral and, when the star is below the cap, each of those
/// apices. From the best of all, below the cap, a compass search (eight
/// directions, the step halved when none improves) of
/// [`OPTIMIZE_EVALUATIONS`] evaluations at most; at the cap, where only the
/// summed ratio can gain, [`OPTIMIZE_RATIO_STEPS`] steps up its analytic
/// gradient ([`ratio_gradient`]), each a halving line search of
/// [`OPTIMIZE_LINE_TRIALS`] trials at most that must keep the cap.
/// The point kept passes the exact tests: every star triangle strictly
/// counter-clockwise (orient2d), no ring node closer than
/// [`MIN_DISTANCE_FACTOR`] x the smaller spacing, and no triangle that was at
/// least `floor_sine` (the sine of the bar) falls below it.
fn best_position(at: Positions<'_>, v: u32, floor_sine: f64, s: &mut StarScratch) -> Option<DVec2> {
    if !star_ring(at.tri, v, &mut s.ring) {
        return None;
    }
    best_position_in_ring(at, v, floor_sine, s)
}

/// [`best_position`] of `v`, its ring in `s.ring` already.
fn best_position_in_ring(
    at: Positions<'_>,
    v: u32,
    floor_sine: f64,
    s: &mut StarScratch,
) -> Option<DVec2> {
    let tri = at.tri;
    let p0 = at.point(v);
    // Local coordinates: the UTM case sits millions of units from the origin.
    s.q.clear();
    s.q.extend(s.ring.iter().map(|&u| at.point(u) - p0));
    let m = s.q.len();
    // The old sines, as `sine_min_angle_and_radius_ratio(0, q[k], q[k + 1])`
    // gives them (bit for bit), each spoke measured once; and the sum of
    // the spokes' lengths, in ring order.
    s.old_sines.clear();
    let mut len_sum = 0.0;
    let mut la = s.q[0].length();
    for k in 0..m {
        let (a, b) = (s.q[k], s.q[if k + 1 == m { 0 } else { k + 1 }]);
        let lb = b.length();
        let (l0, l1, l2) = (la, (b - a).length(), lb);
        let twice_area = a.perp_dot(b).abs();
        let sine = min_of(
            twice_area * min_of(min_of(l0, l1), l2) / (l0 * l1 * l2),
            1.0,
        );
        s.old_sines.push(sine);
        len_sum += la;
        la = lb;
    }
    // A star whose triangles are all above the pass's threshold is left.
    if s.old_sines.iter().all(|&x| x >= s.below_sine) {
        return None;
    }
    s.corners.clear();
    for k in 0..m {
        let edge2 = s.q[if k == 0 { m - 1 } else { k - 1 }].distance_squared(s.q[k]);
        s.corners.push(Corner {
            q: s.q[k],
            edge2,
            edge: edge2.sqrt(),
            limit2: 0.0,
        });
    }
    for (c, &u) in s.corners.iter_mut().zip(&s.ring) {
        let limit = MIN_DISTANCE_FACTOR * tri.spacing(v).min(tri.spacing(u));
        c.limit2 = limit * limit;
    }
    let cap2 = s.cap2;
    let f0 = star_objective(
        DVec2::ZERO,
        s,
        cap2,
        (f64::NEG_INFINITY, f64::NEG_INFINITY, 0),
    )?;
    let mut best = DVec2::ZERO;
    let mut f_best = f0;
    let try_point = |x: DVec2, best: &mut DVec2, f_best: &mut (f64, f64, usize)| -> bool {
        match star_objective(x, s, cap2, *f_best) {
            Some(f) => {
                *best = x;
                *f_best = f;
                true
            }
            _ => false,
        }
    };
    let half_sqrt3 = 0.5 * 3f64.sqrt();
    let angle_at_stake = f0.0 < cap2;
    let mut centre = DVec2::ZERO;
    let mut apices = DVec2::ZERO;
    for k in 0..m {
        let (a, b) = (s.q[k], s.q[if k + 1 == m { 0 } else { k + 1 }]);
        centre += a;
        let apex = 0.5 * (a + b) + half_sqrt3 * (b - a).perp();
        apices += apex;
        if angle_at_stake {
            try_point(apex, &mut best, &mut f_best);
        }
    }
    // The mean of the ring and the mean of the ideal apices (where a star
    // of equal triangles would put the node).
    try_point(centre / m as f64, &mut best, &mut f_best);
    try_point(apices / m as f64, &mut best, &mut f_best);
    let mean_len = len_sum / m as f64;
    let mut evaluations = m + 2;
    let mut step = OPTIMIZE_FIRST_STEP * mean_len;
    let last = OPTIMIZE_LAST_STEP * mean_len;
    const DIRECTIONS: [DVec2; 8] = [
        DVec2::new(1.0, 0.0),
        DVec2::new(
            std::f64::consts::FRAC_1_SQRT_2,
            std::f64::consts::FRAC_1_SQRT_2,
        ),
        DVec2::new(0.0, 1.0),
        DVec2::new(
            -std::f64::consts::FRAC_1_SQRT_2,
            std::f64::consts::FRAC_1_SQRT_2,
        ),
        DVec2::new(-1.0, 0.0),
        DVec2::new(
            -std::f64::consts::FRAC_1_SQRT_2,
            -std::f64::consts::FRAC_1_SQRT_2,
        ),
        DVec2::new(0.0, -1.0),
        DVec2::new(
            std::f64::consts::FRAC_1_SQRT_2,
            -std::f64::consts::FRAC_1_SQRT_2,
        ),
    ];
    if !angle_at_stake {
        // The summed radius ratio alone is at stake, a smooth function of
        // the position: steps up its gradient, each a line search from the
        // last step length halving, while a trial keeps the cap.
        for _ in 0..OPTIMIZE_RATIO_STEPS {
            let g = ratio_gradient(best, s);
            let len = g.length();
            if !(len > 0.0 && len.is_finite()) {
                break;
            }
            let (from, direction) = (best, g / len);
            let mut improved = false;
            for _ in 0..OPTIMIZE_LINE_TRIALS {
                if try_point(from + step * direction, &mut best, &mut f_best) {
                    improved = true;
                    break;
                }
                step *= 0.5;
            }
            if !improved {
                break;
            }
        }
    }
    // A compass search for stars whose smallest angle is at stake.
    while angle_at_stake && step >= last && evaluations + DIRECTIONS.len() <= OPTIMIZE_EVALUATIONS {
        let from = best;
        let mut improved = false;
        evaluations += DIRECTIONS.len();
        for d in DIRECTIONS {
            improved |= try_point(from + step * d, &mut best, &mut f_best);
        }
        if !improved {
            step *= 0.5;
        }
    }
    let gain = f_best.0.sqrt().min(1.0).asin() - f0.0.sqrt().min(1.0).asin();
    if best == DVec2::ZERO
        || !(gain > MIN_GAIN_DEG.to_radians()
            || (gain >= 0.0 && f_best.1 > f0.1 + OPTIMIZE_RATIO_GAIN))
    {
        return None;
    }
    s.at_stake = angle_at_stake;
    s.ratio_gain = f_best.1 - f0.1;
    // The exact tests, on the position in the table's coordinates.
    let p = p0 + best;
    if !p.is_finite() || p == p0 {
        return None;
    }
    for k in 0..m {
        let (a, b) = (
            at.point(s.ring[k]),
            at.point(s.ring[if k + 1 == m { 0 } else { k + 1 }]),
        );
        if orient2d(p, a, b) != Orientation::CounterClockwise {
            return None;
        }
        let limit = MIN_DISTANCE_FACTOR * tri.spacing(v).min(tri.spacing(s.ring[k]));
        if p.distance_squared(a) < limit * limit {
            return None;
        }
        let sine = sine_min_angle_and_radius_ratio(p, a, b).0;
        if s.old_sines[k] >= floor_sine && sine < floor_sine {
            return None;
        }
    }
    Some(p)
}

/// The max-min search of one free node's star, for the quality guarantee
/// (`interior::guarantee`), which moves a bad triangle's free corners
/// before it inserts a point: the position [`best_position`] finds (the
/// star's smallest angle as large as it can be up to [`OPTIMIZE_CAP_DEG`],
/// then its summed radius ratio), with no triangle that was at least the
/// floor falling below it. A move therefore never adds a triangle below
/// the floor, where an insertion into a mesh this good usually does (the
/// fan of a point inserted among near-equilateral triangles has angles
/// near 30 degrees: above a bar of 30 such a point asks for more).
pub struct StarLift {
    scratch: StarScratch,
    floor_sine: f64,
}

impl StarLift {
    /// A search that keeps every triangle at `floor_deg` that was.
    pub fn new(floor_deg: f64) -> Self {
        Self {
            scratch: StarScratch::for_optimisation(),
            floor_sine: floor_deg.to_radians().sin(),
        }
    }

    /// The better position of free node `v` (`None`: none raises its
    /// star's smallest angle or, at the cap, its summed radius ratio).
    pub fn position(&mut self, tri: &Triangulation, v: u32) -> Option<DVec2> {
        if tri.kind(v).is_fixed() {
            return None;
        }
        best_position(Positions::of(tri), v, self.floor_sine, &mut self.scratch)
    }
}

/// One block's part of an [`optimize_angles`] round: its due inner free
/// nodes in index order, each searched by [`best_position`] with the
/// block's moves so far, unless judged (`due`, `judged` and `next` are the
/// block's parts of the round's arrays). A move clears the judgement of its
/// ring and, when the angle was at stake or the summed ratio rose by
/// [`OPTIMIZE_PROPAGATE_GAIN`], marks the node and its ring for the next
/// round. Its due cut nodes are left for the round's cut phase.
fn optimize_block(
    tri: &Triangulation,
    start: u32,
    floor_sine: f64,
    due: &[bool],
    judged: &mut [bool],
    next: &mut [bool],
    s: &mut StarScratch,
) -> BlockMoves {
    let len = due.len();
    let mut local = block_positions(tri, start, len, &mut s.local);
    let mut out = BlockMoves::default();
    for k in 0..len {
        let v = start + k as u32;
        if !due[k] || tri.kind(v).is_fixed() {
            continue;
        }
        if judged[k] {
            out.refused += 1;
            continue;
        }
        if !star_ring(tri, v, &mut s.ring) {
            out.refused += 1;
            judged[k] = true;
            continue;
        }
        if !ring_inside(&s.ring, start, len) {
            out.cut.push(v);
            continue;
        }
        let at = Positions {
            tri,
            start,
            local: &local,
        };
        match best_position_in_ring(at, v, floor_sine, s) {
            Some(p) => {
                local[k] = p;
                out.moves.push((v, p));
                let spread = s.at_stake || s.ratio_gain >= OPTIMIZE_PROPAGATE_GAIN;
                if spread {
                    next[k] = true;
                }
                for &u in &s.ring {
                    let j = (u - start) as usize;
                    judged[j] = false;
                    if spread {
                        next[j] = true;
                    }
                }
            }
            None => {
                out.refused += 1;
                judged[k] = true;
            }
        }
    }
    s.local = local;
    out
}

/// Max-min angle optimisation of the free nodes around the worst triangles,
/// for the quality method after its guarantee. The nodes tried first are
/// `seeds` (the nodes of the triangles below [`OPTIMIZE_BELOW_DEG`] that
/// [`smooth_worst`] found) and those of the triangles around every node
/// from `added_from` on (the clean-up's and the guarantee's points); no pass
/// over the whole table. Each free node whose star has a triangle below
/// [`OPTIMIZE_BELOW_DEG`] moves to the position [`best_position`] finds
/// (the star's smallest angle as large as it can be up to
/// [`OPTIMIZE_CAP_DEG`], then its summed radius ratio), when that is
/// better; Delaunay flips around the nodes that moved follow each round,
/// and the next round tries the neighbours of the nodes that moved (of
/// those moved for the summed ratio alone, only where it rose by
/// [`OPTIMIZE_PROPAGATE_GAIN`]), for [`OPTIMIZE_ROUNDS`] rounds at most. A move never lowers its star's
/// smallest angle and never takes a triangle that was at least `floor_deg`
/// below it (a flip only raises the smallest angle of the pair it flips),
/// so the pass keeps the guarantee. Nodes are visited Gauss-Seidel in the
/// order of [`BLOCK_NODES`] (deterministic), the blocks' inner nodes on up
/// to `threads` threads, with the same result for any thread count. A
/// fixed node is never searched (nor counted as refused).
pub fn optimize_angles(
    tri: &mut Triangulation,
    floor_deg: f64,
    seeds: Vec<u32>,
    added_from: u32,
    threads: usize,
) -> Result<SmoothCounts, MeshError> {
    let mut counts = SmoothCounts::default();
    let n = tri.vertex_count();
    let mut due = vec![false; n];
    for &v in &seeds {
        due[v as usize] = true;
    }
    drop(seeds);
    let mut fan = Fan::default();
    for v in added_from..n as u32 {
        tri.fan_into(v, &mut fan);
        for &t in &fan.triangles {
            for u in tri.triangle(t).v {
                due[u as usize] = true;
            }
        }
    }
    let floor_sine = floor_deg.to_radians().sin();
    let mut scratch: Vec<StarScratch> = (0..threads.max(1))
        .map(|_| StarScratch::for_optimisation())
        .collect();
    let mut moved_round: Vec<u32> = Vec::new();
    let mut next = vec![false; n];
    // `judged[v]`: v's last search found nothing and its star (ring, its
    // order, every position in it) has not changed since; a search of it
    // again would find nothing again, so it counts as refused unsearched.
    // A move clears it for the node's ring, a flip for the corners of the
    // two triangles it rewrites.
    let mut judged = vec![false; n];
    let mut flipped: Vec<u32> = Vec::new();
    let mut cut: Vec<u32> = Vec::new();
    let len = block_len(tri);
    for _ in 0..OPTIMIZE_ROUNDS {
        moved_round.clear();
        let parallel = due.iter().filter(|&&d| d).count() >= PARALLEL_MIN_NODES;
        // The blocks' inner nodes, at once.
        let parts: Vec<_> = due[RECTANGLE_VERTICES as usize..]
            .chunks(len)
            .zip(block_parts(&mut judged, len))
            .zip(block_parts(&mut next, len))
            .collect();
        cut.clear();
        counts.refused += sweep_inner(
            tri,
            len,
            &mut scratch,
            parts,
            parallel,
            |tri, start, s, ((due, judged), next)| {
                optimize_block(tri, start, floor_sine, due, judged, next, s)
            },
            &mut moved_round,
            &mut cut,
        )?;
        // Then the cut nodes, one by one by index.
        let s = &mut scratch[0];
        for &v in &cut {
            if judged[v as usize] {
                counts.refused += 1;
                continue;
            }
            match best_position(Positions::of(tri), v, floor_sine, s) {
                Some(p) => {
                    tri.set_position(v, p);
                    moved_round.push(v);
                    let spread = s.at_stake || s.ratio_gain >= OPTIMIZE_PROPAGATE_GAIN;
                    if spread {
                        next[v as usize] = true;
                    }
                    for &u in &s.ring {
                        judged[u as usize] = false;
                        if spread {
                            next[u as usize] = true;
                        }
                    }
                }
                None => {
                    counts.refused += 1;
                    judged[v as usize] = true;
                }
            }
        }
        counts.moves += moved_round.len();
        if moved_round.is_empty() {
            break;
        }
        moved_round.sort_unstable();
        flipped.clear();
        counts.flips +=
            tri.legalize_around(&moved_round, "smoothing", Some(&mut flipped), threads)?;
        for &t in &flipped {
            for u in tri.triangle(t).v {
                judged[u as usize] = false;
            }
        }
        std::mem::swap(&mut due, &mut next);
        next.iter_mut().for_each(|d| *d = false);
    }
    Ok(counts)
}

/// A boundary node whose angle in its domain is within this many degrees
/// of 180 lies on a straight stretch, for [`mend_boundary_fans`].
pub const STRAIGHT_TOLERANCE_DEG: f64 = 30.0;

/// Sweeps of moves after a flip of [`mend_boundary_fans`] (over i2, i1, i3
/// and i2's star; fewer when a sweep moves nothing).
const MEND_SWEEPS: usize = 3;

/// The boundary row of the quality method, after its optimisation: a node
/// on a straight stretch of the boundary is best met by three triangles
/// (one interior neighbour per 60 degrees). Where the first row of
/// interior nodes has one too many for it, the node has four, its middle
/// interior edge b-i2 between neighbours i1, i2, i3; no move of i2 mends
/// that. This pass flips b-i2 to i1-i3, then moves i2, i1, i3 and the other
/// free nodes of i2's star to their stars' best positions
/// ([`best_position`], [`MEND_SWEEPS`] Gauss-Seidel sweeps at most), and
/// keeps the change only when the triangles of b's fan and of those stars
/// gain summed radius ratio, their smallest angle stays at least
/// min(before, `floor_deg`) and the new edge i1-i3 is locally Delaunay;
/// otherwise flip and moves are undone. One visit per boundary node in
/// index order (deterministic), Delaunay flips around the nodes moved.
/// Returns the counts and the nodes moved with their neighbours (sorted),
/// for the optimisation to continue from.
///
/// ```text
///   i1   i2   i3          i1---i2---i3        then i2 (and its star's
///     \   |   /      ->     \       /         free nodes) to their best
///   b0-\--b--/-b2         b0-\--b--/-b2       positions: i2 off the row
/// ```
pub fn mend_boundary_fans(
    tri: &mut Triangulation,
    floor_deg: f64,
) -> Result<(SmoothCounts, Vec<u32>), MeshError> {
    let mut counts = SmoothCounts::default();
    let floor_sine = floor_deg.to_radians().sin();
    let mut scratch = StarScratch::for_optimisation();
    let mut fan = Fan::default();
    let mut work = MendScratch::default();
    let mut moved: Vec<u32> = Vec::new();
    let mut mended = 0;
    for b in RECTANGLE_VERTICES..tri.vertex_count() as u32 {
        if !tri.kind(b).is_fixed() {
            continue;
        }
        tri.fan_into(b, &mut fan);
        if fan.closed || fan.triangles.len() != 4 || !straight_open_fan(tri, b, &fan) {
            continue;
        }
        if mend_fan(tri, b, &mut fan, &mut work, floor_sine, &mut scratch) {
            mended += 1;
            moved.extend_from_slice(&work.nodes);
        } else {
            counts.refused += 1;
        }
    }
    moved.sort_unstable();
    moved.dedup();
    counts.moves = moved.len();
    let (flips, touched) = settle_row(tri, moved, &mut fan)?;
    counts.flips = mended + flips;
    Ok((counts, touched))
}

/// The nodes a boundary-row pass moved (sorted, no repeats): Delaunay
/// flips around them, then they and the nodes of their triangles, the
/// free ones, sorted: where the optimisation continues. Returns the flips
/// and those nodes (none when none moved).
fn settle_row(
    tri: &mut Triangulation,
    mut moved: Vec<u32>,
    fan: &mut Fan,
) -> Result<(usize, Vec<u32>), MeshError> {
    if moved.is_empty() {
        return Ok((0, moved));
    }
    let flips = tri.legalize_around(&moved, "smoothing", None, 1)?;
    let changed = moved.len();
    for j in 0..changed {
        tri.fan_into(moved[j], fan);
        for &t in &fan.triangles {
            moved.extend(tri.triangle(t).v);
        }
    }
    moved.retain(|&v| !tri.kind(v).is_fixed());
    moved.sort_unstable();
    moved.dedup();
    Ok((flips, moved))
}

/// True when `b`'s open fan lies in its domain, its end sides are
/// constrained (or the mesh boundary) and its inner sides are not, and its
/// angles sum to within [`STRAIGHT_TOLERANCE_DEG`] of 180 degrees.
fn straight_open_fan(tri: &Triangulation, b: u32, fan: &Fan) -> bool {
    let m = fan.triangles.len();
    let mut sum = 0.0;
    for (j, &t) in fan.triangles.iter().enumerate() {
        if tri.domain(t) == 0 {
            return false;
        }
        let tr = tri.triangle(t);
        let Some(k) = tr.index_of(b) else {
            return false;
        };
        let [p, a, c] = [tr.v[k], tr.v[(k + 1) % 3], tr.v[(k + 2) % 3]].map(|u| tri.point(u));
        let (u, w) = (a - p, c - p);
        sum += u.perp_dot(w).abs().atan2(u.dot(w)).to_degrees();
        // The side (b, c) is shared with the next triangle of the fan: it
        // is opposite a, index k + 1.
        let side = (k + 1) % 3;
        let cut = tri.edge_flags(t, side) & CONSTRAINED != 0 || tr.n[side] == crate::NO_NEIGHBOR;
        if (j + 1 < m) == cut {
            return false;
        }
    }
    (sum - 180.0).abs() <= STRAIGHT_TOLERANCE_DEG
}

/// [`mend_boundary_fans`] at boundary node `b` with its four-triangle fan:
/// the flip, then [`MEND_SWEEPS`] sweeps of moves of the free nodes among
/// i2, i1, i3 and i2's star to their stars' best positions; kept (returns
/// true, the nodes in `work.nodes`) or undone.
fn mend_fan(
    tri: &mut Triangulation,
    b: u32,
    fan: &mut Fan,
    work: &mut MendScratch,
    floor_sine: f64,
    s: &mut StarScratch,
) -> bool {
    let t = fan.triangles[1];
    let tr = tri.triangle(t);
    let Some(k) = tr.index_of(b) else {
        return false;
    };
    let (i1, i2) = (tr.v[(k + 1) % 3], tr.v[(k + 2) % 3]);
    let side = (k + 1) % 3;
    let next = tri.triangle(fan.triangles[2]);
    let Some(kn) = next.index_of(b) else {
        return false;
    };
    let i3 = next.v[(kn + 2) % 3];
    if tri.kind(i2).is_fixed() || tri.edge_flags(t, side) & CONSTRAINED != 0 {
        return false;
    }
    // The region: b's fan and the stars of the nodes that may move (the
    // flip reuses its two slots, a move changes its node's star only).
    work.nodes.clear();
    work.nodes.extend(
        [i2, i1, i3]
            .into_iter()
            .filter(|&v| !tri.kind(v).is_fixed()),
    );
    work.region.clear();
    work.region.extend_from_slice(&fan.triangles);
    tri.fan_into(i2, fan);
    for &t in &fan.triangles {
        for u in tri.triangle(t).v {
            if !tri.kind(u).is_fixed() && !work.nodes.contains(&u) {
                work.nodes.push(u);
            }
        }
    }
    work.old.clear();
    for &v in &work.nodes {
        tri.fan_into(v, fan);
        work.region.extend_from_slice(&fan.triangles);
        work.old.push(tri.point(v));
    }
    work.region.sort_unstable();
    work.region.dedup();
    let (worst0, sum0) = region_shapes(tri, &work.region);
    if tri.flip(t, side).is_none() {
        return false;
    }
    let mut moved = false;
    for _ in 0..MEND_SWEEPS {
        let mut any = false;
        for &v in &work.nodes {
            if let Some(p) = best_position(Positions::of(tri), v, floor_sine, s) {
                tri.set_position(v, p);
                any = true;
            }
        }
        moved |= any;
        if !any {
            break;
        }
    }
    if moved {
        let (worst1, sum1) = region_shapes(tri, &work.region);
        let legal = tri
            .find_edge(i1, i3)
            .is_some_and(|(e, j)| !tri.edge_is_illegal(e, j));
        if legal && sum1 > sum0 + OPTIMIZE_RATIO_GAIN && worst1 >= worst0.min(floor_sine) {
            return true;
        }
        for (&v, &p) in work.nodes.iter().zip(&work.old) {
            tri.set_position(v, p);
        }
    }
    // Undo: the flip back restores b-i2 (the quadrilateral was convex).
    if let Some((e, j)) = tri.find_edge(i1, i3) {
        tri.flip(e, j);
    }
    false
}

/// Sweeps of moves after an insertion of [`grow_short_rows`].
const GROW_SWEEPS: usize = 3;

/// The boundary row's other defect, after [`mend_boundary_fans`]'s: a
/// boundary node b on a straight stretch with two triangles, its one
/// interior neighbour i about 90 degrees from either boundary edge, where
/// the first row of interior nodes has one node too few (no move of i
/// mends it: b needs a third triangle). This pass inserts a node n in the
/// triangle of the longer of b's two boundary edges, (b, c, i), at
/// 0.1 b + 0.45 c + 0.45 i (inside it, off the circumcentre on c-i, away
/// from b), then moves n, i, the free nodes of i's ring and of the
/// insertion's cavity to their stars' best positions ([`best_position`],
/// [`GROW_SWEEPS`] Gauss-Seidel sweeps at most), and keeps the change only
/// when the summed 2r/R of the triangles there rises by more than one per
/// triangle added (so that the mesh's mean 2r/R, at most 1, rises) and
/// their smallest angle stays at least min(before, `floor_deg`);
/// otherwise the moves are undone and the cavity's triangles restored in
/// place of n's fan. One visit per boundary node in index order
/// (deterministic), no node past `max_nodes`; Delaunay flips around the
/// nodes moved. Returns the counts (with the nodes inserted) and the nodes
/// moved with their neighbours (sorted), for the optimisation to continue
/// from.
///
/// ```text
///        i                  i     n          n: inserted, then i and n
///      /   \               /  \ /  \         (and their neighbours) to
///   b0------b------c     b0----b-----c       their best positions
/// ```
pub fn grow_short_rows(
    tri: &mut Triangulation,
    floor_deg: f64,
    max_nodes: usize,
) -> Result<(SmoothCounts, Vec<u32>), MeshError> {
    let mut counts = SmoothCounts::default();
    let floor_sine = floor_deg.to_radians().sin();
    let mut scratch = StarScratch::for_optimisation();
    let mut fan = Fan::default();
    let mut work = GrowScratch::default();
    let mut moved: Vec<u32> = Vec::new();
    let mut grown = 0;
    let mut undone = false;
    let boundary_nodes = tri.vertex_count() as u32;
    for b in RECTANGLE_VERTICES..boundary_nodes {
        if !tri.kind(b).is_fixed() {
            continue;
        }
        tri.fan_into(b, &mut fan);
        if fan.closed || fan.triangles.len() != 2 || !straight_open_fan(tri, b, &fan) {
            continue;
        }
        if tri.vertex_count() >= max_nodes {
            break;
        }
        // The triangle of the longer boundary edge first, then the other.
        let mut kept = false;
        for longer in [true, false] {
            match grow_row(
                tri,
                b,
                longer,
                &mut fan,
                &mut work,
                floor_sine,
                &mut scratch,
            ) {
                Grown::Kept => {
                    kept = true;
                    break;
                }
                Grown::Undone => {
                    // The undo put b's fan in other slots (and `fan` served
                    // as scratch): read it again for the other triangle.
                    undone = true;
                    tri.fan_into(b, &mut fan);
                }
                Grown::NotTried => {}
            }
        }
        if kept {
            grown += 1;
            moved.extend_from_slice(&work.nodes);
        } else {
            counts.refused += 1;
        }
    }
    if undone {
        // An undone insertion leaves the two slots its fan had more than
        // the cavity dead; the stages after this one expect none.
        tri.fill_free_slots();
    }
    moved.sort_unstable();
    moved.dedup();
    counts.moves = moved.len();
    counts.inserted = grown;
    let (flips, touched) = settle_row(tri, moved, &mut fan)?;
    counts.flips = flips;
    Ok((counts, touched))
}

/// [`grow_short_rows`] at boundary node `b` with its two-triangle fan:
/// the insertion, the moves, and the change kept (the nodes in
/// `work.nodes`, the new one first) or undone.
fn grow_row(
    tri: &mut Triangulation,
    b: u32,
    longer: bool,
    fan: &mut Fan,
    work: &mut GrowScratch,
    floor_sine: f64,
    s: &mut StarScratch,
) -> Grown {
    // The fan runs counter-clockwise: (b, a, i) then (b, i, c), a and c on
    // the boundary, i the one interior neighbour.
    let corners_from_b = |tri: &Triangulation, t: u32| {
        let tr = tri.triangle(t);
        tr.index_of(b)
            .map(|k| (tr.v[(k + 1) % 3], tr.v[(k + 2) % 3]))
    };
    let (Some((a, i)), Some((i2, c))) = (
        corners_from_b(tri, fan.triangles[0]),
        corners_from_b(tri, fan.triangles[1]),
    ) else {
        return Grown::NotTried;
    };
    if i != i2 || tri.kind(i).is_fixed() {
        return Grown::NotTried;
    }
    let pb = tri.point(b);
    let a_longer = pb.distance_squared(tri.point(a)) > pb.distance_squared(tri.point(c));
    let (t, far) = if a_longer == longer {
        (fan.triangles[0], a)
    } else {
        (fan.triangles[1], c)
    };
    let p = 0.1 * pb + 0.45 * tri.point(far) + 0.45 * tri.point(i);
    let spacing = tri.spacing(i);
    if !p.is_finite() || !tri.prepare_cavity(p, t) || tri.cavity_splits_constrained() {
        return Grown::NotTried;
    }
    let limit = MIN_DISTANCE_FACTOR * spacing;
    if tri.cavity_vertices().any(|u| {
        p.distance_squared(tri.point(u)) < (limit.min(MIN_DISTANCE_FACTOR * tri.spacing(u))).powi(2)
    }) {
        return Grown::NotTried;
    }
    // The nodes that may move: i, the free nodes of its ring and of the
    // cavity; the region: the cavity and their stars, before and after.
    work.cavity.clear();
    work.cavity
        .extend(tri.cavity_triangles().iter().map(|&t| NewTriangle {
            v: tri.triangle(t).v,
            domain: tri.domain(t),
        }));
    work.nodes.clear();
    work.nodes.push(i);
    if !tri.ring_into(i, &mut work.ring) {
        return Grown::NotTried;
    }
    for u in work.ring.iter().copied().chain(tri.cavity_vertices()) {
        if !tri.kind(u).is_fixed() && !work.nodes.contains(&u) {
            work.nodes.push(u);
        }
    }
    work.old.clear();
    work.region.clear();
    work.region.extend_from_slice(tri.cavity_triangles());
    for &v in &work.nodes {
        tri.fan_into(v, fan);
        work.region.extend_from_slice(&fan.triangles);
        work.old.push(tri.point(v));
    }
    work.region.sort_unstable();
    work.region.dedup();
    let (worst0, sum0) = region_shapes(tri, &work.region);
    let before = work.region.len();
    let n = tri.push_vertex(p, spacing, VertexKind::Interior);
    tri.commit_cavity(n);
    let mut moved = false;
    for _ in 0..GROW_SWEEPS {
        let mut any = false;
        for &v in std::iter::once(&n).chain(work.nodes.iter()) {
            if let Some(q) = best_position(Positions::of(tri), v, floor_sine, s) {
                tri.set_position(v, q);
                any = true;
            }
        }
        moved |= any;
        if !any {
            break;
        }
    }
    work.region.clear();
    for &v in std::iter::once(&n).chain(work.nodes.iter()) {
        tri.fan_into(v, fan);
        work.region.extend_from_slice(&fan.triangles);
    }
    work.region.sort_unstable();
    work.region.dedup();
    let (worst1, sum1) = region_shapes(tri, &work.region);
    let added = work.region.len() as f64 - before as f64;
    if moved && sum1 > sum0 + added + OPTIMIZE_RATIO_GAIN && worst1 >= worst0.min(floor_sine) {
        work.nodes.insert(0, n);
        return Grown::Kept;
    }
    for (&v, &q) in work.nodes.iter().zip(&work.old) {
        tri.set_position(v, q);
    }
    tri.fan_into(n, fan);
    tri.replace_region(&fan.triangles, &work.cavity, &[]);
    let popped = tri.pop_vertex(n);
    debug_assert!(popped, "the inserted node is the last and unused");
    Grown::Undone
}

/// What [`grow_row`] did.
enum Grown {
    /// The node inserted and the moves kept.
    Kept,
    /// Inserted and moved, then undone.
    Undone,
    /// Nothing changed (no room for the node, or not such a fan).
    NotTried,
}

/// The smallest sine of an angle and the summed 2r/R of triangles `region`.
fn region_shapes(tri: &Triangulation, region: &[u32]) -> (f64, f64) {
    region
        .iter()
        .fold((f64::INFINITY, 0.0), |(worst, sum), &t| {
            let [a, c, d] = tri.corners(t);
            let (sine, r) = sine_min_angle_and_radius_ratio(a, c, d);
            (worst.min(sine), sum + r)
        })
}

/// Scratch of [`grow_row`]: the nodes that may move, their old positions,
/// the region measured, the cavity's triangles (to restore) and a ring.
#[derive(Default)]
struct GrowScratch {
    nodes: Vec<u32>,
    ring: Vec<u32>,
    old: Vec<DVec2>,
    region: Vec<u32>,
    cavity: Vec<NewTriangle>,
}

/// Scratch of [`mend_fan`]: the nodes that may move, their old positions
/// and the triangles whose shapes the change is measured on.
#[derive(Default)]
struct MendScratch {
    nodes: Vec<u32>,
    old: Vec<DVec2>,
    region: Vec<u32>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::triangulation::VertexKind;

    /// A strip [0, 6] x [0, h] of domain 1, its ring constrained, boundary
    /// nodes 1 apart along the bottom and the top and at the sides' thirds,
    /// and interior nodes at `rows` ((y, xs): the nodes (x, y)).
    fn strip(h: f64, rows: &[(f64, Vec<f64>)]) -> Triangulation {
        let mut tri = Triangulation::with_bounds(DVec2::new(-1.0, -1.0), DVec2::new(7.0, h + 1.0));
        let mut ring = Vec::new();
        for x in 0..=6 {
            ring.push(DVec2::new(x as f64, 0.0));
        }
        ring.push(DVec2::new(6.0, h / 3.0));
        ring.push(DVec2::new(6.0, 2.0 * h / 3.0));
        for x in (0..=6).rev() {
            ring.push(DVec2::new(x as f64, h));
        }
        ring.push(DVec2::new(0.0, 2.0 * h / 3.0));
        ring.push(DVec2::new(0.0, h / 3.0));
        let ids: Vec<u32> = ring
            .iter()
            .map(|&p| tri.push_vertex(p, 1.0, VertexKind::Boundary))
            .collect();
        for &v in &ids {
            tri.insert_vertex(v).unwrap();
        }
        for (y, xs) in rows {
            for &x in xs {
                let v = tri.push_vertex(DVec2::new(x, *y), 1.0, VertexKind::Interior);
                tri.insert_vertex(v).unwrap();
            }
        }
        for k in 0..ids.len() {
            let (t, i) = tri.find_edge(ids[k], ids[(k + 1) % ids.len()]).unwrap();
            tri.set_edge_flags(t, i, CONSTRAINED);
            if let Some((u, j)) = tri.find_edge(ids[(k + 1) % ids.len()], ids[k]) {
                tri.set_edge_flags(u, j, CONSTRAINED);
            }
        }
        let inside: Vec<u32> = tri
            .live_triangles()
            .filter(|&t| {
                let [a, b, c] = tri.corners(t);
                let m = (a + b + c) / 3.0;
                m.x > 0.0 && m.x < 6.0 && m.y > 0.0 && m.y < h
            })
            .collect();
        for t in inside {
            tri.set_domain(t, 1);
        }
        let outside: Vec<u32> = tri
            .live_triangles()
            .filter(|&t| tri.domain(t) == 0)
            .collect();
        tri.delete_triangles(&outside);
        tri.compact();
        tri
    }

    /// A triangle's corners from the lowest, its domain and its side flags.
    type Record = ([u32; 3], i32, [u8; 3]);

    /// The domain's triangles, each as its corners from the lowest, with
    /// its domain and side flags in that order; sorted (the table's state
    /// whatever the slots).
    fn snapshot(tri: &Triangulation) -> (Vec<DVec2>, Vec<Record>) {
        let points = (0..tri.vertex_count() as u32)
            .map(|v| tri.point(v))
            .collect();
        let mut triangles: Vec<Record> = tri
            .live_triangles()
            .map(|t| {
                let v = tri.triangle(t).v;
                let k = (0..3).min_by_key(|&k| v[k]).unwrap();
                let at = |j: usize| (k + j) % 3;
                (
                    [v[at(0)], v[at(1)], v[at(2)]],
                    tri.domain(t),
                    [0, 1, 2].map(|j| tri.edge_flags(t, at(j))),
                )
            })
            .collect();
        triangles.sort_unstable_by_key(|x| (x.0, x.1));
        (points, triangles)
    }

    /// (smallest sine of an angle, summed 2r/R, count) of the domain's triangles.
    fn shapes(tri: &Triangulation) -> (f64, f64, usize) {
        let live: Vec<u32> = tri.live_triangles().collect();
        for &t in &live {
            let [a, b, c] = tri.corners(t);
            assert_eq!(orient2d(a, b, c), Orientation::CounterClockwise);
        }
        let (worst, sum) = region_shapes(tri, &live);
        (worst, sum, live.len())
    }

    fn two_triangle_fan(tri: &Triangulation, b: u32) -> usize {
        let mut fan = Fan::default();
        tri.fan_into(b, &mut fan);
        assert!(!fan.closed);
        fan.triangles.len()
    }

    /// The node at (3, 0) of the strip: its interior row, at 0.866, has a
    /// gap of 1.5 above it.
    const B: u32 = RECTANGLE_VERTICES + 3;
    const GAP: [f64; 5] = [0.5, 1.5, 3.0, 4.5, 5.5];

    #[test]
    fn a_row_with_a_node_too_few_gets_one_and_the_mean_radius_ratio_rises() {
        // Three rows of triangles: the row with the gap, then full ones.
        let rows = [
            (0.866, GAP.to_vec()),
            (1.732, vec![1.0, 2.0, 3.0, 4.0, 5.0]),
            (2.598, vec![0.5, 1.5, 2.5, 3.5, 4.5, 5.5]),
        ];
        let mut tri = strip(3.464, &rows);
        assert_eq!(two_triangle_fan(&tri, B), 2);
        let (worst0, sum0, n0) = shapes(&tri);
        let vertices = tri.vertex_count();
        let (counts, touched) = grow_short_rows(&mut tri, 30.0, usize::MAX).unwrap();
        tri.verify_mesh().unwrap();
        assert_eq!(counts.inserted, 1, "{counts:?}");
        assert_eq!(tri.vertex_count(), vertices + 1);
        assert_eq!(tri.kind(vertices as u32), VertexKind::Interior);
        assert!(touched.contains(&(vertices as u32)));
        assert_eq!(two_triangle_fan(&tri, B), 3);
        let (worst1, sum1, n1) = shapes(&tri);
        assert_eq!(n1, n0 + 2);
        assert!(
            sum1 / n1 as f64 > sum0 / n0 as f64,
            "{sum0}/{n0} -> {sum1}/{n1}"
        );
        assert!(worst1 >= worst0.min(0.5), "{worst0} -> {worst1}");
    }

    #[test]
    fn an_insertion_that_does_not_gain_is_undone_exactly() {
        // One row of triangles each side of the row with the gap: a node
        // added there gains 1.64 of summed 2r/R for two more triangles.
        let mut tri = strip(1.732, &[(0.866, GAP.to_vec())]);
        assert_eq!(two_triangle_fan(&tri, B), 2);
        let before = snapshot(&tri);
        let (counts, touched) = grow_short_rows(&mut tri, 30.0, usize::MAX).unwrap();
        tri.verify_mesh().unwrap();
        assert_eq!(counts.inserted, 0, "{counts:?}");
        assert!(counts.refused >= 1, "{counts:?}");
        assert!(touched.is_empty());
        assert_eq!(snapshot(&tri), before);
    }

    #[test]
    fn no_node_is_added_past_the_budget() {
        let rows = [
            (0.866, GAP.to_vec()),
            (1.732, vec![1.0, 2.0, 3.0, 4.0, 5.0]),
            (2.598, vec![0.5, 1.5, 2.5, 3.5, 4.5, 5.5]),
        ];
        let mut tri = strip(3.464, &rows);
        let before = snapshot(&tri);
        let room = tri.vertex_count();
        let (counts, _) = grow_short_rows(&mut tri, 30.0, room).unwrap();
        assert_eq!(counts.inserted, 0);
        assert_eq!(snapshot(&tri), before);
    }

    #[test]
    fn a_block_s_stored_rings_are_the_rings_walked() {
        // A strip with fixed boundary nodes and interior nodes in rows:
        // every node's stored ring, first found and then read back, in any
        // order, is star_ring's, closed or not.
        let xs: Vec<f64> = (1..12)
            .map(|k| 0.5 * k as f64 + 0.1 * (k % 3) as f64)
            .collect();
        let tri = strip(3.0, &[(1.0, xs.clone()), (2.0, xs)]);
        let n = tri.vertex_count() as u32;
        let len = (n - RECTANGLE_VERTICES) as usize;
        let mut rings = BlockRings::default();
        let (mut stored, mut walked) = (Vec::new(), Vec::new());
        let mut closed = 0;
        for pass in 0..2 {
            for v in (RECTANGLE_VERTICES..n).rev().chain(RECTANGLE_VERTICES..n) {
                let k = (v - RECTANGLE_VERTICES) as usize;
                let found = rings.ring_into(&tri, v, k, len, &mut stored);
                assert_eq!(
                    found,
                    star_ring(&tri, v, &mut walked),
                    "node {v}, pass {pass}"
                );
                if found {
                    assert_eq!(stored, walked, "node {v}, pass {pass}");
                    closed += 1;
                }
            }
        }
        // 22 interior nodes with closed stars, met four times each; the
        // fixed boundary nodes have none.
        assert_eq!(closed, 4 * 22);
        assert_eq!(
            rings.nodes.len(),
            rings.at.iter().map(|a| a.1 as usize).sum::<usize>()
        );
    }

    #[test]
    fn blocks_swept_on_threads_give_their_results_in_order() {
        // Each item a block's part of an array: the work writes it and
        // reports what it saw; one thread or four, the same results.
        for threads in [1, 2, 4] {
            let mut values: Vec<u32> = (0..10_000).collect();
            let mut scratch = vec![0usize; threads];
            let items: Vec<(usize, &mut [u32])> = values.chunks_mut(1000).enumerate().collect();
            let tri = Triangulation::with_bounds(DVec2::ZERO, DVec2::ONE);
            let found = for_blocks(
                &tri,
                1000,
                &mut scratch,
                items,
                true,
                |_, start, calls, (k, part)| {
                    *calls += 1;
                    for x in part.iter_mut() {
                        *x *= 2;
                    }
                    (start, k, part[0])
                },
            )
            .unwrap();
            let expected: Vec<(u32, usize, u32)> = (0..10)
                .map(|k| (RECTANGLE_VERTICES + 1000 * k as u32, k, 2000 * k as u32))
                .collect();
            assert_eq!(found, expected, "{threads} threads");
            assert_eq!(scratch.iter().sum::<usize>(), 10, "{threads} threads");
            assert!(values.iter().enumerate().all(|(i, &x)| x == 2 * i as u32));
        }
    }
}
