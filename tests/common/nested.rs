//! Nested star-shaped domains from a seed: the random geometries of
//! `tests/random_interfaces.rs`, whose interfaces carry a jump of the
//! spacing field of up to 1e3, also read by `tests/curves.rs` for the
//! split of a curved interface.

use super::Rng;
use psmesh::Geometry;

/// A star around the origin: one corner per sector at a random angle
/// inside it, random radii in [r_min, r_max]; counter-clockwise.
fn star(rng: &mut Rng, r_min: f64, r_max: f64, n: usize) -> Vec<[f64; 2]> {
    let sector = std::f64::consts::TAU / n as f64;
    (0..n)
        .map(|k| {
            let a = sector * (k as f64 + rng.range(0.1, 0.9));
            let r = rng.range(r_min, r_max);
            [r * a.cos(), r * a.sin()]
        })
        .collect()
}

/// The distance from the origin to the nearest edge of the ring `points`:
/// a star of radii below it lies inside.
fn clearance(points: &[[f64; 2]]) -> f64 {
    let n = points.len();
    (0..n)
        .map(|i| {
            let (a, b) = (points[i], points[(i + 1) % n]);
            let d = [b[0] - a[0], b[1] - a[1]];
            let l2 = d[0] * d[0] + d[1] * d[1];
            let t = (-(a[0] * d[0] + a[1] * d[1]) / l2).clamp(0.0, 1.0);
            let p = [a[0] + t * d[0], a[1] + t * d[1]];
            (p[0] * p[0] + p[1] * p[1]).sqrt()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Case `k`: domain 1 a star of radii in [5, 10] with a hole, the ring of
/// domain 2, a star of radii in [0.3, 0.8] x the outer ring's clearance
/// (so inside it; with `curved`, a B-spline through its points), and, when
/// the interface is straight, one case in two a domain 3
/// inside domain 2 (radii in [0.3, 0.8] x domain 2's clearance); the outer
/// ring at the base
/// spacing, each inner ring finer by the case's ratio raised to a uniform
/// power per point.
pub fn nested_stars(k: usize, curved: bool) -> Geometry {
    let mut rng = Rng(0xA5A5_5A5A_1234_5678 ^ (k as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let ratio: f64 = [1.0, 10.0, 100.0, 1e3][k % 4];
    let base = rng.range(0.4, 1.5);
    let mut g = Geometry::new();
    let ring_of = |g: &mut Geometry, rng: &mut Rng, points: &[[f64; 2]], fine: bool| {
        points
            .iter()
            .map(|p| {
                let s = if fine {
                    base / ratio.powf(rng.next())
                } else {
                    base * rng.range(1.0, 2.0)
                };
                g.add_point(p[0], p[1], s)
            })
            .collect::<Vec<u32>>()
    };
    let n = 4 + (rng.next() * 10.0) as usize;
    let outer = star(&mut rng, 5.0, 10.0, n);
    let n = 4 + (rng.next() * 10.0) as usize;
    let c = clearance(&outer);
    let middle = star(&mut rng, 0.3 * c, 0.8 * c, n);
    let outer_ids = ring_of(&mut g, &mut rng, &outer, false);
    let middle_ids = ring_of(&mut g, &mut rng, &middle, true);
    let reversed = |ids: &[u32]| ids.iter().rev().copied().collect::<Vec<u32>>();
    let curved_edges = vec![true; middle_ids.len()];
    let curved = curved.then_some(curved_edges.as_slice());
    g.add_domain(1).unwrap();
    g.add_ring(1, &outer_ids, None).unwrap();
    g.add_ring(1, &reversed(&middle_ids), curved).unwrap();
    g.add_domain(2).unwrap();
    g.add_ring(2, &middle_ids, curved).unwrap();
    if curved.is_none() && k % 2 == 1 {
        let n = 4 + (rng.next() * 8.0) as usize;
        let c = clearance(&middle);
        let inner = star(&mut rng, 0.3 * c, 0.8 * c, n);
        let inner_ids = ring_of(&mut g, &mut rng, &inner, true);
        g.add_ring(2, &reversed(&inner_ids), None).unwrap();
        g.add_domain(3).unwrap();
        g.add_ring(3, &inner_ids, None).unwrap();
    }
    g.name = format!("nested stars {k}");
    g
}
