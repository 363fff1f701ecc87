//! Other programs read psmesh's files: meshio (VTU, MSH 4.1, MSH 2.2), the
//! gmsh Python API (MSH 4.1, 2.2) and FloPy (MODFLOW 6 DISV, per triangle and
//! Voronoi dual), on three shared cases, aquifer_utm at UTM coordinates
//! among them. The checks are the Python scripts in tests/python; a missing
//! Python package fails these tests (./run-tests.sh installs them).

mod common;
mod export_support;

use export_support::{boundary_area, domain_counts, mesh, python, CASES};
use psmesh::export::{write_file, Format, VtuEncoding, WriteOptions};

fn written(
    case: &str,
    dir: &std::path::Path,
    name: &str,
    format: Format,
    options: &WriteOptions,
) -> String {
    let path = dir.join(name);
    write_file(mesh(case), &path, format, options).unwrap_or_else(|e| panic!("{case}: {e}"));
    path.to_str().expect("UTF-8 temp path").to_owned()
}

#[test]
fn meshio_reads_vtu_in_every_encoding() {
    for case in CASES {
        let mesh = mesh(case);
        let dir = tempfile::tempdir().unwrap();
        for encoding in [VtuEncoding::Ascii, VtuEncoding::Base64, VtuEncoding::Raw] {
            let options = WriteOptions {
                vtu_encoding: encoding,
                ..WriteOptions::default()
            };
            let path = written(
                case,
                dir.path(),
                &format!("{encoding:?}.vtu"),
                Format::Vtu,
                &options,
            );
            python(
                "check_meshio.py",
                &[
                    &path,
                    &mesh.nodes.len().to_string(),
                    &mesh.triangles.len().to_string(),
                    &domain_counts(mesh),
                    &mesh.boundary_edges.len().to_string(),
                ],
            );
        }
    }
}

#[test]
fn meshio_and_gmsh_read_msh_41_and_22() {
    for case in CASES {
        let mesh = mesh(case);
        let dir = tempfile::tempdir().unwrap();
        for (name, format) in [("v41.msh", Format::Msh41), ("v22.msh", Format::Msh22)] {
            let path = written(case, dir.path(), name, format, &WriteOptions::default());
            let nodes = mesh.nodes.len().to_string();
            let triangles = mesh.triangles.len().to_string();
            let domains = domain_counts(mesh);
            python(
                "check_meshio.py",
                &[
                    &path,
                    &nodes,
                    &triangles,
                    &domains,
                    &mesh.boundary_edges.len().to_string(),
                ],
            );
            python("check_gmsh.py", &[&path, &nodes, &triangles, &domains]);
        }
    }
}

#[test]
fn flopy_loads_disv_one_cell_per_triangle() {
    for case in CASES {
        let mesh = mesh(case);
        let dir = tempfile::tempdir().unwrap();
        let options = WriteOptions {
            top: 10.0,
            botm: -25.5,
            ..WriteOptions::default()
        };
        let path = written(case, dir.path(), "t.disv", Format::Disv, &options);
        python(
            "check_disv.py",
            &[
                &path,
                &mesh.triangles.len().to_string(),
                &format!("{:e}", boundary_area(mesh)),
            ],
        );
    }
}

#[test]
fn flopy_loads_disv_voronoi_dual() {
    for case in CASES {
        let mesh = mesh(case);
        let dir = tempfile::tempdir().unwrap();
        let path = written(
            case,
            dir.path(),
            "v.disv",
            Format::DisvVoronoi,
            &WriteOptions::default(),
        );
        python(
            "check_disv.py",
            &[
                &path,
                &mesh.nodes.len().to_string(),
                &format!("{:e}", boundary_area(mesh)),
            ],
        );
    }
}
