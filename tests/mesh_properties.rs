//! Mesh invariants on the shared cases `square` and `concave_slots` and on the
//! project's own `square_with_square_hole`, meshed with `Options::default()`:
//! orientation, neighbour links, boundary edges, input edges as chains, area,
//! Euler characteristic, local Delaunay property, minimum node distance
//! (issue 2, "Tests that must exist and pass"); lost-edge recovery on the
//! project's own `staggered_slot`; spacing conformance on `square`.
//!
//! Run with `--nocapture` to see the quality figures each test prints.

#[path = "common/checker_tests.rs"]
mod checker_tests;
mod common;

use std::collections::BTreeSet;

use common::*;
use psmesh::quality::{mesh_quality, min_angle_histogram};
use psmesh::{Geometry, Mesh};

/// Meshes `geometry`, prints its report and quality, and asserts every invariant.
fn mesh_and_verify(geometry: &Geometry) -> Mesh {
    let mesh = mesh_default(geometry);
    let quality = mesh_quality(&mesh);
    println!("{}: {:?}", geometry.name, mesh.report);
    println!("{}: {quality}", geometry.name);
    println!(
        "{}: min-angle histogram (10 degree bins) {:?}",
        geometry.name,
        min_angle_histogram(&mesh, 6)
    );
    if let Err(text) = common::verify_mesh_by_design(&mesh, geometry, &geometry.name) {
        panic!("{text}");
    }
    assert_eq!(quality.degenerate_triangles, 0);
    assert_eq!(quality.inverted_triangles, 0);
    assert_eq!(mesh.report.nodes, mesh.nodes.len(), "report.nodes");
    assert_eq!(
        mesh.report.triangles,
        mesh.triangles.len(),
        "report.triangles"
    );
    mesh
}

#[test]
fn square_meets_every_invariant() {
    let geometry = shared_case("square.json");
    let mesh = mesh_and_verify(&geometry);
    // Unit square at spacing 0.05: equilateral triangles of side 0.05 would
    // give 1 / (sqrt(3) / 4 * 0.05^2) ~ 924; a count far off that is not
    // spacing-controlled.
    assert!(
        (400..2000).contains(&mesh.triangles.len()),
        "{} triangles",
        mesh.triangles.len()
    );
}

#[test]
fn concave_slots_meets_every_invariant() {
    mesh_and_verify(&shared_case("concave_slots.json"));
}

#[test]
fn square_with_square_hole_meets_every_invariant() {
    let geometry = data_case("square_with_square_hole.json");
    assert_eq!(count_holes(&geometry), 1);
    let mesh = mesh_and_verify(&geometry);
    // No triangle inside the hole (0.7..1.3)^2: area and Euler already say
    // so globally; this names the offender.
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let c = tri.iter().fold([0.0, 0.0], |c, &v| {
            let p = mesh.nodes[v as usize];
            [c[0] + p[0] / 3.0, c[1] + p[1] / 3.0]
        });
        let inside = (0.7..1.3).contains(&c[0]) && (0.7..1.3).contains(&c[1]);
        assert!(
            !inside,
            "triangle {t} {tri:?} has its centroid {c:?} in the hole"
        );
    }
}

/// Three nested sub-domains with shared rings (beyond issue 2's list, but
/// straight-edged, so every checker applies): interface edges must be listed
/// once per domain in opposite directions and have triangles on both sides.
#[test]
fn nested_three_meets_every_invariant() {
    let geometry = shared_case("nested_three.json");
    assert_eq!(count_holes(&geometry), 0);
    let mesh = mesh_and_verify(&geometry);
    let domains: BTreeSet<i32> = mesh.triangle_domain.iter().copied().collect();
    let expected: BTreeSet<i32> = geometry.domains.iter().map(|d| d.id).collect();
    assert_eq!(domains, expected);
}

/// Boundary integrity on a case whose edges are lost: all eight input edges
/// come back as chains of mesh edges, every pseudo-point is either removed
/// by a removal mode or kept, and the mesh meets every invariant.
fn assert_recovered(geometry: &Geometry, input_edges: u32) -> Mesh {
    let mesh = mesh_and_verify(geometry);
    let report = &mesh.report;
    println!(
        "{}: lost edges {}, pseudo-points added {}, removed {}, left {}",
        geometry.name,
        report.lost_edges,
        report.pseudo_points_added,
        report.pseudo_points_removed,
        report.pseudo_points_left
    );
    assert_eq!(
        report.pseudo_points_added,
        report.pseudo_points_removed + report.pseudo_points_left,
        "pseudo-points added = removed + left"
    );
    // All input edges are in the final mesh as chains of mesh edges ...
    if let Err(text) = check_input_edges_present(&mesh, geometry) {
        panic!("{text}");
    }
    let edges: BTreeSet<(i32, u32, u32)> = mesh
        .boundary_edges
        .iter()
        .map(|e| (e.domain, e.ring, e.edge))
        .collect();
    let expected: BTreeSet<(i32, u32, u32)> = (0..input_edges).map(|k| (1, 0, k)).collect();
    assert_eq!(edges, expected, "boundary edges by (domain, ring, edge)");
    // ... and the whole boundary is closed: open edges == listed edges.
    if let Err(text) = check_open_edges_are_boundary(&mesh) {
        panic!("{text}");
    }
    mesh
}

/// `concave_slots`: all 12 input edges are in the final mesh. The paper's
/// boundary rule (eq. (5) and eq. (6)) splits the two walls of each slot in step, so
/// every boundary piece already has an empty diametral circle and no edge
/// is lost on this case (the report's count is printed); the lost-edge path
/// is exercised by `staggered_slot_loses_and_recovers_edges`.
#[test]
fn concave_slots_keeps_all_12_input_edges() {
    let geometry = shared_case("concave_slots.json");
    assert_recovered(&geometry, 12);
}

/// The project's own `staggered_slot` case loses boundary edges after
/// boundary-point insertion; they are recovered by pseudo-points (III.E.1)
/// and the pseudo-points removed again where a removal mode is valid.
#[test]
fn staggered_slot_loses_and_recovers_edges() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/staggered_slot.json"
    ))
    .unwrap();
    let geometry = Geometry::from_json_str(&text).unwrap();
    let mesh = assert_recovered(&geometry, 8);
    assert!(
        mesh.report.lost_edges > 0,
        "no edge was lost: {:?}",
        mesh.report
    );
    assert!(
        mesh.report.pseudo_points_added > 0,
        "no pseudo-point added: {:?}",
        mesh.report
    );
}

/// The slot of `staggered_slot` filled by a second domain: lost edges now lie
/// on edges shared by two domains, so the pseudo-points that recover them
/// have triangles of both domains around them and each side gets its own
/// removal mode. The mesh stays conforming and tagged.
#[test]
fn pseudo_points_on_a_shared_edge_are_recovered_and_removed() {
    let geometry = data_case("staggered_slot_two_domains.json");
    let mesh = mesh_and_verify(&geometry);
    let report = &mesh.report;
    assert!(report.lost_edges > 0, "no edge was lost: {report:?}");
    assert!(report.pseudo_points_removed > 0, "{report:?}");
    assert_eq!(
        report.pseudo_points_added,
        report.pseudo_points_removed + report.pseudo_points_left
    );
    let domains: BTreeSet<i32> = mesh.triangle_domain.iter().copied().collect();
    assert_eq!(domains, BTreeSet::from([1, 2]));
    // Every shared wall edge is listed once per domain, in opposite directions.
    for k in 4..7u32 {
        let one: Vec<[u32; 2]> = mesh
            .boundary_edges
            .iter()
            .filter(|e| e.domain == 1 && e.edge == k)
            .map(|e| e.nodes)
            .collect();
        assert!(!one.is_empty());
        for nodes in &one {
            assert!(
                mesh.boundary_edges
                    .iter()
                    .any(|e| e.domain == 2 && e.nodes == [nodes[1], nodes[0]]),
                "domain 1 edge {k} piece {nodes:?} has no twin in domain 2"
            );
        }
    }
}

/// Every shared case meshes and meets every invariant (with curves, the
/// area checked is the one inside the discretised boundary).
#[test]
fn every_shared_case_meets_every_invariant() {
    let names: Vec<String> = shared_case_names()
        .into_iter()
        .map(|n| n.trim_end_matches(".json").to_owned())
        .collect();
    for name in &names {
        let geometry = shared_case(&format!("{name}.json"));
        let mesh = mesh_and_verify(&geometry);
        let quality = mesh_quality(&mesh);
        assert!(quality.spacing_efficiency >= 0.8, "{name}: {quality}");
        // (At an input corner sharper than 15 degrees, that corner's angle.)
        let floor = 15f64.min(common::sharpest_corner_deg(&geometry) * 0.999);
        assert!(quality.min_angle_deg >= floor, "{name}: {quality}");
    }
}

#[test]
fn square_spacing_efficiency_at_least_0_85() {
    let geometry = shared_case("square.json");
    let mesh = mesh_default(&geometry);
    let quality = mesh_quality(&mesh);
    println!(
        "square (spacing 0.05): spacing efficiency tau = {:.4} over {} edges (l/s in [{:.3}, {:.3}])",
        quality.spacing_efficiency, quality.edges, quality.min_length_ratio, quality.max_length_ratio
    );
    assert_eq!(quality.degenerate_edges, 0);
    assert!(
        quality.spacing_efficiency >= 0.85,
        "tau = {} < 0.85",
        quality.spacing_efficiency
    );
}

/// The hole case built through the Geometry API instead of the JSON reader.
fn square_with_square_hole_via_api() -> Geometry {
    let mut g = Geometry::new();
    let outer = g.add_point(0.0, 0.0, 0.2);
    g.add_point(2.0, 0.0, 0.2);
    g.add_point(2.0, 2.0, 0.2);
    g.add_point(0.0, 2.0, 0.2);
    let inner = g
        .add_points(&[0.7, 0.7, 0.7, 1.3, 1.3, 1.3, 1.3, 0.7], &[0.1; 4])
        .expect("add_points");
    g.add_domain(1).expect("add_domain");
    let ring = |first: u32| [first, first + 1, first + 2, first + 3];
    assert_eq!(g.add_ring(1, &ring(outer), None).expect("outer ring"), 0);
    assert_eq!(g.add_ring(1, &ring(inner), None).expect("inner ring"), 1);
    g
}

#[test]
fn hole_case_from_api_matches_json_and_meshes_alike() {
    let api = square_with_square_hole_via_api();
    let json = data_case("square_with_square_hole.json");
    assert_eq!(api.points, json.points);
    let rings = |g: &Geometry| -> Vec<(i32, Vec<u32>, bool)> {
        g.domains
            .iter()
            .flat_map(|d| {
                d.rings
                    .iter()
                    .map(|r| (d.id, r.points.clone(), r.curved.iter().any(|&c| c)))
            })
            .collect()
    };
    assert_eq!(rings(&api), rings(&json));
    let from_api = mesh_default(&api);
    let from_json = mesh_default(&json);
    assert_eq!(from_api.triangles, from_json.triangles);
    assert_eq!(from_api.nodes, from_json.nodes);
}

/// The checkers are not vacuous on real meshes: faults planted in the mesh
/// of `square` are caught, each by the checker meant for it.
#[test]
fn planted_faults_in_a_real_mesh_are_caught() {
    let geometry = shared_case("square.json");
    let mesh = mesh_default(&geometry);
    verify_mesh(&mesh, &geometry).unwrap_or_else(|e| panic!("{e}"));
    let constrained = constrained_edges(&mesh);

    // 1. Flip one strictly Delaunay interior edge: the quad stays valid, the
    //    new diagonal is strictly non-Delaunay.
    let mut flipped = None;
    'search: for (t, tri) in mesh.triangles.iter().enumerate() {
        for i in 0..3 {
            let n = mesh.neighbors[t][i];
            let (b, c) = (tri[(i + 1) % 3], tri[(i + 2) % 3]);
            if n == psmesh::NO_NEIGHBOR || constrained.contains(&(b.min(c), b.max(c))) {
                continue;
            }
            let a = tri[i];
            let other = mesh.triangles[n as usize];
            let d = *other.iter().find(|&&v| v != b && v != c).unwrap();
            let p = |v: u32| mesh.nodes[v as usize];
            // New triangles (a, b, d) and (a, d, c) must be counter-clockwise.
            if in_circle(p(a), p(b), p(c), p(d)) < 0.0
                && orient(p(a), p(b), p(d)) > 0.0
                && orient(p(a), p(d), p(c)) > 0.0
            {
                let mut m = mesh.clone();
                m.triangles[t] = [a, b, d];
                m.triangles[n as usize] = [a, d, c];
                m.neighbors = checker_tests::link_neighbors(&m.triangles);
                flipped = Some((m, b, c, a, d));
                break 'search;
            }
        }
    }
    let (m, b, c, a, d) = flipped.expect("a flippable edge");
    check_orientation(&m).unwrap();
    check_neighbors(&m).unwrap();
    check_area(&m, &geometry).unwrap();
    let text = check_delaunay(&m).unwrap_err();
    let (lo, hi) = (a.min(d), a.max(d));
    assert!(
        text.contains(&format!("edge {lo}-{hi}")) || text.contains(&format!("edge {hi}-{lo}")),
        "flip of {b}-{c} to {a}-{d}: {text}"
    );

    // 2. One triangle removed: area, Euler and the open edges notice.
    let mut m = mesh.clone();
    let interior = (0..m.triangles.len())
        .find(|&t| m.neighbors[t].iter().all(|&n| n != psmesh::NO_NEIGHBOR))
        .expect("an interior triangle");
    m.triangles.remove(interior);
    m.triangle_domain.remove(interior);
    m.neighbors = checker_tests::link_neighbors(&m.triangles);
    assert!(check_area(&m, &geometry).is_err());
    assert!(check_euler(&m, 0).is_err());
    assert!(check_open_edges_are_boundary(&m).is_err());

    // 3. An interior node moved most of the way to a neighbour: too close.
    let mut m = mesh.clone();
    let tri = m.triangles[interior];
    let (u, v) = (tri[0] as usize, tri[1] as usize);
    let (pu, pv) = (m.nodes[u], m.nodes[v]);
    m.nodes[u] = [pu[0] + 0.8 * (pv[0] - pu[0]), pu[1] + 0.8 * (pv[1] - pu[1])];
    assert!(check_min_node_distance(&m).is_err());

    // 4. A triangle's corners swapped: clockwise.
    let mut m = mesh.clone();
    m.triangles[interior].swap(1, 2);
    assert!(check_orientation(&m).is_err());

    // 5. A boundary edge dropped from the list: the input edge chain breaks.
    let mut m = mesh;
    m.boundary_edges.remove(3);
    assert!(check_input_edges_present(&m, &geometry).is_err());
    assert!(check_open_edges_are_boundary(&m).is_err());
}

/// `aquifer_utm`: the wells are nodes, and the river is a chain of mesh edges
/// listed in `boundary_edges` with domain 0, one run of collinear pieces per
/// input segment, with triangles of the aquifer on both sides.
#[test]
fn aquifer_wells_are_nodes_and_the_river_is_a_chain_of_edges() {
    let geometry = shared_case("aquifer_utm.json");
    let mesh = mesh_and_verify(&geometry);
    let river = &geometry.embedded.lines[0];
    let node_at = |p: &psmesh::geometry::InputPoint| {
        mesh.nodes
            .iter()
            .position(|n| n[0] == p.x && n[1] == p.y)
            .unwrap_or_else(|| panic!("no node at input point ({}, {})", p.x, p.y))
    };
    for &w in &geometry.embedded.points {
        node_at(&geometry.points[w as usize]);
    }
    let pieces: Vec<_> = mesh
        .boundary_edges
        .iter()
        .filter(|e| e.domain == 0)
        .collect();
    assert!(!pieces.is_empty());
    // Every river piece is an interior mesh edge (two triangles share it).
    let mut edge_uses = std::collections::BTreeMap::new();
    for t in &mesh.triangles {
        for i in 0..3 {
            let (a, b) = (t[i], t[(i + 1) % 3]);
            *edge_uses.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    for e in &pieces {
        let [a, b] = e.nodes;
        assert_eq!(
            edge_uses.get(&(a.min(b), a.max(b))),
            Some(&2),
            "river piece {a}-{b}"
        );
    }
    // The pieces of each segment run from its first to its last point.
    for segment in 0..river.len() - 1 {
        let mut chain: Vec<[u32; 2]> = pieces
            .iter()
            .filter(|e| e.ring == 0 && e.edge == segment as u32)
            .map(|e| e.nodes)
            .collect();
        assert!(!chain.is_empty(), "segment {segment} has no pieces");
        let start = node_at(&geometry.points[river[segment] as usize]) as u32;
        let end = node_at(&geometry.points[river[segment + 1] as usize]) as u32;
        let mut at = start;
        while let Some(k) = chain.iter().position(|e| e[0] == at) {
            at = chain.swap_remove(k)[1];
        }
        assert_eq!(at, end, "segment {segment} does not reach its end point");
        assert!(chain.is_empty(), "segment {segment} has stray pieces");
    }
}
