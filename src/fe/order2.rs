//! Element order 2: one mid-edge node per mesh edge, on the curve for an
//! edge of a curved boundary or interface, and the 6-node triangles.
//!
//! ```text
//!            2
//!            |\
//!            | \            corners 0, 1, 2 counter-clockwise, then the
//!            5  4           mid-edge nodes of the edges 0-1 (3), 1-2 (4)
//!            |   \          and 2-0 (5): VTK's and Gmsh's order
//!            |    \
//!            0--3--1
//! ```
//!
//! A mid-edge node on a curved edge is the point of the edge's B-spline at
//! the arc-length midpoint between the edge's end nodes; on straight edges
//! and inside, the chord midpoint (a + b) / 2, which is the same number
//! whichever side computes it. Both depend on the edge alone, so the two
//! triangles of an edge, and two runs over different subsets of domains,
//! get the same node, bit for bit.
//!
//! Validity: det J of a quadratic triangle is a quadratic polynomial over
//! it, bounded below and above by its six Bezier coefficients; the scaled
//! Jacobian here is min / max of those coefficients (1 for a straight-sided
//! triangle, at most min det J / max det J). Where a curved mid-edge node
//! makes it fall below [`MIN_SCALED_JACOBIAN`], the node is pulled towards
//! the chord (halving its distance, at most [`PULL_ROUNDS`] times, then onto
//! the chord, where the triangle is straight-sided again) and counted.

use std::collections::HashMap;

use glam::DVec2;

use crate::boundary::bspline::BSpline;
use crate::mesh::Mesh;
use crate::predicates::LocalFrame;
use crate::NO_NEIGHBOR;

/// Scaled Jacobian below which a curved mid-edge node is pulled towards its chord.
pub const MIN_SCALED_JACOBIAN: f64 = 0.2;

/// Halvings of a curved mid-edge node's offset from its chord before it is
/// put on the chord.
pub const PULL_ROUNDS: usize = 8;

/// A mesh edge along a curve of the boundary (or an embedded curved line).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvedEdge {
    /// End nodes, in the direction of the curve's chain.
    pub nodes: [u32; 2],
    /// Index of the curve in the boundary's curves.
    pub curve: u32,
    /// Parameters of the end nodes on the curve.
    pub parameters: [f64; 2],
}

/// The curves of the boundary, in the local frame, and that frame.
pub struct Curves<'a> {
    /// The interpolating B-splines of the curved segments (local frame).
    pub splines: &'a [BSpline],
    /// The frame the splines live in.
    pub frame: &'a LocalFrame,
}

/// What making the mesh quadratic did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Order2Counts {
    /// Mid-edge nodes made (one per mesh edge).
    pub mid_nodes: usize,
    /// Of these, on a curve.
    pub curved_mid_nodes: usize,
    /// Curved mid-edge nodes pulled towards their chord to keep a triangle's
    /// scaled Jacobian at [`MIN_SCALED_JACOBIAN`] or above.
    pub pulled: usize,
}

/// The six Bezier coefficients of det J of a quadratic triangle with nodes
/// `p` (corners, then the mid-edge nodes of edges 0-1, 1-2, 2-0): det J
/// over the triangle lies between the smallest and the largest; at the
/// corners it equals the first three.
pub fn jacobian_bezier_coefficients(p: &[[f64; 2]; 6]) -> [f64; 6] {
    // Differences to corner 0 keep the digits of large coordinates.
    let o = p[0];
    let q = p.map(|v| DVec2::new(v[0] - o[0], v[1] - o[1]));
    let (b200, b020, b002) = (q[0], q[1], q[2]);
    // Bezier control points of the edges from the nodes at t = 1/2.
    let b110 = 2.0 * q[3] - 0.5 * (q[0] + q[1]);
    let b011 = 2.0 * q[4] - 0.5 * (q[1] + q[2]);
    let b101 = 2.0 * q[5] - 0.5 * (q[2] + q[0]);
    // dx/dxi and dx/deta as linear Bezier polynomials.
    let xi = [b110 - b200, b020 - b110, b011 - b101];
    let eta = [b101 - b200, b011 - b110, b002 - b101];
    let det = |a: DVec2, b: DVec2| a.perp_dot(b);
    [
        4.0 * det(xi[0], eta[0]),
        4.0 * det(xi[1], eta[1]),
        4.0 * det(xi[2], eta[2]),
        2.0 * (det(xi[0], eta[1]) + det(xi[1], eta[0])),
        2.0 * (det(xi[1], eta[2]) + det(xi[2], eta[1])),
        2.0 * (det(xi[2], eta[0]) + det(xi[0], eta[2])),
    ]
}

/// The scaled Jacobian of a quadratic triangle: the smallest Bezier
/// coefficient of det J over the largest (1 for a straight-sided triangle;
/// <= 0 when det J may vanish somewhere in it; NaN for non-finite nodes).
pub fn scaled_jacobian(p: &[[f64; 2]; 6]) -> f64 {
    let c = jacobian_bezier_coefficients(p);
    let lo = c.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = c.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !(lo.is_finite() && hi.is_finite()) {
        return f64::NAN;
    }
    if hi <= 0.0 {
        return if lo < 0.0 { -1.0 } else { 0.0 };
    }
    lo / hi
}

/// The area of a quadratic triangle: the integral of det J, exactly (the
/// mean of the Bezier coefficients times the reference area 1/2).
pub fn quadratic_area(p: &[[f64; 2]; 6]) -> f64 {
    jacobian_bezier_coefficients(p).iter().sum::<f64>() / 12.0
}

/// The smallest scaled Jacobian ([`scaled_jacobian`]) of the quadratic
/// triangles of domain `domain` (all of them when 0): `None` for a mesh of
/// order 1 or a domain without triangles.
pub fn min_scaled_jacobian(mesh: &Mesh, domain: i32) -> Option<f64> {
    (0..mesh.triangles6.len())
        .filter(|&t| domain == 0 || mesh.triangle_domain.get(t) == Some(&domain))
        .map(|t| scaled_jacobian(&triangle6_nodes(mesh, t)))
        .reduce(f64::min)
}

/// The six node positions of quadratic triangle `t` of `mesh`.
pub fn triangle6_nodes(mesh: &Mesh, t: usize) -> [[f64; 2]; 6] {
    mesh.triangles6[t].map(|v| mesh.nodes[v as usize])
}

/// Makes `mesh` quadratic: appends one mid-edge node per edge (after the
/// corners, in the order of the triangles' edges), fills
/// [`Mesh::triangles6`], and pulls curved mid-edge nodes towards their
/// chord where a triangle would fall below [`MIN_SCALED_JACOBIAN`].
pub fn make_quadratic(
    mesh: &mut Mesh,
    curved_edges: &[CurvedEdge],
    curves: &Curves,
) -> Order2Counts {
    let mut curved: HashMap<(u32, u32), usize> = HashMap::with_capacity(curved_edges.len());
    for (k, e) in curved_edges.iter().enumerate() {
        let [a, b] = e.nodes;
        curved.insert((a.min(b), a.max(b)), k);
    }
    let corners = mesh.nodes.len();
    let mut counts = Order2Counts::default();
    // Per curved mid-edge node: its chord midpoint and its point on the curve.
    let mut curved_nodes: Vec<(u32, [f64; 2], [f64; 2])> = Vec::new();
    let mut triangles6 = Vec::with_capacity(mesh.triangles.len());
    for t in 0..mesh.triangles.len() {
        let tri = mesh.triangles[t];
        let mut element = [tri[0], tri[1], tri[2], 0, 0, 0];
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            // The side from corner k to k+1 faces corner k+2.
            let across = mesh
                .neighbors
                .get(t)
                .map_or(NO_NEIGHBOR, |n| n[(k + 2) % 3]);
            if across != NO_NEIGHBOR && (across as usize) < t {
                let other: &[u32; 6] = &triangles6[across as usize];
                let shared = (0..3).find(|&j| {
                    let (c, d) = (other[j], other[(j + 1) % 3]);
                    (c, d) == (b, a) || (c, d) == (a, b)
                });
                if let Some(j) = shared {
                    element[3 + k] = other[3 + j];
                    continue;
                }
            }
            let pa = mesh.nodes[a as usize];
            let pb = mesh.nodes[b as usize];
            let chord = [0.5 * (pa[0] + pb[0]), 0.5 * (pa[1] + pb[1])];
            let node = mesh.nodes.len() as u32;
            let position = match curved.get(&(a.min(b), a.max(b))) {
                Some(&e) => {
                    let on_curve = curve_midpoint(&curved_edges[e], curves);
                    curved_nodes.push((node, chord, on_curve));
                    on_curve
                }
                None => chord,
            };
            mesh.nodes.push(position);
            let spacing = 0.5 * (mesh.node_spacing[a as usize] + mesh.node_spacing[b as usize]);
            mesh.node_spacing.push(spacing);
            element[3 + k] = node;
        }
        triangles6.push(element);
    }
    mesh.triangles6 = triangles6;
    counts.mid_nodes = mesh.nodes.len() - corners;
    counts.curved_mid_nodes = curved_nodes.len();
    counts.pulled = pull_towards_chords(mesh, &curved_nodes);
    counts
}

/// The point of `edge`'s curve at the arc-length midpoint between its end
/// nodes, in the user's frame.
fn curve_midpoint(edge: &CurvedEdge, curves: &Curves) -> [f64; 2] {
    let spline = &curves.splines[edge.curve as usize];
    let [ua, ub] = edge.parameters;
    let half = 0.5 * spline.arc_length(ua, ub);
    let um = spline.parameter_at_arc_length(ua, half);
    curves.frame.to_user(spline.point(um))
}

/// Pulls curved mid-edge nodes towards their chord where a triangle's
/// scaled Jacobian is below the bar; returns how many were moved.
fn pull_towards_chords(mesh: &mut Mesh, curved_nodes: &[(u32, [f64; 2], [f64; 2])]) -> usize {
    if curved_nodes.is_empty() {
        return 0;
    }
    // Offset factor of each curved mid-edge node (1: on the curve).
    let mut factor: HashMap<u32, (f64, usize)> = curved_nodes
        .iter()
        .enumerate()
        .map(|(k, &(node, _, _))| (node, (1.0, k)))
        .collect();
    // The triangles holding a curved mid-edge node.
    let curved_triangles: Vec<usize> = (0..mesh.triangles6.len())
        .filter(|&t| {
            mesh.triangles6[t][3..]
                .iter()
                .any(|v| factor.contains_key(v))
        })
        .collect();
    for round in 0..=PULL_ROUNDS {
        let mut moved = false;
        for &t in &curved_triangles {
            if scaled_jacobian(&triangle6_nodes(mesh, t)) >= MIN_SCALED_JACOBIAN {
                continue;
            }
            for k in 3..6 {
                let node = mesh.triangles6[t][k];
                if let Some((f, index)) = factor.get_mut(&node) {
                    if *f == 0.0 {
                        continue;
                    }
                    *f = if round == PULL_ROUNDS { 0.0 } else { 0.5 * *f };
                    let (_, chord, curve) = curved_nodes[*index];
                    mesh.nodes[node as usize] = [
                        chord[0] + *f * (curve[0] - chord[0]),
                        chord[1] + *f * (curve[1] - chord[1]),
                    ];
                    moved = true;
                }
            }
        }
        if !moved {
            break;
        }
    }
    factor.values().filter(|(f, _)| *f < 1.0).count()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn straight(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> [[f64; 2]; 6] {
        let mid = |p: [f64; 2], q: [f64; 2]| [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
        [a, b, c, mid(a, b), mid(b, c), mid(c, a)]
    }

    #[test]
    fn a_straight_sided_triangle_has_constant_jacobian_and_its_area() {
        let p = straight([1e6, 2e6], [1e6 + 3.0, 2e6], [1e6, 2e6 + 2.0]);
        let c = jacobian_bezier_coefficients(&p);
        assert!(c.iter().all(|&v| (v - 6.0).abs() < 1e-9), "{c:?}");
        assert!((scaled_jacobian(&p) - 1.0).abs() < 1e-12);
        assert!((quadratic_area(&p) - 3.0).abs() < 1e-9);
    }

    #[test]
    fn a_curved_edge_adds_the_area_of_its_parabola() {
        // Edge 0-1 bulged outwards (downwards) by h at its middle: the
        // parabolic segment adds 2/3 * base * h.
        let h = 0.1;
        let mut p = straight([0.0, 0.0], [1.0, 0.0], [0.0, 1.0]);
        p[3] = [0.5, -h];
        let area = quadratic_area(&p);
        assert!((area - (0.5 + 2.0 / 3.0 * h)).abs() < 1e-15, "{area}");
        assert!(scaled_jacobian(&p) > 0.0 && scaled_jacobian(&p) < 1.0);
        // Far enough out, det J may vanish near the edge: the bound says so.
        p[3] = [0.5, 0.6];
        assert!(scaled_jacobian(&p) <= 0.0);
    }

    #[test]
    fn a_mid_edge_node_that_would_invert_its_triangle_is_pulled_towards_the_chord() {
        // A 16-point circle of radius 1 (0.5 in the local frame of the box
        // [-1, 1]^2); the edge from its point at 180 degrees back to its
        // point at 0 degrees through 90 degrees bulges past the third corner.
        let frame = LocalFrame::centred([-1.0, -1.0], [1.0, 1.0]);
        let points: Vec<DVec2> = (0..16)
            .map(|k| {
                let a = std::f64::consts::TAU * f64::from(k) / 16.0;
                frame.to_local(a.cos(), a.sin())
            })
            .collect();
        let spline = BSpline::interpolate_closed(&points, 3).unwrap();
        let t = spline.parameters().to_vec();
        let mut mesh = Mesh {
            nodes: vec![[-1.0, 0.0], [1.0, 0.0], [0.0, 0.3]],
            node_spacing: vec![0.1; 3],
            triangles: vec![[0, 1, 2]],
            triangle_domain: vec![1],
            neighbors: vec![[NO_NEIGHBOR; 3]],
            ..Mesh::default()
        };
        let edge = CurvedEdge {
            nodes: [0, 1],
            curve: 0,
            parameters: [t[8], t[0]],
        };
        let splines = [spline];
        let curves = Curves {
            splines: &splines,
            frame: &frame,
        };
        // On the curve it would invert the triangle.
        let on_curve = curve_midpoint(&edge, &curves);
        assert!((on_curve[0]).abs() < 1e-3 && (on_curve[1] - 1.0).abs() < 1e-3);
        let counts = make_quadratic(&mut mesh, &[edge], &curves);
        assert_eq!(counts.mid_nodes, 3);
        assert_eq!(counts.curved_mid_nodes, 1);
        assert_eq!(counts.pulled, 1);
        let pulled = mesh.nodes[mesh.triangles6[0][3] as usize];
        assert!(pulled[1] > 0.0 && pulled[1] < 0.3, "{pulled:?}");
        assert!(scaled_jacobian(&triangle6_nodes(&mesh, 0)) >= MIN_SCALED_JACOBIAN);
    }

    #[test]
    fn the_bezier_bound_holds_the_sampled_jacobian() {
        let mut p = straight([0.0, 0.0], [1.0, 0.0], [0.2, 0.9]);
        p[3] = [0.55, -0.12];
        p[4] = [0.7, 0.5];
        p[5] = [0.05, 0.4];
        let c = jacobian_bezier_coefficients(&p);
        let (lo, hi) = (
            c.iter().copied().fold(f64::INFINITY, f64::min),
            c.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        );
        // det J sampled from the shape functions' derivatives.
        for i in 0..=20 {
            for j in 0..=(20 - i) {
                let (x, y) = (f64::from(i) / 20.0, f64::from(j) / 20.0);
                let l = 1.0 - x - y;
                let dx = [
                    -(4.0 * l - 1.0),
                    4.0 * x - 1.0,
                    0.0,
                    4.0 * (l - x),
                    4.0 * y,
                    -4.0 * y,
                ];
                let dy = [
                    -(4.0 * l - 1.0),
                    0.0,
                    4.0 * y - 1.0,
                    -4.0 * x,
                    4.0 * x,
                    4.0 * (l - y),
                ];
                let mut jac = [[0.0; 2]; 2];
                for k in 0..6 {
                    for d in 0..2 {
                        jac[d][0] += p[k][d] * dx[k];
                        jac[d][1] += p[k][d] * dy[k];
                    }
                }
                let det = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
                assert!(
                    det >= lo - 1e-12 && det <= hi + 1e-12,
                    "{det} not in [{lo}, {hi}]"
                );
                if (i, j) == (0, 0) {
                    assert!((det - c[0]).abs() < 1e-12);
                }
            }
        }
    }
}
