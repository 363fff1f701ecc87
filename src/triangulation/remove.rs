//! Removing triangles: deleting a region (the triangles outside every
//! domain, III.E.1) and replacing a region by new triangles over the same
//! polygon (a pseudo-point taken out by a removal mode, III.E.2).
//!
//! ```text
//!  delete_triangles: the neighbours of a deleted triangle are relinked to
//!  the outside (NO_NEIGHBOR); what is left is the mesh boundary there.
//!
//!        a-------b            a-------b
//!       / \  x  / \          /         \
//!      /   \   /   \   ==>  /           \      x: deleted
//!     c-----d-e-----f      c-----d e-----f
//!
//!  replace_region: the old triangles (here the fan of pseudo-point p on the
//!  segment L0-Lk) and the new ones (here fanned from the contracted point c
//!  = L1) cover the same polygon L0 L1 ... Lk; the new triangles take the old
//!  slots, link to each other across shared sides, to the old outside across
//!  the polygon's sides, and a side that is neither (the restored segment
//!  on the mesh boundary) is left on the boundary.
//!
//!        L2------L1                 L2------L1
//!         \ \    | \                 \ `.    | \
//!          \  \  |  \                 \   `. |  \
//!   L3 ----- \  \|   \        L3 ------ `----c   \
//!     \        `-p----L0  ==>   \             ` - L0
//!      \      /  segment          \        / restored segment
//!       L4---'                     L4---'
//! ```

use super::{ccw, cw, Triangulation, NO_NEIGHBOR};

/// The value of the first entry for directed edge `edge` in `sorted`
/// (stably sorted by edge), as a scan from the start would find it.
fn first_of<V: Copy>(sorted: &[((u32, u32), V)], edge: (u32, u32)) -> Option<V> {
    let at = sorted.partition_point(|&(e, _)| e < edge);
    sorted.get(at).filter(|&&(e, _)| e == edge).map(|&(_, v)| v)
}

/// A triangle to create: its forming points (counter-clockwise) and domain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NewTriangle {
    /// Forming points, counter-clockwise.
    pub v: [u32; 3],
    /// Domain id.
    pub domain: i32,
}

impl Triangulation {
    /// Deletes the triangles `dead`, relinking their surviving neighbours to
    /// the outside (see the module diagram). Vertices are kept.
    pub fn delete_triangles(&mut self, dead: &[u32]) {
        for &t in dead {
            let tr = self.triangles[t as usize];
            for k in 0..3 {
                self.relink(tr.n[k], t, NO_NEIGHBOR);
            }
        }
        for &t in dead {
            self.kill_triangle(t);
        }
    }

    /// Replaces the triangles `old` by `new`, which must cover the same
    /// polygon (see the module diagram). The new triangles reuse the old
    /// slots in order; a side shared by two new triangles or left on the
    /// boundary gets the flags listed for its directed edge in
    /// `segment_flags` (0 when not listed); a side along the polygon takes
    /// the old side's neighbour and flags. Vertices of old triangles that no
    /// new triangle uses (the removed point) are left without a triangle.
    pub fn replace_region(
        &mut self,
        old: &[u32],
        new: &[NewTriangle],
        segment_flags: &[((u32, u32), u8)],
    ) {
        // The lookups below go through sorted copies (binary searches), not
        // scans: a pseudo-point's fan can hold hundreds of triangles, and a
        // scan per side made the replacement quadratic in them. Each stable
        // sort keeps equal keys in their first order, so a search finds
        // the first match, as a scan would.
        let mut old_sorted = old.to_vec();
        old_sorted.sort_unstable();
        let in_old = |t: u32| old_sorted.binary_search(&t).is_ok();
        // The polygon's sides: directed edge (u, w) of an old triangle whose
        // neighbour is not in the region -> (outside triangle, flags).
        let mut outside: Vec<((u32, u32), (u32, u8))> = Vec::new();
        let mut gone: Vec<u32> = Vec::new();
        for &t in old {
            let tr = self.triangles[t as usize];
            for k in 0..3 {
                if tr.n[k] == NO_NEIGHBOR || !in_old(tr.n[k]) {
                    outside.push((
                        (tr.v[ccw(k)], tr.v[cw(k)]),
                        (tr.n[k], self.flags[t as usize][k]),
                    ));
                }
            }
            gone.extend_from_slice(&tr.v);
        }
        outside.sort_by_key(|&(e, _)| e);
        // The new triangles' directed sides -> the triangle's index in `new`.
        let mut sides: Vec<((u32, u32), usize)> = new
            .iter()
            .enumerate()
            .flat_map(|(o, triangle)| {
                let ov = triangle.v;
                (0..3).map(move |j| ((ov[ccw(j)], ov[cw(j)]), o))
            })
            .collect();
        sides.sort_by_key(|&(e, _)| e);
        let mut used: Vec<u32> = new.iter().flat_map(|triangle| triangle.v).collect();
        used.sort_unstable();
        let (reuse, spare) = old.split_at(new.len());
        for (slot, triangle) in reuse.iter().zip(new) {
            let t = *slot as usize;
            self.triangles[t].v = triangle.v;
            self.triangles[t].n = [NO_NEIGHBOR; 3];
            self.flags[t] = [0; 3];
            self.domain[t] = triangle.domain;
        }
        for &t in spare {
            self.kill_triangle(t);
        }
        let listed = |edge: (u32, u32)| {
            segment_flags
                .iter()
                .find(|(e, _)| *e == edge)
                .map_or(0, |&(_, f)| f)
        };
        for (idx, triangle) in new.iter().enumerate() {
            let t = reuse[idx];
            let v = triangle.v;
            for i in 0..3 {
                let (u, w) = (v[ccw(i)], v[cw(i)]);
                if let Some(o) = first_of(&sides, (w, u)) {
                    self.triangles[t as usize].n[i] = reuse[o];
                    self.flags[t as usize][i] = listed((u, w));
                    continue;
                }
                if let Some((out, f)) = first_of(&outside, (u, w)) {
                    self.triangles[t as usize].n[i] = out;
                    self.flags[t as usize][i] = f;
                    if out != NO_NEIGHBOR {
                        let o = &mut self.triangles[out as usize];
                        for j in 0..3 {
                            if o.v[ccw(j)] == w && o.v[cw(j)] == u {
                                o.n[j] = t;
                            }
                        }
                    }
                    continue;
                }
                self.triangles[t as usize].n[i] = NO_NEIGHBOR;
                self.flags[t as usize][i] = listed((u, w));
            }
            for &x in &v {
                self.vertex_triangle[x as usize] = t;
            }
        }
        for x in gone {
            if used.binary_search(&x).is_err() {
                self.vertex_triangle[x as usize] = NO_NEIGHBOR;
            }
        }
    }
}
