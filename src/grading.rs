//! Spacing gradation (as JIGSAW's and Gmsh's size-field smoothing): after
//! the boundary stage, every vertex's spacing is lowered to
//! `min over vertices j of (h_j + g * d(i, j))`, `d` the length of the
//! shortest path along the table's edges, so that along every edge
//! `|h_a - h_b| <= g * |a - b|`. A fine spacing (a well) then grows away
//! from its point in steps of at most `g` per unit distance, instead of in
//! one jump to the coarse spacing beside it; the interior methods follow
//! because they interpolate the vertex spacings.
//!
//! The pass is Dijkstra's, from the smallest spacings outwards: O(E log V),
//! deterministic (ties broken by vertex id). Only spacings are lowered;
//! positions never change.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use crate::triangulation::{Triangulation, VertexKind};

/// Lowers the spacing of the vertices of `tri`'s live triangles so that
/// `h_a <= h_b + gradation * |a - b|` holds along every edge; returns how
/// many spacings were lowered. `gradation` <= 0 (off) changes nothing.
pub fn grade_spacing(tri: &mut Triangulation, gradation: f64) -> usize {
    grade(tri, gradation, false)
}

/// True when no edge of a live triangle lets a spacing be lowered: for
/// every side (u, v) whose end u may change, h(u) <= h(v) + g |uv|. Then no
/// path can lower h(u) either (sum the inequalities along it), so the
/// grading would change nothing.
fn is_graded(tri: &Triangulation, gradation: f64, interior_only: bool) -> bool {
    tri.live_triangles().all(|t| {
        let v = tri.triangle(t).v;
        (0..3).all(|k| {
            let (a, b) = (v[k], v[(k + 1) % 3]);
            let bound = gradation * tri.point(a).distance(tri.point(b));
            let may_lower = |u: u32| !interior_only || tri.kind(u) == VertexKind::Interior;
            (!may_lower(a) || tri.spacing(a) <= tri.spacing(b) + bound)
                && (!may_lower(b) || tri.spacing(b) <= tri.spacing(a) + bound)
        })
    })
}

fn grade(tri: &mut Triangulation, gradation: f64, interior_only: bool) -> usize {
    if gradation <= 0.0 {
        return 0;
    }
    if is_graded(tri, gradation, interior_only) {
        return 0; // nothing to lower: skip the adjacency and the heap
    }
    let n = tri.vertex_count();
    // The edges of the live triangles as a compressed adjacency list (each
    // undirected edge listed from both ends; an interior edge twice from
    // each, which costs a repeated relaxation and nothing else).
    let mut degree = vec![0u32; n + 1];
    for t in tri.live_triangles() {
        for &v in &tri.triangle(t).v {
            degree[v as usize + 1] += 2;
        }
    }
    for i in 0..n {
        degree[i + 1] += degree[i];
    }
    let start = degree;
    let mut fill: Vec<u32> = start[..n].to_vec();
    let mut neighbours = vec![0u32; start[n] as usize];
    for t in tri.live_triangles() {
        let v = tri.triangle(t).v;
        for k in 0..3 {
            let (a, b, c) = (v[k], v[(k + 1) % 3], v[(k + 2) % 3]);
            let slot = &mut fill[a as usize];
            neighbours[*slot as usize] = b;
            neighbours[*slot as usize + 1] = c;
            *slot += 2;
        }
    }

    // Spacings are positive and finite, so their bit patterns order as the
    // values do: (bits, id) is a total, deterministic key.
    let mut h: Vec<f64> = (0..n as u32).map(|v| tri.spacing(v)).collect();
    let mut done = vec![false; n];
    let mut heap: BinaryHeap<Reverse<(u64, u32)>> = (0..n as u32)
        .filter(|&v| start[v as usize] < start[v as usize + 1])
        .map(|v| Reverse((h[v as usize].to_bits(), v)))
        .collect();
    let mut lowered = vec![false; n];
    while let Some(Reverse((bits, v))) = heap.pop() {
        let vi = v as usize;
        if done[vi] || bits != h[vi].to_bits() {
            continue;
        }
        done[vi] = true;
        let p = tri.point(v);
        for &u in &neighbours[start[vi] as usize..start[vi + 1] as usize] {
            let ui = u as usize;
            if done[ui] || (interior_only && tri.kind(u) != VertexKind::Interior) {
                continue;
            }
            let candidate = h[vi] + gradation * p.distance(tri.point(u));
            if candidate < h[ui] {
                h[ui] = candidate;
                lowered[ui] = true;
                heap.push(Reverse((candidate.to_bits(), u)));
            }
        }
    }
    let mut count = 0;
    for v in 0..n {
        if lowered[v] {
            tri.set_spacing(v as u32, h[v]);
            count += 1;
        }
    }
    count
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    #[test]
    fn every_edge_is_graded_and_only_spacings_fall() {
        let mut tri = Triangulation::with_bounds(DVec2::new(0.0, 0.0), DVec2::new(10.0, 10.0));
        for (k, s) in [0.01, 3.0, 3.0, 3.0, 3.0].into_iter().enumerate() {
            let p = DVec2::new(1.0 + 2.0 * k as f64, 1.0 + 1.5 * k as f64);
            let v = tri.push_vertex(p, s, VertexKind::Input);
            tri.insert_vertex(v).unwrap();
        }
        let before: Vec<f64> = (0..tri.vertex_count() as u32)
            .map(|v| tri.spacing(v))
            .collect();
        let points = tri.points().to_vec();
        assert!(grade_spacing(&mut tri, 0.3) > 0);
        assert_eq!(tri.points(), &points[..]);
        for t in tri.live_triangles() {
            let v = tri.triangle(t).v;
            for k in 0..3 {
                let (a, b) = (v[k], v[(k + 1) % 3]);
                let d = tri.point(a).distance(tri.point(b));
                assert!(tri.spacing(a) <= tri.spacing(b) + 0.3 * d * (1.0 + 1e-12));
            }
        }
        for (v, &s) in before.iter().enumerate() {
            assert!(tri.spacing(v as u32) <= s);
        }
        // Off changes nothing.
        let graded: Vec<f64> = (0..tri.vertex_count() as u32)
            .map(|v| tri.spacing(v))
            .collect();
        assert_eq!(grade_spacing(&mut tri, 0.0), 0);
        assert_eq!(grade_spacing(&mut tri, 0.3), 0);
        let again: Vec<f64> = (0..tri.vertex_count() as u32)
            .map(|v| tri.spacing(v))
            .collect();
        assert_eq!(graded, again);
    }
}
