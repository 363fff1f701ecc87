//! Spatial renumbering along a Hilbert curve: nodes and triangles that are
//! close in the plane get close numbers. Smoothing and flips then walk memory
//! in order, and finite-element codes get a small matrix bandwidth.

use super::{Triangulation, VertexKind, NO_NEIGHBOR, RECTANGLE_VERTICES};
use glam::DVec2;

/// Position of cell (x, y) along the Hilbert curve filling a 2^16 x 2^16
/// grid (x, y below 2^16), four levels of the curve a step through
/// [`HILBERT_STEPS`]: the same index as [`hilbert_index_by_bits`], in a
/// quarter of the steps.
fn hilbert_index(x: u32, y: u32) -> u64 {
    let mut d = 0u64;
    let mut state = 0usize;
    for level in (0..4).rev() {
        let (xn, yn) = ((x >> (4 * level)) & 15, (y >> (4 * level)) & 15);
        let step = HILBERT_STEPS[state][(xn << 4 | yn) as usize];
        d = d << 8 | (step & 0xFF) as u64;
        state = (step >> 8) as usize;
    }
    d
}

/// The Hilbert index one level (one bit of x and y) at a time: the
/// definition [`HILBERT_STEPS`] is made from.
#[cfg(test)]
fn hilbert_index_by_bits(mut x: u32, mut y: u32) -> u64 {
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

/// Four levels of the Hilbert curve at once. The curve's recursion turns
/// the remaining bits of (x, y) by one of four maps, a state: bit 0 swaps
/// x and y, bit 1 complements both. Entry `[state][x << 4 | y]` for four
/// bits of x and of y holds the four 2-bit digits of the index (low byte)
/// and the state after them (next byte), exactly as the level-by-level
/// loop computes them.
const HILBERT_STEPS: [[u16; 256]; 4] = hilbert_steps();

const fn hilbert_steps() -> [[u16; 256]; 4] {
    let mut table = [[0u16; 256]; 4];
    let mut start = 0;
    while start < 4 {
        let mut xy = 0;
        while xy < 256 {
            let (ox, oy) = (xy >> 4, xy & 15);
            let mut state = start;
            let mut digits = 0u16;
            let mut bit = 4;
            while bit > 0 {
                bit -= 1;
                let (bx, by) = ((ox >> bit) & 1, (oy >> bit) & 1);
                let (mut rx, mut ry) = if state & 1 != 0 { (by, bx) } else { (bx, by) };
                if state & 2 != 0 {
                    rx ^= 1;
                    ry ^= 1;
                }
                digits = digits << 2 | ((3 * rx) ^ ry) as u16;
                if ry == 0 {
                    if rx == 1 {
                        state ^= 2;
                    }
                    state ^= 1;
                }
            }
            table[start][xy] = digits | (state as u16) << 8;
            xy += 1;
        }
        start += 1;
    }
    table
}

/// Maps points of the box [lo, hi] to Hilbert indices.
pub(crate) struct HilbertGrid {
    lo: DVec2,
    scale: DVec2,
}

impl HilbertGrid {
    pub(crate) fn new(lo: DVec2, hi: DVec2) -> Self {
        let size = (hi - lo).max(DVec2::splat(f64::MIN_POSITIVE));
        Self {
            lo,
            scale: DVec2::splat(65535.0) / size,
        }
    }

    pub(crate) fn index(&self, p: DVec2) -> u64 {
        let q = ((p - self.lo) * self.scale).clamp(DVec2::ZERO, DVec2::splat(65535.0));
        hilbert_index(q.x as u32, q.y as u32)
    }
}

/// The low half of a packed permutation entry.
const LOW: u64 = 0xFFFF_FFFF;

/// Turns `entries`, sorted keys `(key << 32 | old)` (so that the record
/// at `new` is the old `old`), into the permutation both ways in the same
/// 8 bytes a record: entry `k` becomes `new_of_old[k] << 32 |
/// old_of_new[k]`. Only low halves are read and only high halves written.
fn pack_permutation(entries: &mut [u64]) {
    for new in 0..entries.len() {
        let old = (entries[new] & LOW) as usize;
        entries[old] = (entries[old] & LOW) | (new as u64) << 32;
    }
}

/// Arrays reordered together, one record (an entry of each) at a time.
trait Records {
    type Record: Copy;
    fn get(&self, i: usize) -> Self::Record;
    fn set(&mut self, i: usize, r: Self::Record);
}

/// The per-vertex arrays that move with a vertex.
struct VertexArrays<'a>(&'a mut [DVec2], &'a mut [f64], &'a mut [VertexKind]);

impl Records for VertexArrays<'_> {
    type Record = (DVec2, f64, VertexKind);
    fn get(&self, i: usize) -> Self::Record {
        (self.0[i], self.1[i], self.2[i])
    }
    fn set(&mut self, i: usize, r: Self::Record) {
        (self.0[i], self.1[i], self.2[i]) = r;
    }
}

/// The per-triangle arrays that move with a triangle.
struct TriangleArrays<'a>(&'a mut [super::Triangle], &'a mut [[u8; 3]], &'a mut [i32]);

impl Records for TriangleArrays<'_> {
    type Record = (super::Triangle, [u8; 3], i32);
    fn get(&self, i: usize) -> Self::Record {
        (self.0[i], self.1[i], self.2[i])
    }
    fn set(&mut self, i: usize, r: Self::Record) {
        (self.0[i], self.1[i], self.2[i]) = r;
    }
}

/// Marks the low half of a permutation entry that names a stashed record.
const STASHED: u64 = 1 << 31;

/// Reorders `arrays` in place so that record `new` is the old
/// `old_of_new[new]`, with `perm` as [`pack_permutation`] leaves it; the
/// low halves of `perm` are used up, the high halves (`new_of_old`) stay.
///
/// The slots are filled in one sweep, in the direction most records move
/// (towards lower numbers when most do): a slot's own record is stashed
/// before it is overwritten only when its destination comes later in the
/// sweep, and `perm` then names the stash entry; every other source is
/// still in place when it is read. After a batch insertion most records sit
/// a roughly constant distance from their place, so the sweep reads and
/// writes memory in sequence and the stash holds the few that move against
/// it (about 8 % of the disk's triangles). Following the permutation's
/// cycles instead costs one dependent cache miss a record.
fn permute_in_place<A: Records>(arrays: &mut A, perm: &mut [u64]) {
    let n = perm.len();
    if n as u64 >= STASHED {
        permute_by_cycles(arrays, perm);
        return;
    }
    let towards_higher = perm
        .iter()
        .enumerate()
        .filter(|&(old, &e)| (e >> 32) as usize > old)
        .count();
    let forward = towards_higher <= n / 2;
    let against = if forward {
        towards_higher
    } else {
        n - towards_higher
    };
    let mut stash: Vec<A::Record> = Vec::with_capacity(against);
    for step in 0..n {
        let k = if forward { step } else { n - 1 - step };
        let src = perm[k] & LOW;
        let incoming = if src & STASHED != 0 {
            stash[(src & !STASHED) as usize]
        } else {
            arrays.get(src as usize)
        };
        let dest = (perm[k] >> 32) as usize;
        if (forward && dest > k) || (!forward && dest < k) {
            perm[dest] = (perm[dest] & !LOW) | STASHED | stash.len() as u64;
            stash.push(arrays.get(k));
        }
        arrays.set(k, incoming);
    }
}

/// [`permute_in_place`] by following the permutation's cycles: a bit a
/// record of extra memory; for tables too large for the stash's marks.
fn permute_by_cycles<A: Records>(arrays: &mut A, perm: &[u64]) {
    let mut visited = vec![false; perm.len()];
    for start in 0..perm.len() {
        if visited[start] {
            continue;
        }
        let first = arrays.get(start);
        let mut at = start;
        loop {
            visited[at] = true;
            let from = (perm[at] & LOW) as usize;
            if from == start {
                arrays.set(at, first);
                break;
            }
            let moved = arrays.get(from);
            arrays.set(at, moved);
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
        // Vertices (the rectangle's corners keep 0..4), by Hilbert index,
        // ties to the lower id.
        let n = self.points.len();
        let corners = RECTANGLE_VERTICES as usize;
        let mut perm: Vec<u64> = (0..n)
            .map(|v| {
                let key = if v < corners {
                    0
                } else {
                    grid.index(self.points[v])
                };
                key << 32 | v as u64
            })
            .collect();
        perm[corners..].sort_unstable();
        pack_permutation(&mut perm);
        permute_in_place(
            &mut VertexArrays(&mut self.points, &mut self.spacing, &mut self.kind),
            &mut perm,
        );
        let new_of_old: Vec<u32> = perm.iter().map(|&e| (e >> 32) as u32).collect();
        drop(perm);
        for tri in self.triangles.iter_mut() {
            for v in tri.v.iter_mut() {
                *v = new_of_old[*v as usize];
            }
        }
        // Triangles, by the Hilbert index of their centroid, ties to the
        // lower id.
        let mut perm: Vec<u64> = (0..self.triangles.len() as u32)
            .map(|t| {
                let [a, b, c] = self.corners(t);
                grid.index((a + b + c) / 3.0) << 32 | t as u64
            })
            .collect();
        perm.sort_unstable();
        pack_permutation(&mut perm);
        permute_in_place(
            &mut TriangleArrays(&mut self.triangles, &mut self.flags, &mut self.domain),
            &mut perm,
        );
        for tri in self.triangles.iter_mut() {
            for nb in tri.n.iter_mut() {
                if *nb != NO_NEIGHBOR {
                    *nb = (perm[*nb as usize] >> 32) as u32;
                }
            }
        }
        drop(perm);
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

    /// A permutation of `n` records that mostly shifts them down by
    /// `shift`, with some sent far the other way.
    fn shifted_order(n: usize, shift: usize) -> Vec<u64> {
        (0..n as u64)
            .map(|old| {
                let key = if old % 13 == 0 {
                    old * 7 % n as u64
                } else {
                    (old + n as u64 - shift as u64) % n as u64
                };
                key << 32 | old
            })
            .collect()
    }

    struct Plain<'a>(&'a mut [u32]);

    impl Records for Plain<'_> {
        type Record = u32;
        fn get(&self, i: usize) -> u32 {
            self.0[i]
        }
        fn set(&mut self, i: usize, r: u32) {
            self.0[i] = r;
        }
    }

    #[test]
    fn permutation_in_place_matches_a_gather_both_ways() {
        for (n, shift) in [(1, 0), (2, 1), (50, 7), (1000, 100), (1000, 900), (777, 0)] {
            for reverse in [false, true] {
                let mut entries = shifted_order(n, shift);
                if reverse {
                    // Mostly moving up instead: the sweep runs backwards.
                    for e in entries.iter_mut() {
                        let key = n as u64 - 1 - (*e >> 32);
                        *e = key << 32 | (*e & LOW);
                    }
                }
                entries.sort_unstable();
                let old_of_new: Vec<u32> = entries.iter().map(|&e| e as u32).collect();
                let data: Vec<u32> = (0..n as u32).map(|k| k * 3 + 1).collect();
                let expected: Vec<u32> = old_of_new.iter().map(|&o| data[o as usize]).collect();
                pack_permutation(&mut entries);
                for (new, &old) in old_of_new.iter().enumerate() {
                    assert_eq!(entries[old as usize] >> 32, new as u64);
                }
                let mut moved = data.clone();
                permute_in_place(&mut Plain(&mut moved), &mut entries.clone());
                assert_eq!(moved, expected, "n {n}, shift {shift}, reverse {reverse}");
                let mut cycled = data.clone();
                permute_by_cycles(&mut Plain(&mut cycled), &entries);
                assert_eq!(cycled, expected);
            }
        }
    }

    #[test]
    fn hilbert_steps_match_the_level_by_level_index() {
        for x in 0..64 {
            for y in 0..64 {
                assert_eq!(hilbert_index(x, y), hilbert_index_by_bits(x, y));
            }
        }
        let mut z = 0x9E37_79B9_7F4A_7C15u64;
        for _ in 0..100_000 {
            z ^= z << 13;
            z ^= z >> 7;
            z ^= z << 17;
            let (x, y) = ((z & 0xFFFF) as u32, ((z >> 16) & 0xFFFF) as u32);
            assert_eq!(hilbert_index(x, y), hilbert_index_by_bits(x, y));
        }
        for (x, y) in [(0, 65535), (65535, 0), (65535, 65535), (32768, 32767)] {
            assert_eq!(hilbert_index(x, y), hilbert_index_by_bits(x, y));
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
