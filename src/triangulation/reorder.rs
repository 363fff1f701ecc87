//! Spatial renumbering along a Hilbert curve: nodes and triangles that are
//! close in the plane get close numbers. Smoothing and flips then walk memory
//! in order, and finite-element codes get a small matrix bandwidth.

use super::{Triangulation, NO_NEIGHBOR, RECTANGLE_VERTICES};
use glam::DVec2;

/// Position of cell (x, y) along the Hilbert curve filling a 2^16 x 2^16 grid.
fn hilbert_index(mut x: u32, mut y: u32) -> u64 {
    const N: u32 = 1 << 16;
    let mut d = 0u64;
    let mut s = N / 2;
    while s > 0 {
        let rx = (x & s) != 0;
        let ry = (y & s) != 0;
        d += (s as u64) * (s as u64) * ((3 * rx as u64) ^ ry as u64);
        if !ry {
            if rx {
                x = N - 1 - x;
                y = N - 1 - y;
            }
            std::mem::swap(&mut x, &mut y);
        }
        s /= 2;
    }
    d
}

/// Maps points of the box [lo, hi] to Hilbert indices.
pub(super) struct HilbertGrid {
    lo: DVec2,
    scale: DVec2,
}

impl HilbertGrid {
    pub(super) fn new(lo: DVec2, hi: DVec2) -> Self {
        let size = (hi - lo).max(DVec2::splat(f64::MIN_POSITIVE));
        Self {
            lo,
            scale: DVec2::splat(65535.0) / size,
        }
    }

    pub(super) fn index(&self, p: DVec2) -> u64 {
        let q = ((p - self.lo) * self.scale).clamp(DVec2::ZERO, DVec2::splat(65535.0));
        hilbert_index(q.x as u32, q.y as u32)
    }
}

/// `data` reordered so that `new[k] = data[old_of_new[k]]`.
fn gather<T: Copy>(data: &[T], old_of_new: &[u32]) -> Vec<T> {
    old_of_new.iter().map(|&old| data[old as usize]).collect()
}

/// Reorders the three per-triangle arrays so that triangle `new` is the
/// old `old_of_new[new]`, following the permutation's cycles in one pass.
fn permute_triangles_in_place(
    tri: &mut Triangulation,
    old_of_new: &[u32],
    visited: &mut Vec<bool>,
) {
    visited.clear();
    visited.resize(tri.triangles.len(), false);
    for start in 0..tri.triangles.len() {
        if visited[start] {
            continue;
        }
        let first = (tri.triangles[start], tri.flags[start], tri.domain[start]);
        let mut at = start;
        loop {
            visited[at] = true;
            let from = old_of_new[at] as usize;
            if from == start {
                (tri.triangles[at], tri.flags[at], tri.domain[at]) = first;
                break;
            }
            tri.triangles[at] = tri.triangles[from];
            tri.flags[at] = tri.flags[from];
            tri.domain[at] = tri.domain[from];
            at = from;
        }
    }
}

impl Triangulation {
    /// Renumbers vertices (except the rectangle corners, which keep 0..4) and
    /// triangles along a Hilbert curve. Returns `new_of_old` for vertices so
    /// that callers can renumber what refers to them. Dead slots are removed.
    pub fn reorder_spatially(&mut self) -> Vec<u32> {
        self.compact();
        let mut lo = DVec2::splat(f64::INFINITY);
        let mut hi = DVec2::splat(f64::NEG_INFINITY);
        for &p in &self.points[RECTANGLE_VERTICES as usize..] {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        if lo.x.partial_cmp(&hi.x) != Some(std::cmp::Ordering::Less) && lo.x != hi.x {
            return (0..self.points.len() as u32).collect();
        }
        let grid = HilbertGrid::new(lo, hi);
        // Vertices.
        let n = self.points.len();
        let mut order: Vec<u64> = (RECTANGLE_VERTICES..n as u32)
            .map(|v| grid.index(self.points[v as usize]) << 32 | v as u64)
            .collect();
        order.sort_unstable();
        let old_of_new: Vec<u32> = (0..RECTANGLE_VERTICES)
            .chain(order.iter().map(|&k| k as u32))
            .collect();
        drop(order);
        let mut new_of_old: Vec<u32> = vec![0; n];
        for (new, &old) in old_of_new.iter().enumerate() {
            new_of_old[old as usize] = new as u32;
        }
        // Gathered array by array (one spare array at a time): reads in the
        // permutation's order, writes in sequence. Following the
        // permutation's cycles in place instead touches a new cache line at
        // every step when the order is nearly a shift, as it is here.
        self.points = gather(&self.points, &old_of_new);
        self.spacing = gather(&self.spacing, &old_of_new);
        self.kind = gather(&self.kind, &old_of_new);
        drop(old_of_new);
        for tri in self.triangles.iter_mut() {
            for v in tri.v.iter_mut() {
                *v = new_of_old[*v as usize];
            }
        }
        // Triangles, by the Hilbert index of their centroid: (index << 32 |
        // triangle) sorts in 8 bytes a triangle, ties to the lower id.
        let mut torder: Vec<u64> = (0..self.triangles.len() as u32)
            .map(|t| {
                let [a, b, c] = self.corners(t);
                grid.index((a + b + c) / 3.0) << 32 | t as u64
            })
            .collect();
        torder.sort_unstable();
        let old_of_new_t: Vec<u32> = torder.iter().map(|&k| k as u32).collect();
        drop(torder);
        let mut new_t = vec![0u32; self.triangles.len()];
        for (new, &old) in old_of_new_t.iter().enumerate() {
            new_t[old as usize] = new as u32;
        }
        // The triangles, the table's largest array, are permuted in place
        // (no second copy at the table's peak of memory).
        permute_triangles_in_place(self, &old_of_new_t, &mut Vec::new());
        drop(old_of_new_t);
        for tri in self.triangles.iter_mut() {
            for nb in tri.n.iter_mut() {
                if *nb != NO_NEIGHBOR {
                    *nb = new_t[*nb as usize];
                }
            }
        }
        drop(new_t);
        self.repair_vertex_triangles();
        self.last = if self.triangles.is_empty() {
            NO_NEIGHBOR
        } else {
            0
        };
        new_of_old
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gather_follows_the_permutation() {
        let data: Vec<u32> = (0..50).map(|k| k * 7 + 3).collect();
        let mut old_of_new: Vec<u32> = (0..50).collect();
        old_of_new.sort_by_key(|&k| ((k * 17) % 50, k));
        let moved = gather(&data, &old_of_new);
        for (new, &old) in old_of_new.iter().enumerate() {
            assert_eq!(moved[new], data[old as usize]);
        }
    }

    #[test]
    fn hilbert_visits_neighbouring_cells_in_turn() {
        // Consecutive indices are adjacent cells on a small grid corner.
        let mut cells: Vec<(u64, (u32, u32))> = Vec::new();
        for x in 0..4 {
            for y in 0..4 {
                cells.push((hilbert_index(x, y), (x, y)));
            }
        }
        cells.sort_unstable();
        for w in cells.windows(2) {
            let (a, b) = (w[0].1, w[1].1);
            let dist = a.0.abs_diff(b.0) + a.1.abs_diff(b.1);
            assert_eq!(w[1].0, w[0].0 + 1);
            assert_eq!(dist, 1, "{a:?} -> {b:?}");
        }
    }
}
