//! `verify_topology`: the one consistency check every test and debug run
//! uses, and `verify_mesh`, which adds what holds once the exterior is
//! removed (domains, the Delaunay property).

use super::{ccw, cw, Triangulation, CONSTRAINED, NO_NEIGHBOR, TRANSPARENT};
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

    /// [`Triangulation::verify_topology`], and what ARCHITECTURE.md promises
    /// after exterior removal outside the recovery stage: every live triangle
    /// has a non-zero domain id; two triangles across an edge that does not
    /// separate domains (unconstrained or transparent) have the same domain;
    /// every unconstrained edge is locally Delaunay (exact incircle).
    pub fn verify_mesh(&self) -> Result<(), String> {
        self.verify_topology()?;
        for t in self.live_triangles() {
            let d = self.domain[t as usize];
            if d == 0 {
                return Err(format!("triangle {t} has no domain"));
            }
            let tri = self.triangles[t as usize];
            for i in 0..3 {
                let nb = tri.n[i];
                if nb == NO_NEIGHBOR {
                    continue;
                }
                let f = self.flags[t as usize][i];
                let separates = f & CONSTRAINED != 0 && f & TRANSPARENT == 0;
                if !separates && self.domain[nb as usize] != d {
                    return Err(format!(
                        "triangles {t} (domain {d}) and {nb} (domain {}) meet across an edge that does not separate domains",
                        self.domain[nb as usize]
                    ));
                }
                if f & CONSTRAINED == 0 && self.edge_is_illegal(t, i) {
                    return Err(format!("edge {i} of triangle {t} is not locally Delaunay"));
                }
            }
        }
        Ok(())
    }
}
