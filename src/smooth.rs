//! Laplacian smoothing (III.F.4, eq. (14)) that never inverts a triangle,
//! followed by Delaunay flips.
//!
//! Each free node moves to P0 + beta (C - P0), C the mean of the centroids
//! of its triangles. Boundary, input, embedded and pseudo-points never move. A move that
//! would make any of the node's triangles clockwise or flat (exact orient2d),
//! or bring it closer than [`MIN_DISTANCE_FACTOR`] x the smaller spacing to a
//! neighbour, is not made. After the sweeps, unconstrained edges that are
//! not locally Delaunay are flipped.

use crate::error::MeshError;
use crate::predicates::{orient2d, Orientation};
use crate::shape::sine_min_angle_and_radius_ratio;
use crate::triangulation::{Fan, Triangulation, RECTANGLE_VERTICES};
use glam::DVec2;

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

/// The smallest angle (degrees) and the sum of the radius ratios of the
/// triangles (v, ring[k], ring[k+1]) with `v` at `p`, or `None` when one of
/// them is not strictly counter-clockwise (exact orient2d).
fn star_shape(tri: &Triangulation, p: DVec2, ring: &[u32]) -> Option<(f64, f64)> {
    let mut worst_sine = f64::INFINITY;
    let mut ratio_sum = 0.0;
    for k in 0..ring.len() {
        let a = tri.point(ring[k]);
        let b = tri.point(ring[(k + 1) % ring.len()]);
        if orient2d(p, a, b) != Orientation::CounterClockwise {
            return None;
        }
        let (sine, ratio) = sine_min_angle_and_radius_ratio(p, a, b);
        worst_sine = worst_sine.min(sine);
        ratio_sum += ratio;
    }
    // The smallest angle is at most 60 degrees, where the sine is monotone.
    Some((worst_sine.asin().to_degrees(), ratio_sum))
}

/// Worst-element smoothing for the quality method: `iterations` Gauss-Seidel
/// sweeps over the free nodes in index order (deterministic). Each node is
/// tried at the mean of its neighbours (the Laplacian position), then half
/// way there; a trial is kept only when every triangle of the node's star
/// stays strictly counter-clockwise (exact orient2d) and the star's smallest
/// angle does not shrink, growing either it or the star's mean radius ratio,
/// and no neighbour comes closer than [`MIN_DISTANCE_FACTOR`] x the smaller
/// spacing. So no move inverts or flattens a triangle, and no move makes the
/// worst triangle of a star worse. The first sweep tries the nodes of the
/// triangles below [`GOOD_STAR_DEG`] (or, with `only`, those nodes and
/// their neighbours), each later one the nodes next to a node that moved.
/// Delaunay flips follow, around the nodes that moved.
pub fn smooth_worst(
    tri: &mut Triangulation,
    iterations: u32,
    only: Option<&[u32]>,
) -> Result<SmoothCounts, MeshError> {
    let mut counts = SmoothCounts::default();
    if iterations == 0 {
        return Ok(counts);
    }
    let n = tri.vertex_count() as u32;
    let mut ring: Vec<u32> = Vec::with_capacity(16);
    let mut fan = Fan::default();
    // The nodes to try in this sweep: at first every node of a triangle
    // below GOOD_STAR_DEG (one pass over the triangles: a star with none is
    // left alone anyway), or those of `only` and their neighbours; then
    // those next to a node that moved (a star nothing moved in stays as it
    // was judged).
    let mut due = vec![false; n as usize];
    if only.is_none() {
        let good_sine = GOOD_STAR_DEG.to_radians().sin();
        for t in tri.live_triangles() {
            let [a, b, c] = tri.corners(t);
            if sine_min_angle_and_radius_ratio(a, b, c).0 < good_sine {
                for v in tri.triangle(t).v {
                    due[v as usize] = true;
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
    for _ in 0..iterations {
        let mut moved_this_sweep = 0usize;
        for v in RECTANGLE_VERTICES..n {
            if tri.kind(v).is_fixed() || !due[v as usize] {
                continue;
            }
            tri.fan_into(v, &mut fan);
            if !fan.closed || fan.triangles.len() < 3 {
                continue;
            }
            ring.clear();
            for &t in &fan.triangles {
                let tr = tri.triangle(t);
                let Some(k) = tr.index_of(v) else { break };
                ring.push(tr.v[(k + 1) % 3]);
            }
            if ring.len() != fan.triangles.len() {
                continue;
            }
            let p0 = tri.point(v);
            let Some((worst0, sum0)) = star_shape(tri, p0, &ring) else {
                continue;
            };
            if worst0 >= GOOD_STAR_DEG {
                continue;
            }
            let mean = ring.iter().map(|&u| tri.point(u)).sum::<DVec2>() / ring.len() as f64;
            let mut best = None;
            for step in [1.0, 0.5] {
                let p = p0 + step * (mean - p0);
                if p == p0 || !p.is_finite() {
                    continue;
                }
                let short = ring.iter().any(|&u| {
                    let limit = MIN_DISTANCE_FACTOR * tri.spacing(v).min(tri.spacing(u));
                    p.distance_squared(tri.point(u)) < limit * limit
                });
                if short {
                    continue;
                }
                if let Some((worst, sum)) = star_shape(tri, p, &ring) {
                    if worst > worst0 + MIN_GAIN_DEG
                        || (worst >= worst0 && sum > sum0 + MIN_RATIO_GAIN)
                    {
                        best = Some(p);
                        break;
                    }
                }
            }
            match best {
                Some(p) => {
                    tri.set_position(v, p);
                    moved_this_sweep += 1;
                    was_moved[v as usize] = true;
                    due_next[v as usize] = true;
                    for &u in &ring {
                        due_next[u as usize] = true;
                        if u > v {
                            due[u as usize] = true; // still ahead in this sweep
                        }
                    }
                }
                None => counts.refused += 1,
            }
        }
        counts.moves += moved_this_sweep;
        if moved_this_sweep == 0 {
            break;
        }
        std::mem::swap(&mut due, &mut due_next);
        due_next.iter_mut().for_each(|d| *d = false);
    }
    drop((due, due_next));
    let moved: Vec<u32> = (0..n).filter(|&v| was_moved[v as usize]).collect();
    drop(was_moved);
    counts.flips += tri.legalize_around(&moved, "smoothing")?;
    Ok(counts)
}
