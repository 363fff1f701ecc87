//! Several sub-domains (III.G): meshed in parallel with a bitwise identical
//! result for any thread count, meshed as subsets with exactly the
//! whole-model run's interface nodes and elements, conforming on every
//! shared edge, and refined where the spacing asks (paper IV, Fig. 10).

mod common;

use common::*;
use psmesh::{Geometry, Mesh, MeshError, Options};

const MULTI_DOMAIN: &[&str] = &[
    "nested_three.json",
    "curved_two_domains.json",
    "nine_domains.json",
    "aquifer_utm.json",
];

fn mesh_with(geometry: &Geometry, options: &Options) -> Mesh {
    psmesh::generate(geometry, options).unwrap_or_else(|e| panic!("{}: {e}", geometry.name))
}

fn threads(n: usize) -> Options {
    Options {
        threads: n,
        ..Options::default()
    }
}

/// Every f64 by its bits, every index as is.
fn bitwise_equal(a: &Mesh, b: &Mesh) -> bool {
    let bits = |m: &Mesh| -> Vec<u64> {
        m.nodes
            .iter()
            .flat_map(|p| p.map(f64::to_bits))
            .chain(m.node_spacing.iter().map(|s| s.to_bits()))
            .collect()
    };
    bits(a) == bits(b)
        && a.triangles == b.triangles
        && a.neighbors == b.neighbors
        && a.triangle_domain == b.triangle_domain
        && a.boundary_edges == b.boundary_edges
}

/// `mesh(1)` and `mesh(n)` for n = 2, 4, 8 are bitwise the same mesh.
fn same_for_2_4_and_8_threads(label: &str, mesh: impl Fn(usize) -> Mesh) {
    let one = mesh(1);
    for n in [2, 4, 8] {
        assert!(
            bitwise_equal(&one, &mesh(n)),
            "{label}: {n} threads differ from 1"
        );
    }
}

#[test]
fn one_two_four_and_eight_threads_give_bitwise_identical_meshes() {
    let mut cases = shared_case_names();
    cases.sort();
    for file in cases {
        let geometry = shared_case(&file);
        same_for_2_4_and_8_threads(&file, |n| mesh_with(&geometry, &threads(n)));
        let quality = Options {
            method: psmesh::InteriorMethod::Quality,
            threads: 1,
            ..Options::default()
        };
        let q1 = mesh_with(&geometry, &quality);
        let q4 = mesh_with(
            &geometry,
            &Options {
                threads: 4,
                ..quality.clone()
            },
        );
        assert!(
            bitwise_equal(&q1, &q4),
            "{file}: quality method, 4 threads differ from 1"
        );
    }
}

/// The cases where the worker threads have work to share: every
/// multi-domain case with 2, 4 and 8 worker threads, bitwise the one-thread
/// mesh (the part of the test above that tsan/run.sh runs under
/// ThreadSanitizer, where meshing every shared case four times takes too
/// long).
#[test]
fn two_four_and_eight_worker_threads_on_every_multi_domain_case() {
    let mut cases = 0;
    for file in MULTI_DOMAIN {
        let geometry = shared_case(file);
        if geometry.domains.len() < 2 {
            continue;
        }
        cases += 1;
        same_for_2_4_and_8_threads(file, |n| mesh_with(&geometry, &threads(n)));
    }
    assert!(cases >= 3, "only {cases} multi-domain cases");
}

/// One domain alone with threads to spare: its smoothing sweeps its
/// blocks' inner nodes on the spare threads (`smooth::smooth_worst`,
/// `smooth::optimize_angles`), and the mesh is bitwise the one-thread mesh
/// with 2, 4 and 8 (the part tsan/run.sh runs under ThreadSanitizer for the
/// threads inside a domain). ratio_holes at its own spacing has 11,696
/// nodes (blocks of 2,048), at 0.5 of it over 16,384 (blocks of 4,096), and
/// both have enough stars below the bar to take that path in both passes;
/// the flange's at 0.4 (96,000 triangles, 49,000 nodes) is large enough
/// for the flips' scan and the final spacings on threads too.
#[test]
fn one_domain_smooths_on_spare_threads_with_the_one_thread_mesh() {
    for (file, factor) in [
        ("ratio_holes.json", 1.0),
        ("ratio_holes.json", 0.5),
        ("flange.json", 0.4),
    ] {
        let geometry = shared_case(file);
        assert_eq!(geometry.domains.len(), 1, "{file}");
        same_for_2_4_and_8_threads(&format!("{file} x{factor}"), |n| {
            let options = Options {
                spacing_factor: factor,
                ..threads(n)
            };
            mesh_with(&geometry, &options)
        });
    }
}

#[test]
fn each_domain_meshed_alone_matches_the_whole_model_run() {
    for file in [
        "nested_three.json",
        "nine_domains.json",
        "curved_two_domains.json",
    ] {
        let geometry = shared_case(file);
        let whole = mesh_default(&geometry);
        for domain in &geometry.domains {
            let alone = mesh_with(
                &geometry,
                &Options {
                    domains: vec![domain.id],
                    ..Options::default()
                },
            );
            assert!(alone.triangle_domain.iter().all(|&d| d == domain.id));
            // Interface nodes: bitwise the same, in the same order along
            // every ring edge of the domain.
            assert_eq!(
                ring_edge_nodes(&alone, domain.id),
                ring_edge_nodes(&whole, domain.id),
                "{file}: domain {} alone differs along its rings",
                domain.id
            );
            // Elements: the same after renumbering.
            let a = alone.domain_mesh(domain.id).unwrap();
            let w = whole.domain_mesh(domain.id).unwrap();
            let bits = |m: &psmesh::DomainMesh| -> Vec<[u64; 2]> {
                m.nodes.iter().map(|p| p.map(f64::to_bits)).collect()
            };
            assert_eq!(bits(&a), bits(&w), "{file}: domain {} nodes", domain.id);
            assert_eq!(
                a.triangles, w.triangles,
                "{file}: domain {} triangles",
                domain.id
            );
        }
        // A subset of two domains: the union of the two alone.
        if geometry.domains.len() >= 2 {
            let ids = vec![geometry.domains[0].id, geometry.domains[1].id];
            let pair = mesh_with(
                &geometry,
                &Options {
                    domains: ids.clone(),
                    ..Options::default()
                },
            );
            for id in ids {
                assert_eq!(
                    pair.domain_mesh(id).unwrap().triangles,
                    whole.domain_mesh(id).unwrap().triangles
                );
            }
        }
    }
}

#[test]
fn unknown_or_repeated_subset_domains_are_refused() {
    let geometry = shared_case("nested_three.json");
    for domains in [vec![99], vec![1, 1]] {
        let error = psmesh::generate(
            &geometry,
            &Options {
                domains,
                ..Options::default()
            },
        )
        .unwrap_err();
        assert!(
            matches!(
                error,
                MeshError::InvalidOption {
                    name: "domains",
                    ..
                }
            ),
            "{error}"
        );
    }
}

#[test]
fn multi_domain_cases_conform_on_every_interface() {
    for file in MULTI_DOMAIN {
        let geometry = shared_case(file);
        let mesh = mesh_default(&geometry);
        // Areas per domain, orientation, links, open edges = outer and hole
        // boundaries, input edges as chains, Euler, Delaunay.
        verify_mesh(&mesh, &geometry).unwrap_or_else(|e| panic!("{e}"));
        // Every edge has at most two triangles.
        let mut count: std::collections::HashMap<(u32, u32), u32> = Default::default();
        for t in &mesh.triangles {
            for i in 0..3 {
                let (a, b) = (t[i], t[(i + 1) % 3]);
                *count.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        assert!(count.values().all(|&c| c <= 2), "{file}");
        // Along every interface the two sides' node sequences are identical.
        let valid = geometry.validate().unwrap();
        for edge in valid.edges.iter().filter(|e| e.uses.len() == 2) {
            let side = |u: &psmesh::geometry::EdgeUse| -> Vec<[u32; 2]> {
                mesh.boundary_edges
                    .iter()
                    .filter(|b| (b.domain, b.ring, b.edge) == (u.domain, u.ring, u.edge))
                    .map(|b| b.nodes)
                    .collect()
            };
            let first = side(&edge.uses[0]);
            let mut second: Vec<[u32; 2]> = side(&edge.uses[1])
                .into_iter()
                .map(|[a, b]| [b, a])
                .collect();
            second.reverse();
            assert_eq!(first, second, "{file}: edge {}-{}", edge.a, edge.b);
        }
    }
}

#[test]
fn nine_domains_refines_at_a_point_along_an_edge_and_along_a_curve() {
    let geometry = shared_case("nine_domains.json");
    let mesh = mesh_default(&geometry);
    let node = |x: f64, y: f64| mesh.nodes.iter().position(|p| *p == [x, y]);
    // A node exactly at (1, 1), every incident edge shorter than 2 x 0.01.
    let centre = node(1.0, 1.0).expect("a node at (1, 1)") as u32;
    let mut incident = 0;
    let mut longest = 0.0f64;
    for t in &mesh.triangles {
        if let Some(i) = t.iter().position(|&n| n == centre) {
            for other in [t[(i + 1) % 3], t[(i + 2) % 3]] {
                let [x, y] = mesh.nodes[other as usize];
                longest = longest.max((x - 1.0).hypot(y - 1.0));
                incident += 1;
            }
        }
    }
    assert!(
        incident >= 6 && longest < 2.0 * 0.01,
        "{incident} edges, longest {longest}"
    );
    // The edge from (3, 0) to (3, 1): pieces within [0.7, 1.3] x 0.02.
    let valid = geometry.validate().unwrap();
    let pieces_of = |a: usize, b: usize| -> Vec<f64> {
        let e = valid
            .edges
            .iter()
            .find(|e| {
                (e.a as usize, e.b as usize) == (a, b) || (e.a as usize, e.b as usize) == (b, a)
            })
            .unwrap();
        let u = e.uses[0];
        mesh.boundary_edges
            .iter()
            .filter(|x| (x.domain, x.ring, x.edge) == (u.domain, u.ring, u.edge))
            .map(|x| {
                let [p, q] = x.nodes.map(|n| mesh.nodes[n as usize]);
                (p[0] - q[0]).hypot(p[1] - q[1])
            })
            .collect()
    };
    let right = pieces_of(9, 10);
    assert!(
        right
            .iter()
            .all(|&l| (0.7 * 0.02..=1.3 * 0.02).contains(&l)),
        "{right:?}"
    );
    // The curved top boundary: pieces within [0.7, 1.3] x 0.03, and a node
    // exactly at each special corner point where its segments meet.
    for segment in &valid.segmentation.curved {
        for w in segment.points.windows(2) {
            let pieces = pieces_of(w[0] as usize, w[1] as usize);
            assert!(
                pieces
                    .iter()
                    .all(|&l| (0.7 * 0.03..=1.3 * 0.03).contains(&l)),
                "{:?}: {pieces:?}",
                segment.points
            );
        }
    }
    for corner in [20usize, 21] {
        let p = valid.points[corner];
        assert!(node(p.x, p.y).is_some(), "special corner point {corner}");
    }
}
