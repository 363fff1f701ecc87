//! Laplacian smoothing (III.F.4, eq. 14) that never inverts a triangle,
//! followed by Delaunay flips.
//!
//! Each free node moves to P0 + beta (mean of the centroids of its triangles
//! - P0). Boundary, input, embedded and pseudo-points never move. A move that
//! would make any of the node's triangles clockwise or flat (exact orient2d),
//! or bring it closer than [`MIN_DISTANCE_FACTOR`] x the smaller spacing to a
//! neighbour, is not made. After each sweep, unconstrained edges that are
//! not locally Delaunay are flipped.

use crate::boundary::VertexKind;
use crate::mesher::MeshError;
use crate::predicates::{orient2d, Orientation};
use crate::triangulation::{ccw, cw, Fan, Triangulation, RECTANGLE_VERTICES};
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

/// Runs `iterations` Gauss-Seidel sweeps of eq. (14) with factor `relaxation`.
pub fn smooth(
    tri: &mut Triangulation,
    kind: &[VertexKind],
    iterations: u32,
    relaxation: f64,
) -> Result<SmoothCounts, MeshError> {
    let mut counts = SmoothCounts::default();
    let mut fan = Fan::default();
    for _ in 0..iterations {
        for v in RECTANGLE_VERTICES..tri.vertex_count() as u32 {
            if kind[v as usize].is_fixed() {
                continue;
            }
            tri.fan_into(v, &mut fan);
            if !fan.closed || fan.triangles.len() < 3 {
                continue;
            }
            let p0 = tri.point(v);
            let mut mean = DVec2::ZERO;
            for &t in &fan.triangles {
                let [a, b, c] = tri.corners(t);
                mean += (a + b + c) / 3.0;
            }
            mean /= fan.triangles.len() as f64;
            let target = p0 + relaxation * (mean - p0); // eq. (14)
            if target == p0 {
                continue;
            }
            let sv = tri.spacing[v as usize];
            let ok = fan.triangles.iter().all(|&t| {
                let tr = tri.triangles[t as usize];
                let Some(k) = tr.index_of(v) else {
                    return false;
                };
                let (x, y) = (tr.v[ccw(k)], tr.v[cw(k)]);
                let (px, py) = (tri.point(x), tri.point(y));
                orient2d(target, px, py) == Orientation::CounterClockwise
                    && target.distance(px) >= MIN_DISTANCE_FACTOR * sv.min(tri.spacing[x as usize])
            });
            if ok {
                tri.points[v as usize] = target;
                counts.moves += 1;
            } else {
                counts.refused += 1;
            }
        }
        counts.flips += tri
            .legalize_all(64)
            .map_err(|flips| MeshError::LimitReached {
                stage: "smoothing",
                detail: format!("Delaunay flips did not settle after {flips} flips"),
            })?;
    }
    Ok(counts)
}
