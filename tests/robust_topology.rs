//! Topology that users draw: a well exactly on a river that does not list
//! it, and a tributary ending on a river, split the river there (reported
//! in `Report::line_splits`) instead of failing in the boundary stage.

mod common;

use common::*;

#[test]
fn a_well_on_a_river_and_a_tributary_ending_on_it_split_the_river() {
    let geometry = data_case("well_on_river.json");
    let valid = geometry.validate().expect("repaired, not refused");
    let mut split: Vec<(u32, u32)> = valid
        .line_splits
        .iter()
        .map(|s| (s.line, s.point))
        .collect();
    split.sort_unstable();
    assert_eq!(split, vec![(0, 6), (0, 8)]);
    let mesh = mesh_default(&geometry);
    assert_eq!(mesh.report.line_splits, 2);
    // The river is a chain of mesh edges through the well and the junction.
    let river: Vec<[u32; 2]> = mesh
        .boundary_edges
        .iter()
        .filter(|e| e.domain == 0 && e.ring == 0)
        .map(|e| e.nodes)
        .collect();
    let xy = |n: u32| mesh.nodes[n as usize];
    for chain in river.windows(2) {
        assert_eq!(chain[0][1], chain[1][0], "the river is one chain");
    }
    assert_eq!(xy(river[0][0]), [1.0, 3.0]);
    assert_eq!(xy(river[river.len() - 1][1]), [9.0, 3.0]);
    let on_river: Vec<[f64; 2]> = river.iter().map(|e| xy(e[0])).collect();
    assert!(
        on_river.contains(&[4.0, 3.0]),
        "the well is a node of the river"
    );
    assert!(
        on_river.contains(&[6.0, 3.0]),
        "the junction is a node of the river"
    );
    assert!(river
        .iter()
        .all(|e| xy(e[0])[1] == 3.0 && xy(e[1])[1] == 3.0));
    // Every triangle is valid and the area is the aquifer's.
    check_orientation(&mesh).unwrap();
    check_neighbors(&mesh).unwrap();
    check_area(&mesh, &geometry).unwrap();
}

#[test]
fn a_point_near_but_off_a_river_is_left_alone() {
    let mut geometry = data_case("well_on_river.json");
    geometry.points[6].y = 3.0 + 1e-9;
    let valid = geometry.validate().unwrap();
    assert_eq!(valid.line_splits.iter().filter(|s| s.point == 6).count(), 0);
    let mesh = mesh_default(&geometry);
    check_orientation(&mesh).unwrap();
}

// ---------------------------------------------------------------------------
// Ring edges split at points on them, crossings, clipping (issue 11).

use psmesh::{CrossingPlace, Geometry, GeometryError, Meeting, Mesh, ValidGeometry};

/// Three domains: 1 = [0,4]x[0,4] and 2 = [4,8]x[0,4] below, 3 = [0,8]x[4,8]
/// on top. Domain 3's bottom edge runs from (0, 4) straight to (8, 4),
/// past the corner (4, 4) of domains 1 and 2: a T-junction.
fn t_junction() -> Geometry {
    let mut g = Geometry::new();
    for (x, y) in [
        (0.0, 0.0),
        (4.0, 0.0),
        (8.0, 0.0),
        (8.0, 4.0),
        (4.0, 4.0),
        (0.0, 4.0),
        (8.0, 8.0),
        (0.0, 8.0),
    ] {
        g.add_point(x, y, 0.7);
    }
    g.add_domain(1).unwrap();
    g.add_ring(1, &[0, 1, 4, 5], None).unwrap();
    g.add_domain(2).unwrap();
    g.add_ring(2, &[1, 2, 3, 4], None).unwrap();
    g.add_domain(3).unwrap();
    g.add_ring(3, &[5, 3, 6, 7], None).unwrap();
    g.name = "t_junction".into();
    g
}

/// The geometry the mesh numbers its boundary edges by.
fn as_meshed(geometry: &Geometry, valid: &ValidGeometry) -> Geometry {
    valid.repaired.clone().unwrap_or_else(|| geometry.clone())
}

/// Meshes `geometry`, checks every mesh invariant against the repaired
/// geometry, the domain areas against the input's (within 1e-9), and that
/// the repaired geometry needs no further repair.
fn mesh_and_verify(geometry: &Geometry) -> (ValidGeometry, Mesh) {
    mesh_and_verify_with(geometry, true)
}

/// [`mesh_and_verify`], without the minimum node distance when
/// `min_distance` is false (lines crossing at a sharp angle bring their
/// boundary points closer than half their spacing, as a sharp corner does).
fn mesh_and_verify_with(geometry: &Geometry, min_distance: bool) -> (ValidGeometry, Mesh) {
    let valid = geometry.validate().expect("repaired, not refused");
    let meshed = as_meshed(geometry, &valid);
    let again = meshed.validate().expect("the repaired geometry is valid");
    assert!(
        again.line_splits.is_empty()
            && again.ring_splits.is_empty()
            && again.crossings.is_empty()
            && again.clipped_pieces.is_empty()
            && again.repaired.is_none(),
        "the repaired geometry needs no further repair: {again:?}"
    );
    let mesh = mesh_default(geometry);
    verify_mesh_with(&mesh, &meshed, min_distance).unwrap();
    check_area(&mesh, geometry).unwrap();
    (valid, mesh)
}

/// The mesh nodes on the boundary edges of one domain.
fn domain_boundary_nodes(mesh: &Mesh, domain: i32) -> std::collections::BTreeSet<u32> {
    mesh.boundary_edges
        .iter()
        .filter(|e| e.domain == domain)
        .flat_map(|e| e.nodes)
        .collect()
}

/// The mesh nodes (by position) of the boundary edges of `domain` on the
/// line through `a` and `b` (exactly, by orientation).
fn nodes_on_line(mesh: &Mesh, domain: i32, a: [f64; 2], b: [f64; 2]) -> Vec<u32> {
    let mut nodes: Vec<u32> = domain_boundary_nodes(mesh, domain)
        .into_iter()
        .filter(|&n| orient(a, b, mesh.nodes[n as usize]) == 0.0)
        .collect();
    nodes.sort_unstable();
    nodes
}

/// The chain of mesh edges of embedded line `line`, in order.
fn line_chain(mesh: &Mesh, line: u32) -> Vec<u32> {
    let edges: Vec<[u32; 2]> = mesh
        .boundary_edges
        .iter()
        .filter(|e| e.domain == 0 && e.ring == line)
        .map(|e| e.nodes)
        .collect();
    let mut chain = vec![edges[0][0]];
    for e in &edges {
        assert_eq!(*chain.last().unwrap(), e[0], "line {line} is one chain");
        chain.push(e[1]);
    }
    chain
}

fn node_at(mesh: &Mesh, x: f64, y: f64) -> u32 {
    let found: Vec<u32> = (0..mesh.nodes.len() as u32)
        .filter(|&n| mesh.nodes[n as usize] == [x, y])
        .collect();
    assert_eq!(found.len(), 1, "one node at ({x}, {y})");
    found[0]
}

#[test]
fn a_t_junction_splits_the_long_edge_in_every_ring_and_the_interfaces_conform() {
    let geometry = t_junction();
    let (valid, mesh) = mesh_and_verify(&geometry);
    let splits: Vec<(u32, u32, u32)> = valid
        .ring_splits
        .iter()
        .map(|s| (s.a, s.b, s.point))
        .collect();
    assert_eq!(splits, vec![(3, 5, 4)], "edge (0,4)-(8,4) split at (4,4)");
    assert_eq!(mesh.report.ring_splits, 1);
    let repaired = valid.repaired.as_ref().unwrap();
    assert_eq!(repaired.domains[2].rings[0].points, vec![5, 4, 3, 6, 7]);
    // The corner is a node of all three domains' boundaries.
    let corner = node_at(&mesh, 4.0, 4.0);
    for domain in 1..=3 {
        assert!(domain_boundary_nodes(&mesh, domain).contains(&corner));
    }
    // Both sides of each interface carry the same nodes.
    let (left, right) = ([0.0, 4.0], [8.0, 4.0]);
    let below: Vec<u32> = nodes_on_line(&mesh, 1, left, right)
        .into_iter()
        .chain(nodes_on_line(&mesh, 2, left, right))
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .collect();
    assert_eq!(below, nodes_on_line(&mesh, 3, left, right));
    assert_eq!(
        nodes_on_line(&mesh, 1, [4.0, 0.0], [4.0, 4.0]),
        nodes_on_line(&mesh, 2, [4.0, 0.0], [4.0, 4.0])
    );
    // Areas as drawn: 16, 16 and 32.
    let mut areas: Vec<(i32, f64)> = domain_areas(&geometry);
    areas.sort_by_key(|a| a.0);
    assert_eq!(areas, vec![(1, 16.0), (2, 16.0), (3, 32.0)]);
}

#[test]
fn a_well_on_an_interface_or_on_the_boundary_splits_the_ring_edges_there() {
    let mut geometry = t_junction();
    let on_interface = geometry.add_point(4.0, 1.5, 0.2);
    let on_boundary = geometry.add_point(2.0, 0.0, 0.2);
    geometry.add_embedded_point(on_interface).unwrap();
    geometry.add_embedded_point(on_boundary).unwrap();
    let (valid, mesh) = mesh_and_verify(&geometry);
    let splits: Vec<(u32, u32, u32)> = valid
        .ring_splits
        .iter()
        .map(|s| (s.a, s.b, s.point))
        .collect();
    assert_eq!(
        splits,
        vec![(0, 1, on_boundary), (1, 4, on_interface), (3, 5, 4)]
    );
    assert_eq!(mesh.report.ring_splits, 3);
    let repaired = valid.repaired.as_ref().unwrap();
    // The interface 1-4 holds the well in both rings, in opposite order.
    assert_eq!(
        repaired.domains[0].rings[0].points,
        vec![0, on_boundary, 1, on_interface, 4, 5]
    );
    assert_eq!(
        repaired.domains[1].rings[0].points,
        vec![1, 2, 3, 4, on_interface]
    );
    let well = node_at(&mesh, 4.0, 1.5);
    assert!(domain_boundary_nodes(&mesh, 1).contains(&well));
    assert!(domain_boundary_nodes(&mesh, 2).contains(&well));
    assert!(domain_boundary_nodes(&mesh, 1).contains(&node_at(&mesh, 2.0, 0.0)));
    assert_eq!(
        nodes_on_line(&mesh, 1, [4.0, 0.0], [4.0, 4.0]),
        nodes_on_line(&mesh, 2, [4.0, 0.0], [4.0, 4.0])
    );
}

#[test]
fn a_river_ending_on_the_boundary_or_on_an_interface_splits_the_edge_and_is_accepted() {
    let mut geometry = t_junction();
    // From inside domain 2 to the outer boundary x = 8 ...
    let a = geometry.add_point(6.0, 2.5, 0.3);
    let b = geometry.add_point(8.0, 2.0, 0.3);
    geometry.add_embedded_line(&[a, b]).unwrap();
    // ... and from inside domain 3 down onto the interface y = 4.
    let c = geometry.add_point(2.0, 6.0, 0.3);
    let d = geometry.add_point(2.0, 4.0, 0.3);
    geometry.add_embedded_line(&[c, d]).unwrap();
    let (valid, mesh) = mesh_and_verify(&geometry);
    let mut splits: Vec<(u32, u32, u32)> = valid
        .ring_splits
        .iter()
        .map(|s| (s.a, s.b, s.point))
        .collect();
    splits.sort_unstable();
    // The foot lies on domain 3's long edge (split at the corner (4, 4) in
    // the same round) and on domain 1's top edge: one record per input edge.
    assert_eq!(splits, vec![(2, 3, b), (3, 5, 4), (3, 5, d), (4, 5, d)]);
    let repaired = valid.repaired.as_ref().unwrap();
    assert_eq!(repaired.domains[0].rings[0].points, vec![0, 1, 4, d, 5]);
    assert_eq!(repaired.domains[2].rings[0].points, vec![5, d, 4, 3, 6, 7]);
    assert!(valid.crossings.is_empty() && valid.clipped_pieces.is_empty());
    let end = node_at(&mesh, 8.0, 2.0);
    assert!(domain_boundary_nodes(&mesh, 2).contains(&end));
    assert_eq!(*line_chain(&mesh, 0).last().unwrap(), end);
    let foot = node_at(&mesh, 2.0, 4.0);
    assert!(domain_boundary_nodes(&mesh, 1).contains(&foot));
    assert!(domain_boundary_nodes(&mesh, 3).contains(&foot));
    assert_eq!(*line_chain(&mesh, 1).last().unwrap(), foot);
}

#[test]
fn two_crossing_rivers_meet_at_a_node_at_the_computed_crossing() {
    let mut geometry = t_junction();
    let p: Vec<u32> = [(1.0, 5.0), (7.0, 7.3), (1.0, 7.0), (6.0, 5.1)]
        .iter()
        .map(|&(x, y)| geometry.add_point(x, y, 0.25))
        .collect();
    geometry.add_embedded_line(&[p[0], p[1]]).unwrap();
    geometry.add_embedded_line(&[p[2], p[3]]).unwrap();
    let (valid, mesh) = mesh_and_verify(&geometry);
    assert_eq!(valid.crossings.len(), 1);
    assert_eq!(mesh.report.crossing_nodes, 1);
    let crossing = valid.crossings[0];
    assert_eq!(crossing.point, 12, "appended after the 12 input points");
    assert_eq!(
        (crossing.line, crossing.other),
        (
            CrossingPlace::LineSegment {
                line: 0,
                segment: 0
            },
            CrossingPlace::LineSegment {
                line: 1,
                segment: 0
            }
        )
    );
    // The crossing of y = 5 + 2.3 (x - 1) / 6 and y = 7 - 1.9 (x - 1) / 5.
    let x = 1.0 + 2.0 / (2.3 / 6.0 + 1.9 / 5.0);
    let y = 5.0 + 2.3 * (x - 1.0) / 6.0;
    assert!((crossing.x - x).abs() < 1e-14 && (crossing.y - y).abs() < 1e-14);
    assert_eq!(
        mesh.report.crossing_positions,
        vec![[crossing.x, crossing.y]]
    );
    // Both rivers pass through the node there.
    let node = node_at(&mesh, crossing.x, crossing.y);
    assert!(line_chain(&mesh, 0).contains(&node));
    assert!(line_chain(&mesh, 1).contains(&node));
    let repaired = valid.repaired.as_ref().unwrap();
    assert_eq!(
        repaired.embedded.lines,
        vec![vec![p[0], 12, p[1]], vec![p[2], 12, p[3]]]
    );
}

#[test]
fn a_river_crossing_an_interface_splits_both_at_the_crossing_node() {
    let mut geometry = t_junction();
    let a = geometry.add_point(2.0, 1.3, 0.3);
    let b = geometry.add_point(6.1, 2.7, 0.3);
    geometry.add_embedded_line(&[a, b]).unwrap();
    let (valid, mesh) = mesh_and_verify(&geometry);
    assert_eq!(valid.crossings.len(), 1);
    let crossing = valid.crossings[0];
    assert_eq!(
        crossing.other,
        CrossingPlace::RingEdge {
            domain: 1,
            ring: 0,
            edge: 1
        }
    );
    // On the vertical interface exactly, at the line's height there.
    assert_eq!(crossing.x, 4.0);
    assert!((crossing.y - (1.3 + 1.4 * 2.0 / 4.1)).abs() < 1e-14);
    let repaired = valid.repaired.as_ref().unwrap();
    assert_eq!(
        repaired.domains[0].rings[0].points,
        vec![0, 1, crossing.point, 4, 5]
    );
    assert_eq!(
        repaired.domains[1].rings[0].points,
        vec![1, 2, 3, 4, crossing.point]
    );
    let node = node_at(&mesh, crossing.x, crossing.y);
    assert!(domain_boundary_nodes(&mesh, 1).contains(&node));
    assert!(domain_boundary_nodes(&mesh, 2).contains(&node));
    assert!(line_chain(&mesh, 0).contains(&node));
    assert_eq!(
        nodes_on_line(&mesh, 1, [4.0, 0.0], [4.0, 4.0]),
        nodes_on_line(&mesh, 2, [4.0, 0.0], [4.0, 4.0])
    );
}

#[test]
fn a_river_leaving_the_model_is_clipped_at_the_boundary() {
    let mut geometry = t_junction();
    // Leaves through the right side x = 8 ...
    let a = geometry.add_point(6.0, 2.0, 0.3);
    let b = geometry.add_point(10.0, 3.0, 0.3);
    geometry.add_embedded_line(&[a, b]).unwrap();
    // ... and dips below y = 0 and comes back.
    let c = geometry.add_point(1.0, 1.0, 0.3);
    let d = geometry.add_point(2.0, -1.0, 0.3);
    let e = geometry.add_point(3.0, 1.0, 0.3);
    geometry.add_embedded_line(&[c, d, e]).unwrap();
    let (valid, mesh) = mesh_and_verify(&geometry);
    assert_eq!(valid.crossings.len(), 3);
    assert_eq!(valid.clipped_pieces.len(), 2);
    assert_eq!(mesh.report.clipped_pieces, 2);
    let repaired = valid.repaired.as_ref().unwrap();
    let node_of = |x: f64, y: f64| {
        valid
            .crossings
            .iter()
            .find(|c| c.x == x && (c.y - y).abs() < 1e-14)
            .unwrap_or_else(|| panic!("a crossing at ({x}, {y})"))
            .point
    };
    let right = node_of(8.0, 2.5);
    let (down, up) = (node_of(1.5, 0.0), node_of(2.5, 0.0));
    assert_eq!(
        valid
            .clipped_pieces
            .iter()
            .map(|c| (c.line, c.points.clone()))
            .collect::<Vec<_>>(),
        vec![(0, vec![right, b]), (1, vec![down, d, up])]
    );
    // Line 1 keeps its first piece; its second piece is appended as line 2.
    assert_eq!(
        repaired.embedded.lines,
        vec![vec![a, right], vec![c, down], vec![up, e]]
    );
    assert!(mesh.nodes.iter().all(|p| p[0] <= 8.0 && p[1] >= 0.0));
    assert_eq!(
        *line_chain(&mesh, 0).last().unwrap(),
        node_at(&mesh, 8.0, 2.5)
    );
    assert_eq!(line_chain(&mesh, 2)[0], node_at(&mesh, 2.5, 0.0));
}

#[test]
fn a_river_wholly_outside_every_domain_is_still_refused() {
    let mut geometry = t_junction();
    let a = geometry.add_point(9.0, 1.0, 0.3);
    let b = geometry.add_point(9.0, 3.0, 0.3);
    geometry.add_embedded_line(&[a, b]).unwrap();
    assert!(matches!(
        geometry.validate(),
        Err(GeometryError::EmbeddedLineOutside { line: 0, .. })
    ));
}

/// Two domains sharing a curved edge through (4,0), (4.4,2), (4,4): domain
/// 1 the square [0,4]^2 with that curve as its right side, domain 2 the rest
/// of [0,8]x[0,4]; points 0-6, then `extra` from 7 on, all of spacing 0.4.
fn curved_interface(extra: &[(f64, f64)]) -> Geometry {
    let mut g = Geometry::new();
    let corners = [
        (0.0, 0.0),
        (4.0, 0.0),
        (4.4, 2.0),
        (4.0, 4.0),
        (0.0, 4.0),
        (8.0, 0.0),
        (8.0, 4.0),
    ];
    for &(x, y) in corners.iter().chain(extra) {
        g.add_point(x, y, 0.4);
    }
    g.add_domain(1).unwrap();
    g.add_ring(
        1,
        &[0, 1, 2, 3, 4],
        Some(&[false, true, true, false, false]),
    )
    .unwrap();
    g.add_domain(2).unwrap();
    g.add_ring(
        2,
        &[1, 5, 6, 3, 2],
        Some(&[false, false, false, true, true]),
    )
    .unwrap();
    g
}

#[test]
fn a_well_on_a_curved_edge_becomes_a_data_point_of_the_curve_on_both_sides() {
    // Domain 1: a square whose right side is a curve through (4,0), (4.4,2),
    // (4,4), shared with domain 2 on its right; the well (4.2, 1) lies on the
    // chord (4,0)-(4.4,2).
    let mut g = curved_interface(&[(4.2, 1.0)]);
    g.add_embedded_point(7).unwrap();
    g.name = "curved_interface_well".into();
    let valid = g.validate().unwrap();
    let splits: Vec<(u32, u32, u32)> = valid
        .ring_splits
        .iter()
        .map(|s| (s.a, s.b, s.point))
        .collect();
    assert_eq!(splits, vec![(1, 2, 7)]);
    let repaired = valid.repaired.as_ref().unwrap();
    assert_eq!(repaired.domains[0].rings[0].points, vec![0, 1, 7, 2, 3, 4]);
    assert_eq!(
        repaired.domains[0].rings[0].curved,
        vec![false, true, true, true, false, false]
    );
    assert_eq!(repaired.domains[1].rings[0].points, vec![1, 5, 6, 3, 2, 7]);
    assert_eq!(
        repaired.domains[1].rings[0].curved,
        vec![false, false, false, true, true, true]
    );
    // One curve through the four data points.
    assert_eq!(valid.segmentation.curved.len(), 1);
    let mut curve = valid.segmentation.curved[0].points.clone();
    curve.sort_unstable();
    assert_eq!(curve, vec![1, 2, 3, 7]);
    let mesh = mesh_default(&g);
    verify_mesh(&mesh, repaired).unwrap();
    let well = node_at(&mesh, 4.2, 1.0);
    assert!(domain_boundary_nodes(&mesh, 1).contains(&well));
    assert!(domain_boundary_nodes(&mesh, 2).contains(&well));
}

// ---------------------------------------------------------------------------
// What stays invalid says how it meets: crosses, touches or overlaps.

fn message(g: &Geometry) -> String {
    g.validate().expect_err("refused").to_string()
}

#[test]
fn crossing_rings_are_refused_as_crossing() {
    // Two squares of two domains crossing each other.
    let mut g = Geometry::new();
    for (x, y) in [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)] {
        g.add_point(x, y, 0.3);
    }
    for (x, y) in [(1.0, 1.0), (3.0, 1.0), (3.0, 3.0), (1.0, 3.0)] {
        g.add_point(x, y, 0.3);
    }
    g.add_domain(1).unwrap();
    g.add_ring(1, &[0, 1, 2, 3], None).unwrap();
    g.add_domain(2).unwrap();
    g.add_ring(2, &[4, 5, 6, 7], None).unwrap();
    let error = g.validate().unwrap_err();
    assert_eq!(error.meeting(), Some(Meeting::Crosses));
    assert_eq!(
        error.to_string(),
        "domain 1, ring 0, edge 2 crosses domain 2, ring 0, edge 3 (rings may only meet at shared points and shared edges)"
    );
    // A bow-tie crosses itself.
    let mut bow = Geometry::new();
    for (x, y) in [(0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0)] {
        bow.add_point(x, y, 0.3);
    }
    bow.add_domain(3).unwrap();
    bow.add_ring(3, &[0, 1, 2, 3], None).unwrap();
    assert_eq!(
        message(&bow),
        "domain 3, ring 0: edge 0 crosses edge 2 (a ring must not cross, touch or overlap itself)"
    );
}

#[test]
fn a_ring_touching_itself_is_refused_as_touching() {
    // Point 3 = (2, 0) of the ring lies on the ring's own edge 0.
    let mut g = Geometry::new();
    for (x, y) in [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (2.0, 0.0), (0.0, 4.0)] {
        g.add_point(x, y, 0.3);
    }
    g.add_domain(1).unwrap();
    g.add_ring(1, &[0, 1, 2, 3, 4], None).unwrap();
    let error = g.validate().unwrap_err();
    assert_eq!(error.meeting(), Some(Meeting::Touches));
    assert_eq!(
        error.to_string(),
        "domain 1, ring 0: edge 0 touches edge 3 (a ring must not cross, touch or overlap itself)"
    );
}

#[test]
fn overlapping_domains_and_a_river_along_a_boundary_are_refused_as_overlapping() {
    // Domain 2 drawn over domain 1's lower half, in the same direction.
    let mut g = t_junction();
    g.domains.truncate(1);
    let a = g.add_point(4.0, 2.0, 0.3);
    let b = g.add_point(0.0, 2.0, 0.3);
    g.add_domain(2).unwrap();
    g.add_ring(2, &[0, 1, a, b], None).unwrap();
    let text = message(&g);
    assert!(text.contains(" overlaps "), "{text}");
    assert!(
        text.contains("domain 1") && text.contains("domain 2"),
        "{text}"
    );
    // The same square twice.
    let mut twice = t_junction();
    twice.domains.truncate(1);
    twice.add_domain(2).unwrap();
    twice.add_ring(2, &[0, 1, 4, 5], None).unwrap();
    assert_eq!(
        message(&twice),
        "domain 1 overlaps domain 2: they have the same outer ring (domains must not overlap)"
    );
    // A domain drawn inside another without a hole for it.
    let mut inside = t_junction();
    inside.domains.truncate(1);
    let p: Vec<u32> = [(1.0, 1.0), (2.0, 1.0), (2.0, 2.0), (1.0, 2.0)]
        .iter()
        .map(|&(x, y)| inside.add_point(x, y, 0.3))
        .collect();
    inside.add_domain(2).unwrap();
    inside.add_ring(2, &p, None).unwrap();
    assert!(message(&inside).starts_with("domain 2 overlaps domain 1: it lies inside"));
    // A river along part of the bottom edge: split at its ends, then the
    // two run along each other.
    let mut river = t_junction();
    let c = river.add_point(1.0, 0.0, 0.3);
    let d = river.add_point(3.0, 0.0, 0.3);
    river.add_embedded_line(&[c, d]).unwrap();
    let error = river.validate().unwrap_err();
    assert_eq!(error.meeting(), Some(Meeting::Overlaps));
    assert!(error
        .to_string()
        .contains("embedded line 0, segment 0 overlaps domain 1, ring 0"));
    // Two rivers along each other.
    let mut rivers = t_junction();
    let p: Vec<u32> = [(1.0, 2.0), (3.0, 2.0), (2.0, 2.0), (3.5, 2.0)]
        .iter()
        .map(|&(x, y)| rivers.add_point(x, y, 0.3))
        .collect();
    rivers.add_embedded_line(&[p[0], p[1]]).unwrap();
    rivers.add_embedded_line(&[p[2], p[3]]).unwrap();
    let error = rivers.validate().unwrap_err();
    assert_eq!(error.meeting(), Some(Meeting::Overlaps));
    assert!(
        error.to_string().contains(" overlaps embedded line "),
        "{error}"
    );
}

// ---------------------------------------------------------------------------
// The sweep of the repairs and of the crossing rule along a thin strip.

/// A thin wavy strip of `2 * half` points, 1 wide and 1000 long, along x,
/// or the same strip turned to run along y. Its sides wave with a period of
/// a few edges (a digitised river bank), so that across the strip every
/// edge spans most of a side's width.
fn wavy_strip(half: usize, along_y: bool) -> Geometry {
    let mut g = Geometry::new();
    let place = |x: f64, y: f64| if along_y { (y, x) } else { (x, y) };
    let length = 1000.0;
    let wave = |t: f64| 0.1 * (t * 50.0).sin();
    let mut ring = Vec::with_capacity(2 * half);
    for k in 0..half {
        let t = length * k as f64 / (half - 1) as f64;
        let (x, y) = place(t, wave(t));
        ring.push(g.add_point(x, y, 0.5));
    }
    for k in (0..half).rev() {
        let t = length * k as f64 / (half - 1) as f64;
        let (x, y) = place(t, 1.0 + wave(t));
        ring.push(g.add_point(x, y, 0.5));
    }
    if along_y {
        ring.reverse();
    }
    g.add_domain(1).unwrap();
    g.add_ring(1, &ring, None).unwrap();
    g
}

#[test]
fn a_thin_strip_along_y_validates_as_fast_as_along_x() {
    let half = 50_000;
    let time = |along_y: bool| {
        let g = wavy_strip(half, along_y);
        let start = std::time::Instant::now();
        let valid = g.validate().expect("a simple strip");
        assert_eq!(valid.edges.len(), 2 * half);
        assert!(valid.repaired.is_none());
        start.elapsed().as_secs_f64()
    };
    let along_x = time(false);
    let along_y = time(true);
    // One sweep along the strip's length: the same work either way (a sweep
    // across it would keep every edge active and take minutes).
    assert!(
        along_y < 4.0 * along_x + 0.5 && along_x < 4.0 * along_y + 0.5,
        "along x {along_x:.3} s, along y {along_y:.3} s"
    );
}

// ---------------------------------------------------------------------------
// Many rivers drawn at random across two domains.

/// Two domains [0,5]x[0,10] and [5,10]x[0,10], and `lines` random rivers,
/// each from a point inside the model to a point anywhere in [-3, 13]^2, with
/// coordinates of full f64 precision (their crossings are not representable).
fn random_rivers(seed: u64, lines: usize) -> Geometry {
    let mut state = seed;
    let mut next = move || {
        // SplitMix64: deterministic, no dependency.
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        (z ^ (z >> 31)) as f64 / u64::MAX as f64
    };
    let mut g = Geometry::new();
    for (x, y) in [
        (0.0, 0.0),
        (5.0, 0.0),
        (10.0, 0.0),
        (10.0, 10.0),
        (5.0, 10.0),
        (0.0, 10.0),
    ] {
        g.add_point(x, y, 1.0);
    }
    g.add_domain(1).unwrap();
    g.add_ring(1, &[0, 1, 4, 5], None).unwrap();
    g.add_domain(2).unwrap();
    g.add_ring(2, &[1, 2, 3, 4], None).unwrap();
    for _ in 0..lines {
        let a = g.add_point(0.5 + 9.0 * next(), 0.5 + 9.0 * next(), 0.4);
        let b = g.add_point(-3.0 + 16.0 * next(), -3.0 + 16.0 * next(), 0.4);
        g.add_embedded_line(&[a, b]).unwrap();
    }
    g.name = format!("random_rivers_{seed}");
    g
}

#[test]
fn random_rivers_are_split_at_their_crossings_and_clipped_to_the_model() {
    for seed in 1..=6 {
        let geometry = random_rivers(seed, 12);
        let (valid, mesh) = mesh_and_verify_with(&geometry, false);
        let repaired = valid.repaired.as_ref().unwrap();
        assert!(!valid.crossings.is_empty(), "seed {seed}");
        // Every crossing node is a node of the mesh, on every line listing it.
        for crossing in &valid.crossings {
            let node = node_at(&mesh, crossing.x, crossing.y);
            for (line, points) in repaired.embedded.lines.iter().enumerate() {
                if points.contains(&crossing.point) {
                    assert!(
                        line_chain(&mesh, line as u32).contains(&node),
                        "seed {seed}"
                    );
                }
            }
        }
        // Nothing outside the model is left.
        assert!(
            mesh.nodes
                .iter()
                .all(|p| (0.0..=10.0).contains(&p[0]) && (0.0..=10.0).contains(&p[1])),
            "seed {seed}"
        );
        assert_eq!(mesh.report.crossing_nodes, valid.crossings.len());
        assert_eq!(mesh.report.clipped_pieces, valid.clipped_pieces.len());
        // Both sides of the interface carry the same nodes.
        assert_eq!(
            nodes_on_line(&mesh, 1, [5.0, 0.0], [5.0, 10.0]),
            nodes_on_line(&mesh, 2, [5.0, 0.0], [5.0, 10.0]),
            "seed {seed}"
        );
    }
}

#[test]
fn nearly_concurrent_rivers_meet_at_one_node() {
    // Five rivers through (5.1, 4.7), each end rounded on its own: their ten
    // crossings lie a rounding error apart and snap to one node.
    for seed in 0..4 {
        let mut geometry = Geometry::new();
        for (x, y) in [(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)] {
            geometry.add_point(x, y, 1.0);
        }
        geometry.add_domain(1).unwrap();
        geometry.add_ring(1, &[0, 1, 2, 3], None).unwrap();
        let (cx, cy) = (5.1 + seed as f64 * 1e-3, 4.7);
        for i in 0..5 {
            let t = 0.3 + std::f64::consts::PI * i as f64 / 5.0 + seed as f64 * 0.01;
            let a = geometry.add_point(cx + 3.0 * t.cos(), cy + 3.0 * t.sin(), 0.3);
            let b = geometry.add_point(cx - 3.1 * t.cos(), cy - 3.1 * t.sin(), 0.3);
            geometry.add_embedded_line(&[a, b]).unwrap();
        }
        geometry.name = format!("star_{seed}");
        let (valid, mesh) = mesh_and_verify_with(&geometry, false);
        assert_eq!(valid.crossings.len(), 10, "seed {seed}");
        let positions = valid.crossing_node_positions();
        assert_eq!(positions.len(), 1, "seed {seed}: {positions:?}");
        assert_eq!(mesh.report.crossing_nodes, 1);
        let [x, y] = positions[0];
        assert!(
            (x - cx).abs() < 1e-12 && (y - cy).abs() < 1e-12,
            "seed {seed}"
        );
        let node = node_at(&mesh, x, y);
        for line in 0..5 {
            assert!(line_chain(&mesh, line).contains(&node), "seed {seed}");
        }
    }
}

#[test]
fn a_river_crossing_a_curved_edge_is_refused_naming_both() {
    // The curved interface of the well-on-a-curve case, crossed by a river
    // between the curve's data points: the crossing with the chord is not
    // on the curve, so no node is made there.
    let mut g = curved_interface(&[(2.0, 1.0), (6.0, 1.5)]);
    g.add_embedded_line(&[7, 8]).unwrap();
    let error = g.validate().unwrap_err();
    assert_eq!(
        error,
        GeometryError::LineCrossesCurve {
            line: 0,
            segment: 0,
            domain: 1,
            ring: 0,
            edge: 1
        }
    );
    assert_eq!(error.meeting(), Some(Meeting::Crosses));
    assert!(error.to_string().starts_with(
        "embedded line 0, segment 0 crosses domain 1, ring 0, edge 1, which is curved"
    ));
    // Given as a data point of the curve and of the river, it is accepted.
    let mut given = g.clone();
    let node = given.add_point(4.2, 1.0, 0.4);
    given.domains[0].rings[0].points = vec![0, 1, node, 2, 3, 4];
    given.domains[0].rings[0].curved = vec![false, true, true, true, false, false];
    given.domains[1].rings[0].points = vec![1, 5, 6, 3, 2, node];
    given.domains[1].rings[0].curved = vec![false, false, false, true, true, true];
    given.embedded.lines[0] = vec![7, node, 8];
    given.name = "river_through_a_curve_point".into();
    let (_, mesh) = mesh_and_verify(&given);
    let at = node_at(&mesh, 4.2, 1.0);
    assert!(line_chain(&mesh, 0).contains(&at));
}

#[test]
fn a_river_through_a_corner_it_does_not_list_is_split_there() {
    // From domain 1 through the corner (4, 4) of domains 1, 2 and 3 into
    // domain 3: the corner becomes a point of the river.
    let mut geometry = t_junction();
    let a = geometry.add_point(2.0, 2.0, 0.3);
    let b = geometry.add_point(6.0, 6.0, 0.3);
    geometry.add_embedded_line(&[a, b]).unwrap();
    let (valid, mesh) = mesh_and_verify(&geometry);
    let splits: Vec<(u32, u32)> = valid
        .line_splits
        .iter()
        .map(|s| (s.line, s.point))
        .collect();
    assert_eq!(splits, vec![(0, 4)]);
    assert!(valid.crossings.is_empty() && valid.clipped_pieces.is_empty());
    assert_eq!(
        valid.repaired.as_ref().unwrap().embedded.lines,
        vec![vec![a, 4, b]]
    );
    assert!(line_chain(&mesh, 0).contains(&node_at(&mesh, 4.0, 4.0)));
    // The same geometry validates the same way every time.
    assert_eq!(geometry.validate(), Ok(valid));
}

#[test]
fn fifty_thousand_t_junctions_on_one_edge_are_repaired_in_near_linear_time() {
    // Domain 1 = [0, n] x [0, 1] with its top as one edge; domain 2 on top
    // of it, [0, n] x [1, 2], with a point at every integer of their
    // interface: n - 1 T-junctions on domain 1's top edge.
    let n = 50_000u32;
    let mut g = Geometry::new();
    let bottom = [g.add_point(0.0, 0.0, 1.0), g.add_point(n as f64, 0.0, 1.0)];
    let interface: Vec<u32> = (0..=n).map(|k| g.add_point(k as f64, 1.0, 1.0)).collect();
    let top = [g.add_point(n as f64, 2.0, 1.0), g.add_point(0.0, 2.0, 1.0)];
    g.add_domain(1).unwrap();
    g.add_ring(
        1,
        &[bottom[0], bottom[1], interface[n as usize], interface[0]],
        None,
    )
    .unwrap();
    let mut upper: Vec<u32> = interface.clone();
    upper.extend(top);
    g.add_domain(2).unwrap();
    g.add_ring(2, &upper, None).unwrap();
    let start = std::time::Instant::now();
    let valid = g.validate().expect("repaired");
    let seconds = start.elapsed().as_secs_f64();
    assert_eq!(valid.ring_splits.len(), n as usize - 1);
    let repaired = valid.repaired.as_ref().unwrap();
    // Domain 1's top now runs back through every interface point, in order.
    let ring = &repaired.domains[0].rings[0].points;
    assert_eq!(ring.len(), 4 + n as usize - 1);
    assert!(ring[2..].windows(2).all(|w| w[0] == w[1] + 1));
    // Shared edges: every interface edge is used by both domains.
    assert!(valid.edges.iter().filter(|e| e.uses.len() == 2).count() == n as usize);
    // Generous (shared machine); a loop over all pairs would take minutes.
    assert!(seconds < 5.0, "{seconds:.2} s");
}

#[test]
fn a_river_across_the_notch_of_a_u_shaped_domain_loses_the_piece_in_the_notch() {
    let mut g = Geometry::new();
    for (x, y) in [
        (0.0, 0.0),
        (3.0, 0.0),
        (3.0, 3.0),
        (2.0, 3.0),
        (2.0, 1.0),
        (1.0, 1.0),
        (1.0, 3.0),
        (0.0, 3.0),
    ] {
        g.add_point(x, y, 0.25);
    }
    g.add_domain(1).unwrap();
    g.add_ring(1, &[0, 1, 2, 3, 4, 5, 6, 7], None).unwrap();
    let a = g.add_point(0.5, 2.0, 0.1);
    let b = g.add_point(2.5, 2.2, 0.1);
    g.add_embedded_line(&[a, b]).unwrap();
    g.name = "u_notch_river".into();
    let (valid, mesh) = mesh_and_verify(&g);
    // Two crossings, on x = 1 and x = 2; the piece between them (its two
    // ends both on the boundary) lies in the notch.
    assert_eq!(valid.crossings.len(), 2);
    let left = valid.crossings.iter().find(|c| c.x == 1.0).unwrap().point;
    let right = valid.crossings.iter().find(|c| c.x == 2.0).unwrap().point;
    assert_eq!(
        valid.clipped_pieces,
        vec![psmesh::ClippedPiece {
            line: 0,
            points: vec![left, right]
        }]
    );
    assert_eq!(
        valid.repaired.as_ref().unwrap().embedded.lines,
        vec![vec![a, left], vec![right, b]]
    );
    assert_eq!(mesh.report.clipped_pieces, 1);
    assert_eq!(mesh.report.crossing_nodes, 2);
}
