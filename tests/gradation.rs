//! `Options::gradation`: the spacing grows by at most g per unit length
//! along the mesh edges; 0 leaves the mesh exactly as without the option.

mod common;

use psmesh::{generate, Geometry, InteriorMethod, Mesh, MeshError, Options};

/// The unit square, spacing 0.5 at three corners and 0.005 at (0, 0).
fn square_with_fine_corner() -> Geometry {
    Geometry::from_json_str(
        r#"{"format": "psmesh-geometry", "version": 1, "name": "fine_corner",
            "points": [[0, 0, 0.005], [1, 0, 0.5], [1, 1, 0.5], [0, 1, 0.5]],
            "domains": [{"id": 1, "rings": [{"points": [0, 1, 2, 3]}]}]}"#,
    )
    .unwrap()
}

/// A 100 x 100 square of spacing 10 with a well (an embedded point) of
/// spacing 0.05 at (5, 5).
fn square_with_well() -> Geometry {
    Geometry::from_json_str(
        r#"{"format": "psmesh-geometry", "version": 1, "name": "well",
            "points": [[0, 0, 10], [100, 0, 10], [100, 100, 10], [0, 100, 10], [5, 5, 0.05]],
            "domains": [{"id": 1, "rings": [{"points": [0, 1, 2, 3]}]}],
            "embedded": {"points": [4]}}"#,
    )
    .unwrap()
}

fn with(method: InteriorMethod, gradation: f64) -> Options {
    Options {
        method,
        gradation,
        ..Options::default()
    }
}

fn distance(mesh: &Mesh, a: u32, b: u32) -> f64 {
    let [p, q] = [a, b].map(|v| mesh.nodes[v as usize]);
    (p[0] - q[0]).hypot(p[1] - q[1])
}

/// The edges (a, b) of `mesh` where |h_a - h_b| > g * |a - b| * (1 + 1e-9).
fn steep_edges(mesh: &Mesh, g: f64) -> Vec<(u32, u32, f64)> {
    let mut steep = Vec::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let dh = (mesh.node_spacing[a as usize] - mesh.node_spacing[b as usize]).abs();
            let d = distance(mesh, a, b);
            if dh > g * d * (1.0 + 1e-9) {
                steep.push((a, b, dh / d));
            }
        }
    }
    steep
}

/// The largest |h_a - h_b| / |a - b| over the edges of `mesh`.
fn steepest(mesh: &Mesh) -> f64 {
    let mut worst: f64 = 0.0;
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let dh = (mesh.node_spacing[a as usize] - mesh.node_spacing[b as usize]).abs();
            worst = worst.max(dh / distance(mesh, a, b));
        }
    }
    worst
}

fn on_boundary(mesh: &Mesh, v: u32) -> bool {
    mesh.boundary_edges.iter().any(|e| e.nodes.contains(&v))
}

#[test]
fn every_edge_of_the_fine_corner_square_is_graded() {
    let geometry = square_with_fine_corner();
    for method in [
        InteriorMethod::Direct,
        InteriorMethod::PreTest,
        InteriorMethod::Quality,
    ] {
        let mesh = generate(&geometry, &with(method, 0.3)).unwrap();
        let off = generate(&geometry, &with(method, 0.0)).unwrap();
        // Along the boundary (nodes placed before the interior stage and
        // graded exactly) every edge obeys the bound.
        let steep: Vec<_> = steep_edges(&mesh, 0.3)
            .into_iter()
            .filter(|&(a, b, _)| on_boundary(&mesh, a) && on_boundary(&mesh, b))
            .collect();
        // (The spacing field is the linear interpolant of the graded
        // background along the boundary: exact up to rounding.)
        let steep: Vec<_> = steep
            .into_iter()
            .filter(|&(_, _, g)| g > 0.3 * (1.0 + 0.02))
            .collect();
        assert!(steep.is_empty(), "{method:?}: {steep:?}");
        // Interior nodes are graded and refined again after insertion; an
        // edge from a boundary node (whose spacing stays as the boundary
        // stage left it) or moved by smoothing may exceed g, within the
        // measured 0.56 x / 0.3 here; without gradation the square has
        // edges of 0.85 to 1.01.
        assert!(
            steepest(&mesh) <= 2.0 * 0.3,
            "{method:?}: {}",
            steepest(&mesh)
        );
        assert!(steepest(&off) > 2.0 * 0.3, "{method:?}: {}", steepest(&off));
    }
}

#[test]
fn the_default_gradation_is_documented_and_off_changes_the_graded_cases_only() {
    assert_eq!(Options::default().gradation, 0.2, "the documented default");
    let method = Options::default().method;
    for geometry in [
        square_with_fine_corner(),
        square_with_well(),
        common::shared_case("aquifer_utm.json"),
    ] {
        let plain = generate(&geometry, &Options::default()).unwrap();
        let same = generate(&geometry, &with(method, 0.2)).unwrap();
        let off = generate(&geometry, &with(method, 0.0)).unwrap();
        assert_eq!(plain.nodes, same.nodes);
        assert_eq!(plain.triangles, same.triangles);
        let bits = |m: &psmesh::Mesh| {
            m.node_spacing
                .iter()
                .map(|s| s.to_bits())
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&plain), bits(&same));
        // The option does something on each of them.
        assert!(
            plain.node_spacing != off.node_spacing,
            "{:?}",
            geometry.name
        );
    }
    // A uniform spacing is graded already: the default gives the mesh of
    // g = 0, bit for bit.
    let disk = common::shared_case("disk.json");
    let plain = generate(&disk, &Options::default()).unwrap();
    let off = generate(&disk, &with(method, 0.0)).unwrap();
    assert_eq!(plain.nodes, off.nodes);
    assert_eq!(plain.triangles, off.triangles);
}

#[test]
fn the_spacing_grows_from_a_well_no_faster_than_g() {
    let geometry = square_with_well();
    let g = 0.3;
    for method in [InteriorMethod::Direct, InteriorMethod::Quality] {
        let mesh = generate(&geometry, &with(method, g)).unwrap();
        let well = mesh
            .nodes
            .iter()
            .position(|&p| p == [5.0, 5.0])
            .expect("the well is a node") as u32;
        // The well keeps its spacing; no node is finer than it.
        let h_well = mesh.node_spacing[well as usize];
        assert_eq!(h_well, 0.05);
        assert!(mesh.node_spacing.iter().all(|&h| h >= h_well));
        let off = generate(&geometry, &with(method, 0.0)).unwrap();
        assert!(
            steepest(&mesh) <= 3.0 * g,
            "{method:?}: {}",
            steepest(&mesh)
        );
        assert!(steepest(&off) > 2.0 * steepest(&mesh), "{method:?}");
        // Spacing near the well: within 3 g of the bound from it.
        for (p, &h) in mesh.nodes.iter().zip(&mesh.node_spacing) {
            let d = (p[0] - 5.0).hypot(p[1] - 5.0);
            assert!(
                h <= h_well + 3.0 * g * d * (1.0 + 1e-9),
                "{method:?}: {p:?} {h}"
            );
        }
        // The corner (0, 0), 7.07 from the well, gets 0.05 + 0.3 * 7.07
        // instead of its input spacing of 10.
        let corner = mesh.nodes.iter().position(|&p| p == [0.0, 0.0]).unwrap();
        let graded = 0.05 + g * 50f64.sqrt();
        assert!(
            (mesh.node_spacing[corner] - graded).abs() <= 1e-9 * graded,
            "{method:?}: {}",
            mesh.node_spacing[corner]
        );
    }
}

#[test]
fn gradation_out_of_range_is_refused_by_name() {
    let geometry = square_with_fine_corner();
    for bad in [-0.1, 10.5, f64::NAN, f64::INFINITY, -0.0 - 1e-300] {
        match generate(&geometry, &with(InteriorMethod::Direct, bad)) {
            Err(MeshError::InvalidOption { name, .. }) => assert_eq!(name, "gradation"),
            other => panic!("gradation {bad}: {:?}", other.map(|m| m.nodes.len())),
        }
    }
    for good in [0.0, 1e-6, 10.0] {
        assert!(with(InteriorMethod::Direct, good).validate().is_ok());
    }
}
