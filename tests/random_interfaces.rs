//! The angle guarantee across interfaces on random geometries: 300 nested
//! star-shaped domains from a fixed seed (an outer domain with one or two
//! inner domains, the second inside the first; one interface in twelve
//! curved), the inner rings' spacings
//! up to 1e3 finer than the outer ring's, so that the interfaces carry the
//! jump of the field, each meshed with the default options.
//!
//! Every mesh must meet every invariant but the minimum node distance
//! (`common::verify_mesh_with`, which the guarantee may break by design);
//! the report's `guarantee_left` must count every triangle below 30
//! degrees away from sharp corners, and their total must stay within the
//! figure reached (printed with `--nocapture`); every eighth case, each
//! domain meshed alone must give the whole run's nodes along its rings and
//! its triangles, and two threads the one thread's mesh.

mod common;

use common::{verify_mesh_with, Rng};
use psmesh::quality::quality_summary;
use psmesh::{generate, Geometry, Mesh, Options};

/// Geometries per run.
const CASES: usize = 300;

/// Triangles below 30 degrees away from sharp corners, over every mesh,
/// as reached: none (without the interface passes, two, in cases 182 and
/// 278, at 29.85 and 16.68 degrees, both on an interface segment).
const BELOW_BAR_REACHED: usize = 0;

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
/// (so inside it; curved one case in twelve), and one case in two a domain 3
/// inside domain 2 (radii in [0.3, 0.8] x domain 2's clearance); the outer
/// ring at the base
/// spacing, each inner ring finer by the case's ratio raised to a uniform
/// power per point.
fn case(k: usize) -> Geometry {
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
    // One case in twelve: the interface is curved (a B-spline through the
    // middle ring's points; no domain 3 inside it then).
    let curved = vec![true; middle_ids.len()];
    let curved = (k % 12 == 6).then_some(curved.as_slice());
    g.add_domain(1).unwrap();
    g.add_ring(1, &outer_ids, None).unwrap();
    g.add_ring(1, &reversed(&middle_ids), curved).unwrap();
    g.add_domain(2).unwrap();
    g.add_ring(2, &middle_ids, curved).unwrap();
    if k % 2 == 1 {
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

/// The bits of the node coordinates along the ring edges of `domain`.
fn ring_nodes(mesh: &Mesh, domain: i32) -> Vec<(u32, u32, [u64; 2], [u64; 2])> {
    let xy = |n: u32| mesh.nodes[n as usize].map(f64::to_bits);
    mesh.boundary_edges
        .iter()
        .filter(|e| e.domain == domain)
        .map(|e| (e.ring, e.edge, xy(e.nodes[0]), xy(e.nodes[1])))
        .collect()
}

#[test]
fn nested_random_domains_keep_the_angle_across_their_interfaces() {
    let options = Options {
        threads: 1,
        max_nodes: 60_000,
        ..Options::default()
    };
    let cases: usize = std::env::var("PSMESH_RANDOM_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(CASES);
    let (mut meshed, mut below, mut left, mut meshes_below) = (0, 0usize, 0usize, 0usize);
    let mut unreported = 0usize;
    let mut smallest: f64 = 60.0;
    let mut failures = Vec::new();
    for k in 0..cases {
        let geometry = case(k);
        let mesh = match generate(&geometry, &options) {
            Ok(mesh) => mesh,
            Err(psmesh::MeshError::LimitReached { stage, .. }) if stage != "quality guarantee" => {
                continue
            }
            Err(e) => {
                failures.push(format!("case {k}: {e}"));
                continue;
            }
        };
        meshed += 1;
        if let Err(e) = verify_mesh_with(&mesh, &geometry, false) {
            failures.push(format!("case {k}: {e}"));
        }
        if k % 12 == 6 {
            // On the curved interface the mid-edge nodes of its split
            // pieces go on the curve, once for both sides.
            let order2 = Options {
                element_order: 2,
                ..options.clone()
            };
            if let Err(e) = generate(&geometry, &order2) {
                failures.push(format!("case {k}, order 2: {e}"));
            }
        }
        if mesh.report.budget_exhausted {
            continue;
        }
        let s = quality_summary(&mesh, 0);
        let here = s.triangles_below_bar_away_from_sharp_corners;
        unreported += here.saturating_sub(mesh.report.guarantee_left);
        below += here;
        left += mesh.report.guarantee_left;
        meshes_below += usize::from(here > 0);
        if here > 0 {
            println!(
                "case {k}: {here} below 30 degrees away from sharp corners (smallest {:.2}), {} in guarantee_left",
                s.min_angle_away_from_sharp_corners_deg, mesh.report.guarantee_left
            );
        }
        smallest = smallest.min(s.min_angle_away_from_sharp_corners_deg);
        if k % 8 == 0 {
            for domain in &geometry.domains {
                let alone = generate(
                    &geometry,
                    &Options {
                        domains: vec![domain.id],
                        ..options.clone()
                    },
                )
                .unwrap_or_else(|e| panic!("case {k}, domain {} alone: {e}", domain.id));
                if ring_nodes(&alone, domain.id) != ring_nodes(&mesh, domain.id)
                    || alone.domain_mesh(domain.id).map(|m| m.triangles)
                        != mesh.domain_mesh(domain.id).map(|m| m.triangles)
                {
                    failures.push(format!(
                        "case {k}: domain {} alone differs from the whole run",
                        domain.id
                    ));
                }
            }
            let two = generate(
                &geometry,
                &Options {
                    threads: 2,
                    ..options.clone()
                },
            )
            .unwrap_or_else(|e| panic!("case {k}, two threads: {e}"));
            if two.nodes != mesh.nodes || two.triangles != mesh.triangles {
                failures.push(format!("case {k}: two threads differ from one"));
            }
        }
    }
    println!(
        "{cases} nested random geometries: {meshed} meshed; {below} triangles below 30 degrees \
         away from sharp corners, in {meshes_below} meshes ({left} in the reports' \
         guarantee_left, {unreported} not); smallest angle away from sharp corners {smallest:.2}"
    );
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
    assert!(meshed >= cases * 3 / 4, "only {meshed} of {cases} meshed");
    assert_eq!(
        unreported, 0,
        "triangles below the bar the report does not count"
    );
    assert!(
        below == BELOW_BAR_REACHED,
        "{below} triangles below the bar away from sharp corners, in {meshes_below} meshes \
         (smallest {smallest:.2} degrees)"
    );
}
