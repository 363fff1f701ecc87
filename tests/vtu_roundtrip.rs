//! Meshes made by `psmesh::generate` survive a trip through a `.vtu` file
//! bit for bit, and the same input writes the same bytes.

use std::path::Path;

use psmesh::export::{read_vtu, write_vtu, VtuMesh};
use psmesh::{Geometry, Mesh, Options};

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/geometries/");
const EXAMPLES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/");

fn mesh_of(path: &str) -> Mesh {
    let geometry =
        Geometry::from_json_file(Path::new(path)).unwrap_or_else(|e| panic!("{path}: {e}"));
    psmesh::generate(&geometry, &Options::default()).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn vtu_bytes(mesh: &Mesh) -> Vec<u8> {
    let mut bytes = Vec::new();
    write_vtu(mesh, &mut bytes).expect("write .vtu to memory");
    bytes
}

fn assert_same_bits(mesh: &Mesh, back: &VtuMesh) {
    assert_eq!(back.triangles, mesh.triangles);
    assert_eq!(back.triangle_domain, mesh.triangle_domain);
    assert_eq!(back.nodes.len(), mesh.nodes.len());
    for (i, (read, written)) in back.nodes.iter().zip(&mesh.nodes).enumerate() {
        assert_eq!(
            read.map(f64::to_bits),
            written.map(f64::to_bits),
            "node {i}"
        );
    }
    for (i, (read, written)) in back.node_spacing.iter().zip(&mesh.node_spacing).enumerate() {
        assert_eq!(read.to_bits(), written.to_bits(), "spacing of node {i}");
    }
    assert_eq!(back.node_spacing.len(), mesh.node_spacing.len());
}

fn round_trip(path: &str) {
    let mesh = mesh_of(path);
    assert!(!mesh.triangles.is_empty(), "{path}: empty mesh");
    let bytes = vtu_bytes(&mesh);
    let back = read_vtu(&bytes[..]).unwrap_or_else(|e| panic!("{path}: {e}"));
    assert_same_bits(&mesh, &back);
}

#[test]
fn square_round_trips_bitwise() {
    round_trip(&format!("{SHARED}square.json"));
}

#[test]
fn concave_slots_round_trips_bitwise() {
    round_trip(&format!("{SHARED}concave_slots.json"));
}

#[test]
fn plate_with_hole_example_round_trips_bitwise() {
    let path = format!("{EXAMPLES}plate_with_hole.json");
    round_trip(&path);
    // The example is graded: the finest spacing (0.04, on the hole) and the
    // coarsest (0.3, at the right corners) both show up in the mesh.
    let mesh = mesh_of(&path);
    let finest = mesh
        .node_spacing
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min);
    let coarsest = mesh.node_spacing.iter().cloned().fold(0.0, f64::max);
    assert!(finest <= 0.04 * (1.0 + 1e-12), "finest spacing {finest}");
    assert!(
        coarsest >= 0.3 * (1.0 - 1e-12),
        "coarsest spacing {coarsest}"
    );
}

#[test]
fn same_input_writes_identical_bytes() {
    let path = format!("{SHARED}square.json");
    assert_eq!(vtu_bytes(&mesh_of(&path)), vtu_bytes(&mesh_of(&path)));
}
