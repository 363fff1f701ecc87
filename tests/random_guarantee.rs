//! The angle guarantee on random geometries: 2,000 star-shaped outlines
//! (3 to 16 corners) from a fixed seed, with up to two holes and a well,
//! their spacings drawn log-uniformly over ratios up to 1e7, each meshed
//! with the default options, and one in four also with the paper's direct
//! and pre-test methods.
//!
//! Every default mesh must meet every invariant (`common::verify_mesh`, the
//! minimum node distance left out at corners sharper than 30 degrees); the
//! triangles below 30 degrees away from sharp corners are counted over all
//! of them and must stay within the figure reached (printed with
//! `--nocapture`); the paper's methods are held to valid meshes only.

mod common;

use common::verify_mesh_at_corners;
use psmesh::quality::quality_summary;
use psmesh::{generate, Geometry, InteriorMethod, MeshError, Options};

/// Geometries per run.
const CASES: usize = 2000;

/// Below-bar triangles away from sharp corners over all the default
/// meshes, and meshes that have any, as reached: the guarantee splits no
/// constrained segment yet, so a triangle whose every Steiner point would
/// encroach a boundary edge can stay (see ARCHITECTURE.md).
const BELOW_BAR_REACHED: usize = 60;
const MESHES_BELOW_BAR_REACHED: usize = 30;

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// A star around `centre`: one corner per sector at a random angle inside
/// it, random radii in [r_min, r_max]; counter-clockwise.
fn star(rng: &mut Rng, centre: [f64; 2], r_min: f64, r_max: f64, n: usize) -> Vec<[f64; 2]> {
    let sector = std::f64::consts::TAU / n as f64;
    (0..n)
        .map(|k| {
            let a = sector * (k as f64 + rng.range(0.1, 0.9));
            let r = rng.range(r_min, r_max);
            [centre[0] + r * a.cos(), centre[1] + r * a.sin()]
        })
        .collect()
}

/// Case `k`: the geometry (spacings log-uniform over the case's ratio).
fn case(k: usize) -> Geometry {
    let mut rng = Rng(0x5DEE_CE66_D1CE_5EED ^ (k as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let ratio: f64 = [1.0, 10.0, 1e3, 1e5, 1e7][k % 5];
    let base = rng.range(0.3, 1.5);
    let spacing = |rng: &mut Rng| base / ratio.powf(rng.next());
    let mut g = Geometry::new();
    let n = 3 + (rng.next() * 14.0) as usize;
    let outer = star(&mut rng, [0.0, 0.0], 5.0, 10.0, n);
    let ring: Vec<u32> = outer
        .iter()
        .map(|p| {
            let s = spacing(&mut rng);
            g.add_point(p[0], p[1], s)
        })
        .collect();
    g.add_domain(1).unwrap();
    g.add_ring(1, &ring, None).unwrap();
    // Holes: small stars around two centres that cannot meet each other or
    // the outline (every corner of the outline is at least 5 away).
    let holes = (rng.next() * 3.0) as usize;
    for h in 0..holes {
        let centre = [if h == 0 { -1.6 } else { 1.6 }, rng.range(-0.5, 0.5)];
        let m = 3 + (rng.next() * 6.0) as usize;
        let mut hole = star(&mut rng, centre, 0.3, 1.2, m);
        hole.reverse();
        let ids: Vec<u32> = hole
            .iter()
            .map(|p| {
                let s = spacing(&mut rng);
                g.add_point(p[0], p[1], s)
            })
            .collect();
        g.add_ring(1, &ids, None).unwrap();
    }
    if rng.next() < 0.5 {
        let s = spacing(&mut rng);
        let well = g.add_point(0.0, rng.range(2.0, 2.5), s);
        g.add_embedded_point(well).unwrap();
    }
    g
}

#[test]
fn random_geometries_keep_the_angle_and_every_method_meshes() {
    let (mut meshed, mut below, mut meshes_below) = (0, 0usize, 0usize);
    let mut smallest: f64 = 60.0;
    let mut failures = Vec::new();
    let options = Options {
        threads: 1,
        max_nodes: 200_000,
        ..Options::default()
    };
    for k in 0..CASES {
        let geometry = case(k);
        match generate(&geometry, &options) {
            Ok(mesh) => {
                meshed += 1;
                if let Err(e) = verify_mesh_at_corners(&mesh, &geometry) {
                    failures.push(format!("case {k}: {e}"));
                }
                let s = quality_summary(&mesh, 0);
                below += s.triangles_below_bar_away_from_sharp_corners;
                meshes_below += usize::from(s.triangles_below_bar_away_from_sharp_corners > 0);
                smallest = smallest.min(s.min_angle_away_from_sharp_corners_deg);
            }
            // The budget is the one honest refusal of a valid geometry.
            Err(MeshError::LimitReached { .. }) => {}
            Err(e) => failures.push(format!("case {k}: {e}")),
        }
        if k % 4 == 0 {
            for method in [InteriorMethod::Direct, InteriorMethod::PreTest] {
                let options = Options {
                    method,
                    ..options.clone()
                };
                match generate(&geometry, &options) {
                    Ok(mesh) => {
                        if let Err(e) = verify_mesh_at_corners(&mesh, &geometry) {
                            failures.push(format!("case {k}, {method:?}: {e}"));
                        }
                    }
                    Err(MeshError::LimitReached { .. }) => {}
                    Err(e) => failures.push(format!("case {k}, {method:?}: {e}")),
                }
            }
        }
    }
    println!(
        "{CASES} random geometries (spacing ratios 1 to 1e7): {meshed} meshed with the default \
         options; {below} triangles below 30 degrees away from sharp corners, in {meshes_below} \
         meshes; smallest angle away from sharp corners {smallest:.2}"
    );
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
    assert!(
        meshed >= CASES * 9 / 10,
        "only {meshed} of {CASES} geometries meshed"
    );
    assert!(
        below <= BELOW_BAR_REACHED,
        "{below} triangles below the bar"
    );
    assert!(
        meshes_below <= MESHES_BELOW_BAR_REACHED,
        "{meshes_below} meshes below the bar"
    );
}
