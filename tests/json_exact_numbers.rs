//! Coordinates read from a JSON geometry file come out of the mesh bit for
//! bit: the reader rounds each decimal text to the nearest double, and the
//! mesher gives input points their exact input coordinates.

use std::collections::HashSet;

use psmesh::{generate, Geometry, Options};

/// Decimal texts of a square of side about 100 (x, y per corner,
/// counter-clockwise) and an embedded point inside it. The first x is one a
/// fast, inexact number reader gets one unit in the last place wrong.
const CORNERS: [(&str, &str); 4] = [
    ("-10846.774642989145", "5321.0987654321094"),
    ("-10746.123456789012", "5321.0987654321094"),
    ("-10746.123456789012", "5421.5555555555557"),
    ("-10846.774642989145", "5421.5555555555557"),
];
const INSIDE: (&str, &str) = ("-10796.333333333334", "5371.7777777777778");

fn file_text() -> String {
    let points: Vec<String> = CORNERS
        .iter()
        .chain([&INSIDE])
        .map(|(x, y)| format!("[{x}, {y}, 12.5]"))
        .collect();
    format!(
        r#"{{"format": "psmesh-geometry", "version": 1, "name": "exact numbers",
            "points": [{}],
            "domains": [{{"id": 1, "rings": [{{"points": [0, 1, 2, 3]}}]}}],
            "embedded": {{"points": [4]}}}}"#,
        points.join(", ")
    )
}

/// The nearest doubles to the texts (Rust's own parser rounds correctly).
fn expected_bits() -> Vec<(u64, u64)> {
    CORNERS
        .iter()
        .chain([&INSIDE])
        .map(|(x, y)| {
            let x: f64 = x.parse().expect("a number");
            let y: f64 = y.parse().expect("a number");
            (x.to_bits(), y.to_bits())
        })
        .collect()
}

#[test]
fn json_coordinates_reach_the_mesh_bit_for_bit() {
    let path = std::env::temp_dir().join(format!("psmesh-exact-{}.json", std::process::id()));
    std::fs::write(&path, file_text()).expect("write the scratch file");
    let read = Geometry::from_json_file(&path);
    let _ = std::fs::remove_file(&path);
    let geometry = read.expect("a valid geometry file");

    let expected = expected_bits();
    let read_bits: Vec<(u64, u64)> = geometry
        .points
        .iter()
        .map(|p| (p.x.to_bits(), p.y.to_bits()))
        .collect();
    assert_eq!(
        read_bits, expected,
        "the reader rounds to the nearest double"
    );

    let mesh = generate(&geometry, &Options::default()).expect("the square meshes");
    assert!(
        mesh.triangles.len() > 50,
        "{} triangles",
        mesh.triangles.len()
    );
    let nodes: HashSet<(u64, u64)> = mesh
        .nodes
        .iter()
        .map(|[x, y]| (x.to_bits(), y.to_bits()))
        .collect();
    for (point, bits) in expected.iter().enumerate() {
        assert!(
            nodes.contains(bits),
            "input point {point} ({}, {}) is not a mesh node bit for bit",
            f64::from_bits(bits.0),
            f64::from_bits(bits.1)
        );
    }
}
