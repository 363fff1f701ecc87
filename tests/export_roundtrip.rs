//! psmesh reads its own VTU (three encodings), MSH 4.1 and 2.2 and Triangle
//! files back and gets the same mesh, on three shared cases.

mod common;
mod export_support;

use std::collections::BTreeSet;

use export_support::{mesh, CASES};
use psmesh::export::{
    read_file, read_triangle, write_file, ExportError, Format, ReadMesh, VtuEncoding, WriteOptions,
};
use psmesh::{Mesh, NO_NEIGHBOR};

fn bits(nodes: &[[f64; 2]]) -> Vec<[u64; 2]> {
    nodes.iter().map(|p| p.map(f64::to_bits)).collect()
}

/// Nodes bit for bit, spacing bit for bit, triangles, domains.
fn assert_same_elements(case: &str, what: &str, mesh: &Mesh, back: &ReadMesh) {
    assert_eq!(bits(&back.nodes), bits(&mesh.nodes), "{case} {what}: nodes");
    let spacing = |v: &[f64]| v.iter().map(|s| s.to_bits()).collect::<Vec<_>>();
    assert_eq!(
        spacing(&back.node_spacing),
        spacing(&mesh.node_spacing),
        "{case} {what}: spacing"
    );
    assert_eq!(back.triangles, mesh.triangles, "{case} {what}: triangles");
    assert_eq!(
        back.triangle_domain, mesh.triangle_domain,
        "{case} {what}: domains"
    );
}

fn write_read(case: &str, format: Format, options: &WriteOptions, name: &str) -> ReadMesh {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    write_file(mesh(case), &path, format, options).unwrap_or_else(|e| panic!("{case}: {e}"));
    read_file(&path).unwrap_or_else(|e| panic!("{case} {name}: {e}"))
}

#[test]
fn vtu_round_trips_exactly_in_every_encoding() {
    for case in CASES {
        let mesh = mesh(case);
        for encoding in [VtuEncoding::Ascii, VtuEncoding::Base64, VtuEncoding::Raw] {
            let options = WriteOptions {
                vtu_encoding: encoding,
                quality: true,
                ..WriteOptions::default()
            };
            let back = write_read(case, Format::Vtu, &options, "m.vtu");
            let what = format!("{encoding:?}");
            assert_same_elements(case, &what, mesh, &back);
            // Every boundary edge with its domain, ring and edge position.
            let written: Vec<_> = mesh
                .boundary_edges
                .iter()
                .map(|e| (e.nodes, e.domain, e.ring, e.edge))
                .collect();
            let read: Vec<_> = back
                .boundary_edges
                .iter()
                .map(|e| (e.nodes, e.domain, e.ring, e.edge))
                .collect();
            assert_eq!(read, written, "{case} {what}: boundary edges");
        }
    }
}

#[test]
fn msh_round_trips_in_both_versions() {
    for case in CASES {
        let mesh = mesh(case);
        for format in [Format::Msh41, Format::Msh22] {
            let back = write_read(case, format, &WriteOptions::default(), "m.msh");
            assert_same_elements(case, format.name(), mesh, &back);
            // MSH keeps each edge's ring (physical group), not its position in the ring.
            let written: Vec<_> = mesh
                .boundary_edges
                .iter()
                .map(|e| (e.nodes, e.domain, e.ring))
                .collect();
            let read: Vec<_> = back
                .boundary_edges
                .iter()
                .map(|e| (e.nodes, e.domain, e.ring))
                .collect();
            assert_eq!(read, written, "{case} {format}: boundary edges");
        }
    }
}

/// The `.neigh` file: neighbour of each triangle, -1 on the boundary.
fn read_neigh(text: &str, base: i64) -> Vec<[u32; 3]> {
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Vec<i64> = l.split_whitespace().map(|w| w.parse().unwrap()).collect();
            [1, 2, 3].map(|k| {
                if v[k] < 0 {
                    NO_NEIGHBOR
                } else {
                    (v[k] - base) as u32
                }
            })
        })
        .collect()
}

#[test]
fn triangle_files_round_trip_one_and_zero_based() {
    for case in CASES {
        let mesh = mesh(case);
        for base in [1u32, 0] {
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join("m.node");
            let options = WriteOptions {
                index_base: base,
                ..WriteOptions::default()
            };
            write_file(mesh, &path, Format::Triangle, &options).unwrap();
            let mut names: Vec<String> = std::fs::read_dir(dir.path())
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            names.sort();
            assert_eq!(names, ["m.ele", "m.neigh", "m.node", "m.poly"]);
            let text = |ext: &str| std::fs::read_to_string(path.with_extension(ext)).unwrap();
            let back = read_triangle(&text("node"), &text("ele"), Some(&text("poly"))).unwrap();
            assert_same_elements(case, &format!("triangle base {base}"), mesh, &back);
            assert_eq!(
                read_neigh(&text("neigh"), i64::from(base)),
                mesh.neighbors,
                "{case}"
            );
            // The segments are the boundary edges, each once, with their ring.
            let unique: BTreeSet<_> = mesh
                .boundary_edges
                .iter()
                .map(|e| (e.nodes[0].min(e.nodes[1]), e.nodes[0].max(e.nodes[1])))
                .collect();
            let read: BTreeSet<_> = back
                .boundary_edges
                .iter()
                .map(|e| (e.nodes[0].min(e.nodes[1]), e.nodes[0].max(e.nodes[1])))
                .collect();
            assert_eq!(read, unique, "{case} base {base}: segments");
            for e in &back.boundary_edges {
                let original = mesh
                    .boundary_edges
                    .iter()
                    .find(|o| o.nodes == e.nodes || o.nodes == [e.nodes[1], e.nodes[0]])
                    .unwrap();
                assert_eq!(
                    (e.domain, e.ring),
                    (original.domain, original.ring),
                    "{case}"
                );
            }
            // One hole point per hole: aquifer_utm has one, flange seven, nested_three none.
            let poly = text("poly");
            let records: Vec<&str> = poly
                .lines()
                .filter(|l| !l.trim_start().starts_with('#') && !l.trim().is_empty())
                .collect();
            let holes: usize = records[2 + unique.len()].trim().parse().unwrap();
            let expected = match case {
                "flange.json" => 7,
                "aquifer_utm.json" => 1,
                _ => 0,
            };
            assert_eq!(holes, expected, "{case}: hole points");
        }
    }
}

#[test]
fn unknown_extension_is_refused_and_unwritable_path_names_the_reason() {
    let mesh = mesh(CASES[0]);
    let error = read_file(std::path::Path::new("x.obj")).unwrap_err();
    assert!(matches!(error, ExportError::Unsupported { .. }), "{error}");
    let error = write_file(
        mesh,
        std::path::Path::new("/proc/psmesh-cannot-write-here/m.vtu"),
        Format::Vtu,
        &WriteOptions::default(),
    )
    .unwrap_err();
    assert!(error.is_io(), "{error}");
    assert!(
        error
            .to_string()
            .contains("/proc/psmesh-cannot-write-here/m.vtu"),
        "{error}"
    );
}

#[test]
fn same_mesh_writes_identical_bytes() {
    let mesh = mesh(CASES[0]);
    for format in [
        Format::Vtu,
        Format::Msh41,
        Format::Msh22,
        Format::Disv,
        Format::Svg,
    ] {
        let write = || {
            let mut bytes = Vec::new();
            psmesh::export::write_to(mesh, &mut bytes, format, &WriteOptions::default()).unwrap();
            bytes
        };
        assert_eq!(write(), write(), "{format}");
    }
}
