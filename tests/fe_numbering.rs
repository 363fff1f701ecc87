//! The finite-element outputs on the shared cases: the matrix pattern
//! (`Mesh::node_adjacency`) is the mesh's edges and the diagonal, and the
//! reverse Cuthill-McKee numbering (`Options::renumber`) gives the same
//! mesh with a bandwidth within 5 % of Gmsh's RCMK on the same mesh
//! (`tests/python/check_rcm_gmsh.py`; a missing gmsh package fails it).

mod common;
mod export_support;

use std::collections::BTreeSet;

use psmesh::export::{write_file, Format, WriteOptions};
use psmesh::{InteriorMethod, Mesh, Options, PatternMeasures, Renumber, NO_NEIGHBOR};

/// Options for a shared case: the default, but the direct method for the
/// ratio_* cases, which the default method meshes slowly.
fn options_for(case: &str, renumber: Renumber) -> Options {
    Options {
        method: if case.starts_with("ratio_") {
            InteriorMethod::Direct
        } else {
            InteriorMethod::Quality
        },
        renumber,
        ..Options::default()
    }
}

/// A boundary edge by its end positions (bits), domain, ring and edge.
type PlacedEdge = ([u64; 2], [u64; 2], i32, u32, u32);

fn mesh(case: &str, renumber: Renumber) -> Mesh {
    psmesh::generate(&common::shared_case(case), &options_for(case, renumber))
        .unwrap_or_else(|e| panic!("{case}: {e}"))
}

/// The triangles by their corner coordinates (bits), with their domain.
fn triangle_set(mesh: &Mesh) -> BTreeSet<([[u64; 2]; 3], i32)> {
    mesh.triangles
        .iter()
        .zip(&mesh.triangle_domain)
        .map(|(t, &d)| {
            let mut corners = t.map(|v| mesh.nodes[v as usize].map(f64::to_bits));
            corners.sort();
            (corners, d)
        })
        .collect()
}

#[test]
fn the_pattern_is_the_edges_and_the_diagonal() {
    for case in ["disk.json", "nine_domains.json", "aquifer_utm.json"] {
        let mesh = mesh(case, Renumber::Hilbert);
        let pattern = mesh.node_adjacency();
        let mut edges = BTreeSet::new();
        for t in &mesh.triangles {
            for i in 0..3 {
                let (a, b) = (t[i], t[(i + 1) % 3]);
                edges.insert((a.min(b), a.max(b)));
            }
        }
        assert_eq!(pattern.rows(), mesh.nodes.len(), "{case}");
        assert_eq!(
            pattern.columns.len(),
            mesh.nodes.len() + 2 * edges.len(),
            "{case}: n + 2 x edges entries"
        );
        for i in 0..pattern.rows() {
            let row = pattern.row(i);
            assert!(
                row.windows(2).all(|w| w[0] < w[1]),
                "{case}: row {i} sorted"
            );
            assert!(row.contains(&(i as u32)), "{case}: diagonal of row {i}");
            for &j in row.iter().filter(|&&j| j as usize != i) {
                let key = ((i as u32).min(j), (i as u32).max(j));
                assert!(edges.contains(&key), "{case}: ({i}, {j}) is not an edge");
            }
        }
        let measures = PatternMeasures::of_mesh(&mesh);
        assert_eq!(measures.bandwidth as usize, mesh.report.bandwidth, "{case}");
        assert_eq!(measures.profile as usize, mesh.report.profile, "{case}");
    }
}

#[test]
fn rcm_gives_the_same_mesh_with_a_smaller_band_on_every_shared_case() {
    for case in common::shared_case_names() {
        let hilbert = mesh(&case, Renumber::Hilbert);
        let rcm = mesh(&case, Renumber::Rcm);
        assert_eq!(
            triangle_set(&hilbert),
            triangle_set(&rcm),
            "{case}: same triangles"
        );
        assert_eq!(hilbert.boundary_edges.len(), rcm.boundary_edges.len());
        // Boundary edges and neighbour links follow the new numbers.
        let positions = |m: &Mesh| -> BTreeSet<PlacedEdge> {
            m.boundary_edges
                .iter()
                .map(|e| {
                    let [a, b] = e.nodes.map(|v| m.nodes[v as usize].map(f64::to_bits));
                    (a, b, e.domain, e.ring, e.edge)
                })
                .collect()
        };
        assert_eq!(
            positions(&hilbert),
            positions(&rcm),
            "{case}: boundary edges"
        );
        for (t, across) in rcm.neighbors.iter().enumerate() {
            for (i, &other) in across.iter().enumerate() {
                if other != NO_NEIGHBOR {
                    let tri = rcm.triangles[t];
                    let o = rcm.triangles[other as usize];
                    assert!(
                        o.contains(&tri[(i + 1) % 3]) && o.contains(&tri[(i + 2) % 3]),
                        "{case}: link {t}.{i}"
                    );
                }
            }
        }
        for w in rcm.triangles.windows(2) {
            assert!(
                w[0].iter().min() <= w[1].iter().min(),
                "{case}: triangles by lowest node"
            );
        }
        let report = &rcm.report;
        assert_eq!(report.bandwidth_before, hilbert.report.bandwidth, "{case}");
        assert_eq!(report.profile_before, hilbert.report.profile, "{case}");
        assert!(
            report.bandwidth < report.bandwidth_before && report.profile < report.profile_before,
            "{case}: {report:?}"
        );
        // Deterministic, whatever the thread count.
        let again = psmesh::generate(
            &common::shared_case(&case),
            &Options {
                threads: 1,
                ..options_for(&case, Renumber::Rcm)
            },
        )
        .unwrap();
        assert_eq!(again.nodes, rcm.nodes, "{case}");
        assert_eq!(again.triangles, rcm.triangles, "{case}");
    }
}

#[test]
fn rcm_bandwidth_is_within_five_per_cent_of_gmsh_rcmk() {
    let dir = tempfile::tempdir().unwrap();
    let mut table = Vec::new();
    for case in common::shared_case_names() {
        let hilbert = mesh(&case, Renumber::Hilbert);
        let rcm = mesh(&case, Renumber::Rcm);
        let path = dir.path().join(case.replace(".json", ".msh"));
        write_file(&hilbert, &path, Format::Msh41, &WriteOptions::default()).unwrap();
        let out = export_support::python(
            "check_rcm_gmsh.py",
            &[
                path.to_str().unwrap(),
                &rcm.report.bandwidth.to_string(),
                "1.05",
            ],
        );
        table.push(format!(
            "{case}: nodes {}, Hilbert {} / {}, RCM {} / {}, {}",
            rcm.nodes.len(),
            hilbert.report.bandwidth,
            hilbert.report.profile,
            rcm.report.bandwidth,
            rcm.report.profile,
            out.trim()
        ));
    }
    println!("bandwidth / profile\n{}", table.join("\n"));
}
