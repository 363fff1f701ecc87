//! Randomised robustness: star-shaped polygons with random graded spacing
//! (and sometimes a hole) must mesh and meet every invariant; geometries with
//! random garbage (indices, rings, spacings) must be refused with a typed
//! error, never a panic. Seeds are fixed, so a failure reproduces.

mod common;

use common::{verify_mesh, verify_mesh_with};
use psmesh::{generate, Geometry, MeshError, Options};

struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64) / ((1u64 << 53) as f64)
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// A ring star-shaped from `centre`: one corner per sector of 360/n degrees
/// at a random angle inside it (so no gap reaches 180 degrees), random radii.
fn star(rng: &mut Lcg, centre: [f64; 2], r_min: f64, r_max: f64, n: usize) -> Vec<[f64; 2]> {
    let sector = std::f64::consts::TAU / n as f64;
    (0..n)
        .map(|k| {
            let a = sector * (k as f64 + rng.range(0.1, 0.9));
            let r = rng.range(r_min, r_max);
            [centre[0] + r * a.cos(), centre[1] + r * a.sin()]
        })
        .collect()
}

#[test]
fn random_star_polygons_mesh_and_meet_every_invariant() {
    let mut rng = Lcg(20261212);
    let mut meshed = 0;
    let mut distance_checked = 0;
    for case in 0..200 {
        let n = 3 + (rng.next() * 14.0) as usize;
        let outer = star(&mut rng, [0.0, 0.0], 4.0, 10.0, n);
        if outer.len() < 3 {
            continue;
        }
        let mut geometry = Geometry::new();
        let mut ring = Vec::new();
        let base = rng.range(0.2, 1.2);
        for p in &outer {
            ring.push(geometry.add_point(p[0], p[1], base * rng.range(1.0, 2.0)));
        }
        geometry.add_domain(1).unwrap();
        geometry.add_ring(1, &ring, None).unwrap();
        // Distance from the centre to the nearest outer edge: a hole of radius
        // below it lies inside.
        let clearance = (0..outer.len())
            .map(|k| {
                let (a, b) = (outer[k], outer[(k + 1) % outer.len()]);
                let cross = (a[0] * b[1] - a[1] * b[0]).abs();
                cross / ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt()
            })
            .fold(f64::INFINITY, f64::min);
        if case % 3 == 0 && clearance > 3.0 {
            // A hole well inside the kernel of the star (radius < 4).
            let corners = 3 + (rng.next() * 6.0) as usize;
            let hole = star(&mut rng, [0.0, 0.0], 1.0, 2.5, corners);
            if hole.len() >= 3 {
                let mut ring = Vec::new();
                for p in hole.iter().rev() {
                    ring.push(geometry.add_point(p[0], p[1], base * rng.range(1.0, 2.0)));
                }
                geometry.add_ring(1, &ring, None).unwrap();
            }
        }
        // Data points closer than half their spacing would break the
        // minimum-distance invariant by themselves: cap each spacing.
        let positions: Vec<[f64; 2]> = geometry.points.iter().map(|p| [p.x, p.y]).collect();
        for (i, p) in geometry.points.iter_mut().enumerate() {
            let nearest = positions
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(_, q)| ((q[0] - p.x).powi(2) + (q[1] - p.y).powi(2)).sqrt())
                .fold(f64::INFINITY, f64::min);
            p.spacing = p.spacing.min(1.9 * nearest);
        }
        geometry.name = format!("random star {case}");
        let mesh = match generate(&geometry, &Options::default()) {
            Ok(mesh) => mesh,
            Err(MeshError::Geometry(e)) => panic!("case {case}: a star polygon was refused: {e}"),
            Err(e) => panic!("case {case}: {e}"),
        };
        // The minimum-distance invariant holds where corners are blunt and the
        // spacing grades gently: eq. (6) interpolates the spacing linearly,
        // so with a spacing ratio above 2 along an edge a piece next to the
        // coarse end can be shorter than half its end's spacing.
        let spacings = geometry.points.iter().map(|p| p.spacing);
        let ratio = spacings.clone().fold(0.0, f64::max) / spacings.fold(f64::INFINITY, f64::min);
        let blunt = common::sharpest_corner_deg(&geometry) >= 30.0 && ratio <= 2.0;
        if let Err(text) = verify_mesh_with(&mesh, &geometry, blunt) {
            panic!("case {case}: {text}");
        }
        meshed += 1;
        distance_checked += usize::from(blunt);
    }
    assert!(meshed >= 190, "only {meshed} cases meshed");
    println!("{meshed} meshed, minimum distance checked on {distance_checked}");
    assert!(
        distance_checked >= 30,
        "minimum distance checked on {distance_checked} cases only"
    );
}

#[test]
fn random_garbage_is_refused_without_panicking() {
    let mut rng = Lcg(7);
    let mut refused = 0;
    for _ in 0..300 {
        let mut geometry = Geometry::new();
        let points = 2 + (rng.next() * 8.0) as usize;
        for _ in 0..points {
            let spacing = match (rng.next() * 6.0) as u32 {
                0 => -1.0,
                1 => 0.0,
                2 => f64::NAN,
                _ => rng.range(0.05, 2.0),
            };
            geometry.add_point(rng.range(-5.0, 5.0), rng.range(-5.0, 5.0), spacing);
        }
        let _ = geometry.add_domain(1 + (rng.next() * 2.0) as i32);
        let len = (rng.next() * 7.0) as usize;
        let ring: Vec<u32> = (0..len)
            .map(|_| (rng.next() * (points as f64 + 1.0)) as u32)
            .collect();
        let _ = geometry.add_ring(1, &ring, None);
        match generate(&geometry, &Options::default()) {
            Ok(mesh) => {
                // A random ring can be valid; then the mesh must be too.
                if let Err(text) = verify_mesh(&mesh, &geometry) {
                    panic!("{text}");
                }
            }
            Err(e) => {
                assert!(!e.to_string().is_empty());
                refused += 1;
            }
        }
    }
    assert!(refused > 100, "only {refused} refused");
}
