//! `verify_topology`: the one consistency check every test and debug run uses.

use super::{ccw, cw, Triangulation, NO_NEIGHBOR};
use crate::predicates::{orient2d, Orientation};

impl Triangulation {
    /// Checks the table's invariants: live triangles are strictly
    /// counter-clockwise (exact orient2d); neighbour links are symmetric and
    /// share the same edge with the same flags; each vertex's triangle holds it.
    pub fn verify_topology(&self) -> Result<(), String> {
        for (ti, tri) in self.triangles.iter().enumerate() {
            if !tri.is_alive() {
                continue;
            }
            let t = ti as u32;
            let [a, b, c] = self.corners(t);
            if orient2d(a, b, c) != Orientation::CounterClockwise {
                return Err(format!("triangle {t} {:?} is not counter-clockwise", tri.v));
            }
            for i in 0..3 {
                let nb = tri.n[i];
                if nb == NO_NEIGHBOR {
                    continue;
                }
                let other = self
                    .triangles
                    .get(nb as usize)
                    .ok_or(format!("triangle {t}: neighbour {nb} out of range"))?;
                if !other.is_alive() {
                    return Err(format!("triangle {t}: neighbour {nb} is deleted"));
                }
                let Some(j) = other.side_towards(t) else {
                    return Err(format!("triangle {t} -> {nb} link is not symmetric"));
                };
                if other.v[ccw(j)] != tri.v[cw(i)] || other.v[cw(j)] != tri.v[ccw(i)] {
                    return Err(format!(
                        "triangles {t} and {nb} do not share the linked edge"
                    ));
                }
                if self.flags[ti][i] != self.flags[nb as usize][j] {
                    return Err(format!("triangles {t} and {nb} disagree on edge flags"));
                }
            }
        }
        for (v, &t) in self.vertex_triangle.iter().enumerate() {
            if t == NO_NEIGHBOR {
                continue;
            }
            let tri = self
                .triangles
                .get(t as usize)
                .ok_or(format!("vertex {v}: triangle {t} out of range"))?;
            if tri.index_of(v as u32).is_none() {
                return Err(format!("vertex {v}: its triangle {t} does not hold it"));
            }
        }
        Ok(())
    }
}
