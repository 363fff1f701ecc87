//! The quality guarantee's interface passes: an interface segment that a
//! domain's guarantee could not split is split on both sides, from the
//! meshes of its two domains, and the guarantee runs again there.
//!
//! - `ratio_nested` (nested domains whose interface segments are longer
//!   than the finer side's spacing) has no triangle below 30 degrees away
//!   from sharp corners, the report says none is left, the mesh is valid
//!   and conforming (every open triangle edge a listed outer edge, every
//!   input edge a chain of mesh edges; the minimum node distance is left
//!   to `tests/field_guarantee.rs`, which knows the one short edge the
//!   guarantee makes there);
//! - nested random stars at 34 degrees (cases 3, 14 and 75 of
//!   `common::nested::nested_stars`, straight interfaces, the only ones of
//!   the first 150 that need it and meet the bar, since a frontal point is
//!   placed for the mean spacing of its triangle's corners; 91 and 109
//!   need it and keep 7 and 2 triangles below; with the front edge's
//!   spacing alone they were 3, 51 and 70, and with the exact size order
//!   of the frontal queue 71, 120 and 121): the guarantee
//!   splits interface segments, so the mesh has more interface nodes than
//!   without the guarantee, and it is valid and conforming with no
//!   triangle below 34 degrees away from sharp corners. (ratio_nested
//!   needed such splits until the guarantee moved a bad triangle's free
//!   corners before inserting a point; it needs none now, at any bar up
//!   to 34.)
//! - a run over one domain, or two, gives the whole-model run's nodes
//!   along every ring edge of its domains, bitwise and in order, and its
//!   triangles, although the decisions take the neighbours' meshes;
//! - one and two threads give bitwise the same mesh.

mod common;

use common::{ring_edge_nodes, shared_case, verify_mesh_with};
use psmesh::quality::quality_summary;
use psmesh::{generate, Geometry, Mesh, Options};

fn mesh_with(geometry: &Geometry, options: &Options) -> Mesh {
    generate(geometry, options).unwrap_or_else(|e| panic!("{}: {e}", geometry.name))
}

/// The nodes that `domain`'s ring edges share with another domain's: the
/// interface nodes, which grow by one for each interface segment split
/// (the boundary stage's are the same with and without the guarantee).
fn interface_nodes(mesh: &Mesh, domain: i32) -> usize {
    use std::collections::{HashMap, HashSet};
    let mut domains_of: HashMap<u32, HashSet<i32>> = HashMap::new();
    for e in &mesh.boundary_edges {
        for n in e.nodes {
            domains_of.entry(n).or_default().insert(e.domain);
        }
    }
    domains_of
        .values()
        .filter(|d| d.contains(&domain) && d.len() >= 2)
        .count()
}

#[test]
fn ratio_nested_keeps_the_bar_away_from_sharp_corners_and_conforms() {
    let geometry = shared_case("ratio_nested.json");
    let mesh = mesh_with(&geometry, &Options::default());
    verify_mesh_with(&mesh, &geometry, false).unwrap_or_else(|e| panic!("{e}"));
    let summary = quality_summary(&mesh, 0);
    assert_eq!(
        summary.triangles_below_bar_away_from_sharp_corners, 0,
        "smallest angle away from sharp corners {:.2}",
        summary.min_angle_away_from_sharp_corners_deg
    );
    assert_eq!(mesh.report.guarantee_left, 0);
}

#[test]
fn nested_stars_at_34_degrees_split_interfaces_in_both_domains() {
    for k in [3, 14, 75] {
        let geometry = common::nested::nested_stars(k, false);
        let options = Options {
            min_angle: 34.0,
            ..Options::default()
        };
        let mesh = mesh_with(&geometry, &options);
        verify_mesh_with(&mesh, &geometry, false).unwrap_or_else(|e| panic!("case {k}: {e}"));
        let (below, smallest) = common::below_bar_away(&mesh, 34.0);
        assert_eq!(below, 0, "case {k}: smallest angle away {smallest:.3}");
        assert_eq!(mesh.report.guarantee_left, 0, "case {k}");
        // Without the guarantee no interface is split: the guarantee's run
        // has more nodes on interfaces.
        let plain = mesh_with(
            &geometry,
            &Options {
                min_angle: 0.0,
                ..Options::default()
            },
        );
        let count = |m: &Mesh| -> usize {
            geometry
                .domains
                .iter()
                .map(|d| interface_nodes(m, d.id))
                .sum()
        };
        assert!(
            count(&mesh) > count(&plain),
            "case {k}: interface nodes: {} with the guarantee, {} without",
            count(&mesh),
            count(&plain)
        );
    }
}

#[test]
fn a_subset_run_matches_the_whole_run_where_interfaces_are_split() {
    let geometry = shared_case("ratio_nested.json");
    let whole = mesh_with(&geometry, &Options::default());
    let mut subsets: Vec<Vec<i32>> = geometry.domains.iter().map(|d| vec![d.id]).collect();
    subsets.push(vec![geometry.domains[0].id, geometry.domains[1].id]);
    for ids in subsets {
        let part = mesh_with(
            &geometry,
            &Options {
                domains: ids.clone(),
                ..Options::default()
            },
        );
        assert!(part.triangle_domain.iter().all(|d| ids.contains(d)));
        for &id in &ids {
            assert_eq!(
                ring_edge_nodes(&part, id),
                ring_edge_nodes(&whole, id),
                "{ids:?}: domain {id} differs along its rings"
            );
            let (a, w) = (
                part.domain_mesh(id).unwrap(),
                whole.domain_mesh(id).unwrap(),
            );
            let bits = |m: &psmesh::DomainMesh| -> Vec<[u64; 2]> {
                m.nodes.iter().map(|p| p.map(f64::to_bits)).collect()
            };
            assert_eq!(bits(&a), bits(&w), "{ids:?}: domain {id} nodes");
            assert_eq!(a.triangles, w.triangles, "{ids:?}: domain {id} triangles");
        }
    }
}

#[test]
fn one_and_two_threads_give_the_same_mesh() {
    let geometry = shared_case("ratio_nested.json");
    let run = |threads: usize| {
        mesh_with(
            &geometry,
            &Options {
                threads,
                ..Options::default()
            },
        )
    };
    let (one, two) = (run(1), run(2));
    let bits = |m: &Mesh| -> Vec<u64> {
        m.nodes
            .iter()
            .flat_map(|p| p.map(f64::to_bits))
            .chain(m.node_spacing.iter().map(|s| s.to_bits()))
            .collect()
    };
    assert!(bits(&one) == bits(&two), "nodes differ");
    assert_eq!(one.triangles, two.triangles);
    assert_eq!(one.neighbors, two.neighbors);
    assert_eq!(one.triangle_domain, two.triangle_domain);
    assert_eq!(one.boundary_edges, two.boundary_edges);
}
