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
