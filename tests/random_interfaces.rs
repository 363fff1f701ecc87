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

use common::nested::nested_stars;
use common::verify_mesh_with;
use psmesh::quality::quality_summary;
use psmesh::{generate, Mesh, Options};

/// Geometries per run.
const CASES: usize = 300;

/// Triangles below 30 degrees away from sharp corners, over every mesh,
/// as reached: none (without the interface passes, two, in cases 182 and
/// 278, at 29.85 and 16.68 degrees, both on an interface segment).
const BELOW_BAR_REACHED: usize = 0;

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
        let geometry = nested_stars(k, k % 12 == 6);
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
