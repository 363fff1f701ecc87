//! Extracting the triangles of one tag into a table of their own, so that
//! the domains of a model can be refined and smoothed independently (and
//! in parallel) once the boundary is in place.
//!
//! ```text
//!   the whole table               extract(2)
//!   +-----+-----+                       +-----+
//!   | 1  /| 2  /|                       | 2  /|     links across the tag's
//!   |  /  |  /  |        ==>            |  /  |     border become NO_NEIGHBOR;
//!   |/  1 |/  2 |                       |/  2 |     vertices are renumbered
//!   +-----+-----+                       +-----+     in the order of their ids
//! ```

use super::{Triangle, Triangulation, NO_NEIGHBOR, NO_VERTEX, RECTANGLE_VERTICES};

impl Triangulation {
    /// A new table holding the live triangles tagged `domain`, in their
    /// order here, with their vertices (the rectangle corners first, then
    /// the used vertices in ascending id), flags and tags; a link to a
    /// triangle of another tag becomes [`NO_NEIGHBOR`]. Returns the table
    /// and, for each of its vertices, the vertex id here. The new table
    /// depends only on this table and `domain`.
    pub fn extract_domain(&self, domain: i32) -> (Triangulation, Vec<u32>) {
        let mut local_of_vertex = vec![NO_VERTEX; self.points.len()];
        let mut local_of_triangle = vec![NO_NEIGHBOR; self.triangles.len()];
        let mut kept = 0u32;
        for (t, tri) in self.triangles.iter().enumerate() {
            if tri.is_alive() && self.domain[t] == domain {
                local_of_triangle[t] = kept;
                kept += 1;
                for &v in &tri.v {
                    local_of_vertex[v as usize] = 0;
                }
            }
        }
        let mut vertex_of_local: Vec<u32> = (0..RECTANGLE_VERTICES).collect();
        for (v, slot) in local_of_vertex.iter_mut().enumerate() {
            if v < RECTANGLE_VERTICES as usize {
                *slot = v as u32;
            } else if *slot == 0 {
                *slot = vertex_of_local.len() as u32;
                vertex_of_local.push(v as u32);
            }
        }
        let mut table = Triangulation {
            points: vertex_of_local
                .iter()
                .map(|&v| self.points[v as usize])
                .collect(),
            spacing: vertex_of_local
                .iter()
                .map(|&v| self.spacing[v as usize])
                .collect(),
            kind: vertex_of_local
                .iter()
                .map(|&v| self.kind[v as usize])
                .collect(),
            triangles: Vec::with_capacity(kept as usize),
            flags: Vec::with_capacity(kept as usize),
            domain: vec![domain; kept as usize],
            vertex_triangle: vec![NO_NEIGHBOR; vertex_of_local.len()],
            free: Vec::new(),
            last: 0,
            mark: vec![0; kept as usize],
            stamp: 0,
            rng: 0x9E37_79B9_7F4A_7C15,
            scratch: Default::default(),
        };
        for (t, tri) in self.triangles.iter().enumerate() {
            if local_of_triangle[t] == NO_NEIGHBOR {
                continue;
            }
            table.triangles.push(Triangle {
                v: tri.v.map(|v| local_of_vertex[v as usize]),
                n: tri.n.map(|n| {
                    if n == NO_NEIGHBOR {
                        NO_NEIGHBOR
                    } else {
                        local_of_triangle[n as usize]
                    }
                }),
            });
            table.flags.push(self.flags[t]);
        }
        table.repair_vertex_triangles();
        (table, vertex_of_local)
    }
}
