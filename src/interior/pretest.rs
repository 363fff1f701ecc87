//! Interior points by the pre-test method (III.F.2, eq. (12) and eq. (13)).
//!
//! Each triangle proposes its centroid Pm, as in the direct method, but the
//! test is made on the cavity Pm would open: the triangles whose circumcircles
//! contain Pm are found (without changing the table) and their boundary
//! points P'1..P'n are the points Pm would connect to. The practical spacing
//! is ps'(Pm) = (1/n) sum |Pm P'i| (eq. (12)); Pm is accepted when it exceeds
//! ps(min), the smallest spacing of the P'i, and then gets the mean spacing
//! ps(Pm) = (1/n) sum ps(P'i) (eq. (13)).
//!
//! The cavity sees the neighbourhood a new point will live in, not only the
//! three corners of one triangle, so the density changes more smoothly than
//! with the direct method, at the price of more points and more work (the
//! paper's comparison, Fig. 7). psmesh's reading of the termination rule
//! (III.F.3) is the same as for the direct method (see [`super`]).

use super::{insert_centroids, InteriorCounts};
use crate::error::MeshError;
use crate::spacing::FieldCursor;
use crate::triangulation::Triangulation;

/// The practical spacing ps'(Pm) of eq. (12), the assigned spacing ps(Pm) of
/// eq. (13) and ps(min) of the points `neighbours` that a new point at `m`
/// would connect to; `None` when there are none.
pub fn cavity_spacings(
    m: glam::DVec2,
    neighbours: impl Iterator<Item = (glam::DVec2, f64)>,
) -> Option<(f64, f64, f64)> {
    let (mut n, mut distance, mut spacing, mut smallest) = (0usize, 0.0, 0.0, f64::INFINITY);
    for (p, s) in neighbours {
        n += 1;
        distance += m.distance(p);
        spacing += s;
        smallest = smallest.min(s);
    }
    (n > 0).then(|| (distance / n as f64, spacing / n as f64, smallest))
}

/// Inserts interior points by the pre-test method until no triangle accepts
/// its centroid or the vertex count reaches `max_nodes`.
pub fn insert_pretest(
    tri: &mut Triangulation,
    field: &mut FieldCursor<'_>,
    max_nodes: usize,
) -> Result<InteriorCounts, MeshError> {
    insert_centroids(tri, max_nodes, |tri, t, _, m| {
        // Step (2): suppose Pm is inserted; its cavity gives the points P'i.
        let star = tri.prepare_cavity(m, t);
        let spacings = if star {
            cavity_spacings(
                m,
                tri.cavity_vertices()
                    .map(|u| (tri.point(u), tri.spacing(u))),
            )
        } else {
            let corners = tri.triangle(t).v;
            cavity_spacings(m, corners.iter().map(|&u| (tri.point(u), tri.spacing(u))))
        };
        let (practical, _, smallest) = spacings?;
        // eq. (12) against ps(min): accepted above it, with the field's
        // spacing (eq. (13)'s mean of the cavity's spacings follows it).
        (practical > smallest).then(|| (field.at(m), Some(star)))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    #[test]
    fn cavity_spacings_of_a_square_cavity() {
        let m = DVec2::ZERO;
        let pts = [
            (1.0, 0.0, 1.0),
            (0.0, 1.0, 2.0),
            (-1.0, 0.0, 3.0),
            (0.0, -1.0, 2.0),
        ];
        let (practical, spacing, smallest) =
            cavity_spacings(m, pts.iter().map(|&(x, y, s)| (DVec2::new(x, y), s))).unwrap();
        assert!((practical - 1.0).abs() < 1e-15);
        assert!((spacing - 2.0).abs() < 1e-15);
        assert_eq!(smallest, 1.0);
        assert!(cavity_spacings(m, std::iter::empty()).is_none());
    }
}
