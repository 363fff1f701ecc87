//! Element and mesh quality: angles, radius ratio, area per triangle, and the
//! spacing conformance of the whole mesh.
//!
//! Every measure is computed from local coordinate differences (edge vectors),
//! never from absolute coordinates, so a mesh in UTM coordinates (x ~ 5e5,
//! y ~ 4e6) gets the same figures as the same mesh near the origin. Twice the
//! signed area comes from the exact-sign orient2d of [`crate::predicates`], so
//! "degenerate" (zero area) is decided exactly, not by a tolerance.
//!
//! Nothing here panics or returns NaN: a degenerate triangle (zero area,
//! repeated node, non-finite coordinate or a node index out of range) is
//! reported with minimum angle 0, maximum angle 180 and radius ratio 0, the
//! worst value of each measure, so it can never hide in a summary.
//!
//! ```
//! use psmesh::quality::triangle_quality;
//! let q = triangle_quality([0.0, 0.0], [1.0, 0.0], [0.5, 0.75f64.sqrt()]);
//! assert!((q.min_angle_deg - 60.0).abs() < 1e-9);
//! assert!((q.radius_ratio - 1.0).abs() < 1e-12);
//! ```

use std::fmt;

use glam::DVec2;

use crate::mesh::Mesh;
pub use crate::shape::{triangle_quality, TriangleQuality};

/// Quality of triangle `t` of `mesh`; `None` when `t` is out of range. A
/// triangle naming a node that does not exist is reported as degenerate.
pub fn element_quality(mesh: &Mesh, t: usize) -> Option<TriangleQuality> {
    let tri = mesh.triangles.get(t)?;
    let corner = |i: usize| mesh.nodes.get(tri[i] as usize).copied();
    Some(match (corner(0), corner(1), corner(2)) {
        (Some(a), Some(b), Some(c)) => triangle_quality(a, b, c),
        _ => TriangleQuality::DEGENERATE,
    })
}

/// Summary quality of a whole mesh, from [`mesh_quality`].
///
/// For an empty mesh every statistic is 0 (no NaN).
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct MeshQuality {
    /// Number of triangles.
    pub triangles: usize,
    /// Triangles with zero area (or broken node indices / non-finite coordinates).
    pub degenerate_triangles: usize,
    /// Triangles whose corners run clockwise (negative area).
    pub inverted_triangles: usize,
    /// Smallest interior angle over all triangles, degrees.
    pub min_angle_deg: f64,
    /// Mean over triangles of each triangle's smallest angle, degrees.
    pub mean_min_angle_deg: f64,
    /// Largest interior angle over all triangles, degrees.
    pub max_angle_deg: f64,
    /// Mean normalised radius ratio 2 r_in / R_circ (1 = all equilateral).
    pub mean_radius_ratio: f64,
    /// Smallest normalised radius ratio.
    pub min_radius_ratio: f64,
    /// Sum of the absolute triangle areas.
    pub total_area: f64,
    /// Number of unique mesh edges (an edge shared by two triangles counts once).
    pub edges: usize,
    /// Edges with zero or non-finite length or without a usable spacing at an
    /// end node; each makes [`MeshQuality::spacing_efficiency`] 0.
    pub degenerate_edges: usize,
    /// Spacing efficiency tau = exp(mean over unique edges of ln(min(l/s, s/l))),
    /// with l the edge length and s the mean spacing of its two end nodes
    /// ([`Mesh::node_spacing`]). 1 means every edge has exactly the wanted length.
    pub spacing_efficiency: f64,
    /// Smallest l/s over the edges (0 when there are no edges).
    pub min_length_ratio: f64,
    /// Largest l/s over the edges (0 when there are no edges).
    pub max_length_ratio: f64,
}

impl fmt::Display for MeshQuality {
    /// One line for people: `triangles 1234, min angle 31.2 deg (mean 47.9), ...`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "triangles {}, min angle {:.2} deg (mean {:.2}), max angle {:.2} deg, \
             radius ratio min {:.3} mean {:.3}, edges {}, spacing efficiency {:.4} \
             (l/s in [{:.3}, {:.3}])",
            self.triangles,
            self.min_angle_deg,
            self.mean_min_angle_deg,
            self.max_angle_deg,
            self.min_radius_ratio,
            self.mean_radius_ratio,
            self.edges,
            self.spacing_efficiency,
            self.min_length_ratio,
            self.max_length_ratio,
        )?;
        if self.degenerate_triangles + self.inverted_triangles + self.degenerate_edges > 0 {
            write!(
                f,
                ", DEGENERATE triangles {} inverted {} degenerate edges {}",
                self.degenerate_triangles, self.inverted_triangles, self.degenerate_edges
            )?;
        }
        Ok(())
    }
}

/// The unique edges of the triangles, each as (smaller node, larger node),
/// sorted. Built from the triangle list alone (not from the neighbour links),
/// so the figures stay honest even when the links are wrong.
pub fn unique_edges(mesh: &Mesh) -> Vec<[u32; 2]> {
    let mut edges: Vec<[u32; 2]> = Vec::with_capacity(mesh.triangles.len() * 3);
    for tri in &mesh.triangles {
        for i in 0..3 {
            let (a, b) = (tri[i], tri[(i + 1) % 3]);
            edges.push([a.min(b), a.max(b)]);
        }
    }
    edges.sort_unstable();
    edges.dedup();
    edges
}

/// Measures every triangle and every unique edge of `mesh`.
pub fn mesh_quality(mesh: &Mesh) -> MeshQuality {
    let mut q = MeshQuality {
        triangles: mesh.triangles.len(),
        min_angle_deg: f64::INFINITY,
        min_radius_ratio: f64::INFINITY,
        ..MeshQuality::default()
    };
    let mut sum_min_angle = 0.0;
    let mut sum_ratio = 0.0;
    for t in 0..mesh.triangles.len() {
        let e = element_quality(mesh, t).unwrap_or(TriangleQuality::DEGENERATE);
        if e.is_degenerate() {
            q.degenerate_triangles += 1;
        } else if e.area < 0.0 {
            q.inverted_triangles += 1;
        }
        q.min_angle_deg = q.min_angle_deg.min(e.min_angle_deg);
        q.max_angle_deg = q.max_angle_deg.max(e.max_angle_deg);
        q.min_radius_ratio = q.min_radius_ratio.min(e.radius_ratio);
        sum_min_angle += e.min_angle_deg;
        sum_ratio += e.radius_ratio;
        q.total_area += e.area.abs();
    }
    if q.triangles > 0 {
        q.mean_min_angle_deg = sum_min_angle / q.triangles as f64;
        q.mean_radius_ratio = sum_ratio / q.triangles as f64;
    } else {
        q.min_angle_deg = 0.0;
        q.min_radius_ratio = 0.0;
    }

    let edges = unique_edges(mesh);
    q.edges = edges.len();
    let mut sum_log = 0.0;
    let mut min_ratio = f64::INFINITY;
    let mut max_ratio = 0.0f64;
    for [a, b] in edges {
        match edge_length_ratio(mesh, a, b) {
            Some(ratio) => {
                // ln(min(r, 1/r)) = -|ln r|.
                sum_log -= ratio.ln().abs();
                min_ratio = min_ratio.min(ratio);
                max_ratio = max_ratio.max(ratio);
            }
            None => q.degenerate_edges += 1,
        }
    }
    if q.edges > 0 {
        q.spacing_efficiency = if q.degenerate_edges > 0 {
            0.0 // one edge with ratio 0 (or unknown) drives the geometric mean to 0
        } else {
            (sum_log / q.edges as f64).exp()
        };
        q.min_length_ratio = if q.degenerate_edges > 0 {
            0.0
        } else {
            min_ratio
        };
        q.max_length_ratio = max_ratio;
    }
    q
}

/// l/s of edge (a, b): its length over the mean spacing of its end nodes, or
/// `None` when that is not a positive finite number.
fn edge_length_ratio(mesh: &Mesh, a: u32, b: u32) -> Option<f64> {
    let pa = DVec2::from(*mesh.nodes.get(a as usize)?);
    let pb = DVec2::from(*mesh.nodes.get(b as usize)?);
    let sa = *mesh.node_spacing.get(a as usize)?;
    let sb = *mesh.node_spacing.get(b as usize)?;
    let length = (pb - pa).length();
    let spacing = 0.5 * (sa + sb);
    let ratio = length / spacing;
    (sa > 0.0 && sb > 0.0 && ratio > 0.0 && ratio.is_finite()).then_some(ratio)
}

/// Histogram of the triangles' smallest angles over [0, 60] degrees in `bins`
/// equal bins (bin k holds angles in [60 k / bins, 60 (k+1) / bins); 60 itself
/// goes into the last bin). Empty when `bins == 0`. Degenerate triangles count
/// in bin 0.
pub fn min_angle_histogram(mesh: &Mesh, bins: usize) -> Vec<usize> {
    let mut counts = vec![0usize; bins];
    if bins == 0 {
        return counts;
    }
    for t in 0..mesh.triangles.len() {
        let angle = element_quality(mesh, t)
            .unwrap_or(TriangleQuality::DEGENERATE)
            .min_angle_deg;
        let k = ((angle / 60.0) * bins as f64).floor();
        // Clamp: rounding may give an angle a hair above 60 or the cast may saturate.
        let k = if k.is_finite() && k > 0.0 {
            (k as usize).min(bins - 1)
        } else {
            0
        };
        counts[k] += 1;
    }
    counts
}

#[cfg(test)]
mod tests {
    use super::*;

    const TOL: f64 = 1e-9;

    fn mesh(nodes: Vec<[f64; 2]>, spacing: Vec<f64>, triangles: Vec<[u32; 3]>) -> Mesh {
        Mesh {
            triangle_domain: vec![1; triangles.len()],
            neighbors: vec![[crate::NO_NEIGHBOR; 3]; triangles.len()],
            nodes,
            node_spacing: spacing,
            triangles,
            ..Mesh::default()
        }
    }

    #[test]
    fn equilateral_is_perfect() {
        let h = 0.75f64.sqrt();
        let q = triangle_quality([0.0, 0.0], [1.0, 0.0], [0.5, h]);
        assert!((q.min_angle_deg - 60.0).abs() < TOL);
        assert!((q.max_angle_deg - 60.0).abs() < TOL);
        assert!((q.radius_ratio - 1.0).abs() < 1e-12);
        assert!(q.radius_ratio <= 1.0);
        assert!((q.area - h / 2.0).abs() < 1e-15);
    }

    #[test]
    fn right_isosceles_known_values() {
        let q = triangle_quality([0.0, 0.0], [1.0, 0.0], [0.0, 1.0]);
        assert!((q.min_angle_deg - 45.0).abs() < TOL);
        assert!((q.max_angle_deg - 90.0).abs() < TOL);
        // r = (2 - sqrt 2)/2, R = sqrt 2 / 2: 2r/R = 2 (sqrt 2 - 1).
        assert!((q.radius_ratio - 2.0 * (2f64.sqrt() - 1.0)).abs() < 1e-12);
        assert_eq!(q.area, 0.5);
    }

    #[test]
    fn clockwise_has_negative_area_same_shape() {
        let ccw = triangle_quality([0.0, 0.0], [3.0, 0.0], [0.0, 4.0]);
        let cw = triangle_quality([0.0, 0.0], [0.0, 4.0], [3.0, 0.0]);
        assert_eq!(ccw.area, 6.0);
        assert_eq!(cw.area, -6.0);
        assert!(!cw.is_degenerate());
        assert!((ccw.min_angle_deg - cw.min_angle_deg).abs() < 1e-12);
        // 3-4-5 triangle: smallest angle atan(3/4).
        assert!((ccw.min_angle_deg - 0.75f64.atan().to_degrees()).abs() < TOL);
        // r = 1, R = 2.5.
        assert!((ccw.radius_ratio - 0.8).abs() < 1e-12);
    }

    #[test]
    fn degenerate_inputs_give_worst_values_not_nan() {
        let cases = [
            ([0.0, 0.0], [1.0, 0.0], [2.0, 0.0]),      // collinear
            ([1.0, 1.0], [1.0, 1.0], [2.0, 3.0]),      // repeated node
            ([0.0, 0.0], [0.0, 0.0], [0.0, 0.0]),      // a point
            ([f64::NAN, 0.0], [1.0, 0.0], [0.0, 1.0]), // not finite
            ([f64::INFINITY, 0.0], [1.0, 0.0], [0.0, 1.0]),
        ];
        for (a, b, c) in cases {
            let q = triangle_quality(a, b, c);
            assert_eq!(q, TriangleQuality::DEGENERATE, "{a:?} {b:?} {c:?}");
            assert!(q.is_degenerate());
        }
    }

    #[test]
    fn tiny_and_huge_triangles_keep_their_shape() {
        // Without scaling, 16 A^2 and the length products underflow (0 / 0)
        // for sides ~1e-90 and overflow for sides ~1e90.
        for scale in [1e-90, 1e-30, 1.0, 1e30, 1e90] {
            let q = triangle_quality([0.0, 0.0], [scale, 0.0], [0.0, scale]);
            assert!(!q.is_degenerate(), "{scale}");
            assert!(q.area > 0.0);
            assert!((q.min_angle_deg - 45.0).abs() < 1e-9, "{scale}");
            assert!(
                (q.radius_ratio - 2.0 * (2f64.sqrt() - 1.0)).abs() < 1e-12,
                "{scale}"
            );
        }
        // Overflowing side lengths: reported degenerate, not NaN.
        let q = triangle_quality([-1e308, -1e308], [1e308, -1e308], [0.0, 1e308]);
        assert!(q.is_degenerate());
        assert!(!q.min_angle_deg.is_nan() && !q.radius_ratio.is_nan());
    }

    #[test]
    fn needle_angles_accurate() {
        // Angle at the tip is 2 atan(1e-8 / 1) ~ 1.1459e-6 degrees; acos-based
        // formulas lose it entirely.
        let q = triangle_quality([0.0, -1e-8], [1.0, 0.0], [0.0, 1e-8]);
        let expected = (2.0 * 1e-8f64.atan()).to_degrees();
        assert!((q.min_angle_deg - expected).abs() < 1e-6 * expected);
        assert!((q.max_angle_deg - 90.0).abs() < 1e-5);
        assert!(q.radius_ratio > 0.0 && q.radius_ratio < 1e-7);
    }

    #[test]
    fn far_from_origin_same_figures() {
        let (x0, y0) = (5.0e5, 4.2e6);
        let near = triangle_quality([0.0, 0.0], [0.25, 0.0], [0.1, 0.2]);
        let far = triangle_quality([x0, y0], [x0 + 0.25, y0], [x0 + 0.1, y0 + 0.2]);
        assert!((near.min_angle_deg - far.min_angle_deg).abs() < 1e-7);
        assert!((near.radius_ratio - far.radius_ratio).abs() < 1e-9);
        assert!((near.area - far.area).abs() < 1e-9 * near.area);
    }

    #[test]
    fn mesh_quality_of_unit_square_two_triangles() {
        let m = mesh(
            vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
            vec![1.0; 4],
            vec![[0, 1, 2], [0, 2, 3]],
        );
        let q = mesh_quality(&m);
        assert_eq!(q.triangles, 2);
        assert_eq!(q.edges, 5);
        assert_eq!(q.degenerate_triangles, 0);
        assert_eq!(q.inverted_triangles, 0);
        assert!((q.min_angle_deg - 45.0).abs() < TOL);
        assert!((q.mean_min_angle_deg - 45.0).abs() < TOL);
        assert!((q.max_angle_deg - 90.0).abs() < TOL);
        assert!((q.total_area - 1.0).abs() < 1e-15);
        // Four edges with l/s = 1 and the diagonal with sqrt 2:
        // tau = exp(-ln(sqrt 2) / 5) = 2^(-1/10).
        assert!((q.spacing_efficiency - 2f64.powf(-0.1)).abs() < 1e-12);
        assert!((q.min_length_ratio - 1.0).abs() < 1e-15);
        assert!((q.max_length_ratio - 2f64.sqrt()).abs() < 1e-15);
        let text = q.to_string();
        assert!(text.contains("triangles 2"), "{text}");
        assert!(!text.contains("DEGENERATE"), "{text}");
    }

    #[test]
    fn spacing_efficiency_symmetric_in_too_long_and_too_short() {
        // Equilateral, side 2: l/s = 2 with spacing 1, l/s = 1/2 with spacing 4.
        let long = mesh(
            vec![[0.0, 0.0], [2.0, 0.0], [1.0, 3f64.sqrt()]],
            vec![1.0; 3],
            vec![[0, 1, 2]],
        );
        let short = Mesh {
            node_spacing: vec![4.0; 3],
            ..long.clone()
        };
        let tl = mesh_quality(&long).spacing_efficiency;
        let ts = mesh_quality(&short).spacing_efficiency;
        assert!((tl - 0.5).abs() < 1e-12, "{tl}");
        assert!((ts - 0.5).abs() < 1e-12, "{ts}");
        // Graded spacing: s is the mean of the end spacings (1 and 3 -> 2).
        let graded = Mesh {
            node_spacing: vec![1.0, 3.0, 2.0],
            ..long.clone()
        };
        let q = mesh_quality(&graded);
        // Edge 0-1: s = 2, edge 1-2: s = 2.5, edge 0-2: s = 1.5.
        let expected = (-(0.0 + (2.5f64 / 2.0).ln() + (2.0f64 / 1.5).ln()) / 3.0).exp();
        assert!((q.spacing_efficiency - expected).abs() < 1e-12);
    }

    #[test]
    fn mesh_quality_counts_broken_triangles_without_panicking() {
        let m = mesh(
            vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [2.0, 0.0]],
            vec![1.0, 1.0, 1.0], // one spacing missing
            vec![[0, 1, 2], [0, 2, 1], [0, 1, 3], [0, 1, 9]],
        );
        let q = mesh_quality(&m);
        assert_eq!(q.triangles, 4);
        assert_eq!(q.inverted_triangles, 1);
        assert_eq!(q.degenerate_triangles, 2); // collinear and out-of-range index
        assert_eq!(q.min_angle_deg, 0.0);
        assert_eq!(q.max_angle_deg, 180.0);
        assert_eq!(q.min_radius_ratio, 0.0);
        assert!(q.degenerate_edges >= 2);
        assert_eq!(q.spacing_efficiency, 0.0);
        assert!(q.to_string().contains("DEGENERATE"));
        for v in [q.mean_min_angle_deg, q.mean_radius_ratio, q.total_area] {
            assert!(v.is_finite());
        }
    }

    #[test]
    fn empty_mesh_is_all_zero() {
        let q = mesh_quality(&Mesh::default());
        assert_eq!(q, MeshQuality::default());
        assert!(min_angle_histogram(&Mesh::default(), 6)
            .iter()
            .all(|&c| c == 0));
    }

    #[test]
    fn histogram_bins() {
        let h = 0.75f64.sqrt();
        let m = mesh(
            vec![[0.0, 0.0], [1.0, 0.0], [0.5, h], [0.0, 1.0], [2.0, 0.0]],
            vec![1.0; 5],
            // 60 deg, 45 deg, degenerate (0 deg).
            vec![[0, 1, 2], [0, 1, 3], [0, 1, 4]],
        );
        assert_eq!(min_angle_histogram(&m, 6), vec![1, 0, 0, 0, 1, 1]);
        assert_eq!(min_angle_histogram(&m, 1), vec![3]);
        assert!(min_angle_histogram(&m, 0).is_empty());
    }

    #[test]
    fn unique_edges_sorted_and_deduplicated() {
        let m = mesh(
            vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
            vec![1.0; 4],
            vec![[0, 1, 2], [0, 2, 3]],
        );
        assert_eq!(
            unique_edges(&m),
            vec![[0, 1], [0, 2], [0, 3], [1, 2], [2, 3]]
        );
    }
}
