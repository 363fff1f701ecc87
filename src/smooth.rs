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
use crate::triangulation::{Triangulation, RECTANGLE_VERTICES};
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
