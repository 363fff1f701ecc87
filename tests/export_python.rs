//! Other programs read psmesh's files: meshio (VTU, MSH 4.1, MSH 2.2), the
//! gmsh Python API (MSH 4.1, 2.2) and FloPy (MODFLOW 6 DISV, per triangle and
//! Voronoi dual, one layer, three with IDOMAIN, three with one domain's own
//! elevations), on three shared cases, aquifer_utm at UTM coordinates
//! among them. The checks are the Python scripts in tests/python; a missing
//! Python package fails these tests (./run-tests.sh installs them).

mod common;
mod export_support;

use export_support::{boundary_area, domain_counts, mesh, python, CASES};
use psmesh::export::{
    voronoi_dual, write_file, DomainElevations, Format, VtuEncoding, WriteOptions,
};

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

/// psmesh's own cells for the FloPy check: `nlay N active K`, then each
/// cell's area, centre, top and layer bottoms (shortest round-trip form).
/// The elevations come from the options by the cell's domain, found from
/// the triangles (a Voronoi cell: the lowest id among its node's).
fn expected_cells(
    mesh: &psmesh::Mesh,
    format: Format,
    options: &WriteOptions,
    path: &std::path::Path,
) -> String {
    let polygon_area = |ring: &[[f64; 2]]| {
        let o = ring[0];
        let mut twice = 0.0;
        for k in 1..ring.len() - 1 {
            let (a, b) = (ring[k], ring[k + 1]);
            twice += (a[0] - o[0]) * (b[1] - o[1]) - (b[0] - o[0]) * (a[1] - o[1]);
        }
        0.5 * twice.abs()
    };
    let (cells, active): (Vec<(f64, [f64; 2])>, Vec<bool>) = if format == Format::DisvVoronoi {
        let grid = voronoi_dual(mesh).expect("dual");
        grid.cells
            .iter()
            .zip(&grid.centres)
            .zip(&grid.cell_domains)
            .map(|((cell, &centre), domains)| {
                let ring: Vec<[f64; 2]> = cell.iter().map(|&v| grid.vertices[v as usize]).collect();
                (
                    (polygon_area(&ring), centre),
                    domains.iter().any(|d| options.active_domains.contains(d)),
                )
            })
            .unzip()
    } else {
        mesh.triangles
            .iter()
            .zip(&mesh.triangle_domain)
            .map(|(&[a, b, c], d)| {
                let [pa, pb, pc] = [a, b, c].map(|v| mesh.nodes[v as usize]);
                let centre = [
                    pa[0] + ((pb[0] - pa[0]) + (pc[0] - pa[0])) / 3.0,
                    pa[1] + ((pb[1] - pa[1]) + (pc[1] - pa[1])) / 3.0,
                ];
                (
                    (polygon_area(&[pa, pb, pc]), centre),
                    options.active_domains.contains(d),
                )
            })
            .unzip()
    };
    let nlay = options.layer_botm.len().max(1);
    let cell_domain: Vec<i32> = if format == Format::DisvVoronoi {
        let mut lowest = vec![i32::MAX; mesh.nodes.len()];
        for (t, &d) in mesh.triangles.iter().zip(&mesh.triangle_domain) {
            for &v in t {
                lowest[v as usize] = lowest[v as usize].min(d);
            }
        }
        lowest
    } else {
        mesh.triangle_domain.clone()
    };
    let elevations = |domain: i32| -> Vec<f64> {
        match options
            .domain_elevations
            .iter()
            .find(|e| e.domain == domain)
        {
            Some(e) => std::iter::once(e.top)
                .chain(e.botm.iter().copied())
                .collect(),
            None if options.layer_botm.is_empty() => vec![options.top, options.botm],
            None => std::iter::once(options.top)
                .chain(options.layer_botm.iter().copied())
                .collect(),
        }
    };
    let active = if options.active_domains.is_empty() {
        -1
    } else {
        active.iter().filter(|&&a| a).count() as i64
    };
    let mut text = format!("nlay {nlay} active {active}\n");
    for ((area, [x, y]), &domain) in cells.into_iter().zip(&cell_domain) {
        text.push_str(&format!("{area:?} {x:?} {y:?}"));
        for z in elevations(domain) {
            text.push_str(&format!(" {z:?}"));
        }
        text.push('\n');
    }
    std::fs::write(path, text).expect("expected cells");
    path.to_str().expect("UTF-8 temp path").to_owned()
}

/// FloPy loads every DISV variant psmesh writes (one cell per triangle and
/// the Voronoi dual; one layer, three layers with an IDOMAIN, and three
/// layers with one domain's own elevations, on nested_three) into a
/// VertexGrid whose layers,
/// IDOMAIN, cell areas, centres, tops and bottoms are psmesh's.
#[test]
fn flopy_cells_agree_with_psmesh_in_every_disv_variant() {
    for case in CASES {
        let mesh = mesh(case);
        let domain = mesh.triangle_domain[0];
        let dir = tempfile::tempdir().unwrap();
        let mut arguments: Vec<String> = Vec::new();
        let variants = [
            WriteOptions {
                top: 10.0,
                botm: -25.5,
                ..WriteOptions::default()
            },
            WriteOptions {
                top: 0.0,
                layer_botm: vec![-10.0, -15.0, -25.0],
                active_domains: vec![domain],
                ..WriteOptions::default()
            },
            WriteOptions {
                top: 0.0,
                layer_botm: vec![-10.0, -15.0, -25.0],
                domain_elevations: vec![DomainElevations {
                    domain,
                    top: 2.5,
                    botm: vec![-8.25, -17.0, -30.5],
                }],
                ..WriteOptions::default()
            },
        ];
        for (k, options) in variants.iter().enumerate() {
            // Elevations by domain on the multi-domain case only (FloPy is slow to load).
            if !options.domain_elevations.is_empty() && case != "nested_three.json" {
                continue;
            }
            for format in [Format::Disv, Format::DisvVoronoi] {
                let path = written(
                    case,
                    dir.path(),
                    &format!("{k}-{format:?}.disv"),
                    format,
                    options,
                );
                let expected = expected_cells(
                    mesh,
                    format,
                    options,
                    &dir.path().join(format!("{k}-{format:?}.expected")),
                );
                let cells = if format == Format::Disv {
                    mesh.triangles.len()
                } else {
                    mesh.nodes.len()
                };
                arguments.extend([
                    path,
                    cells.to_string(),
                    format!("{:e}", boundary_area(mesh)),
                    expected,
                ]);
            }
        }
        let arguments: Vec<&str> = arguments.iter().map(String::as_str).collect();
        python("check_disv.py", &arguments);
    }
}
