//! psmesh's DISV grids as MODFLOW 6 reads them (tests/mf6_support): every
//! pair of neighbouring cells shares exactly one edge, whose length is the
//! whole shared boundary, on the Voronoi dual and the triangle grid of
//! every shared geometry; and the steady Thiem pumping test on the dual,
//! solved with MODFLOW 6's conductances, is within 0.3 % of Thiem's drawdown.

mod common;
mod mf6_support;

use mf6_support::{parse_disv, relative_errors, thiem, thiem_disk, thiem_drawdown, Disv, RADIUS};
use psmesh::export::{voronoi_dual, write_to, Format, WriteOptions};
use psmesh::{Mesh, Options};

fn disv_of(mesh: &Mesh, format: Format) -> Disv {
    let mut bytes = Vec::new();
    write_to(mesh, &mut bytes, format, &WriteOptions::default()).expect("write");
    parse_disv(&String::from_utf8(bytes).expect("UTF-8"))
}

/// Perimeter of a mesh: the triangle edges with no triangle on the other side.
fn perimeter(mesh: &Mesh) -> f64 {
    let mut directed = std::collections::HashSet::new();
    for t in &mesh.triangles {
        for i in 0..3 {
            directed.insert((t[i], t[(i + 1) % 3]));
        }
    }
    directed
        .iter()
        .filter(|(a, b)| !directed.contains(&(*b, *a)))
        .map(|&(a, b)| {
            let (p, q) = (mesh.nodes[a as usize], mesh.nodes[b as usize]);
            (q[0] - p[0]).hypot(q[1] - p[1])
        })
        .sum()
}

fn mesh_area(mesh: &Mesh) -> f64 {
    mesh.triangles
        .iter()
        .map(|&[a, b, c]| {
            let [pa, pb, pc] = [a, b, c].map(|v| mesh.nodes[v as usize]);
            0.5 * ((pb[0] - pa[0]) * (pc[1] - pa[1]) - (pc[0] - pa[0]) * (pb[1] - pa[1]))
        })
        .sum()
}

/// True when `point` is inside cell `c` or one of its vertices (a boundary
/// node is a vertex of its dual cell): the crossing number of a ray to +x.
fn contains(disv: &Disv, c: usize, point: [f64; 2]) -> bool {
    let list = &disv.cells[c];
    let mut inside = false;
    for k in 0..list.len() {
        let (p, q) = (
            disv.vertices[list[k]],
            disv.vertices[list[(k + 1) % list.len()]],
        );
        if p == point {
            return true;
        }
        if (p[1] > point[1]) != (q[1] > point[1]) {
            let x = p[0] + (point[1] - p[1]) / (q[1] - p[1]) * (q[0] - p[0]);
            if x > point[0] {
                inside = !inside;
            }
        }
    }
    inside
}

/// Each neighbouring pair shares one edge (but the `bent` faces the dual
/// reported); the faces MODFLOW 6 sees cover every cell edge but the mesh's
/// perimeter (so each face is the whole shared boundary: nothing of it is
/// left out); areas are positive and sum to the mesh's; each cell contains
/// its centre.
fn check_faces(case: &str, what: &str, mesh: &Mesh, disv: &Disv, bent: usize) {
    let faces = disv.faces();
    let more = faces.iter().filter(|f| f.shared_edges > 1).count();
    assert_eq!(
        more, bent,
        "{case} ({what}): {more} pairs of cells share more than one edge, {bent} reported"
    );
    let mut total_edges = 0.0;
    for (c, list) in disv.cells.iter().enumerate() {
        for k in 0..list.len() {
            let (p, q) = (
                disv.vertices[list[k]],
                disv.vertices[list[(k + 1) % list.len()]],
            );
            total_edges += (q[0] - p[0]).hypot(q[1] - p[1]);
        }
        assert!(disv.area(c) > 0.0, "{case} ({what}): cell {c} area");
        assert!(
            contains(disv, c, disv.centres[c]),
            "{case} ({what}): cell {c} does not contain its centre {:?}",
            disv.centres[c]
        );
    }
    let widths: f64 = faces.iter().map(|f| f.hwva).sum();
    let boundary = perimeter(mesh);
    let scale = total_edges;
    assert!(
        bent > 0 || (total_edges - 2.0 * widths - boundary).abs() <= 1e-9 * scale,
        "{case} ({what}): cell edges {total_edges}, twice the face widths {}, perimeter {boundary}",
        2.0 * widths
    );
    assert!(
        (disv.unpaired_length() - boundary).abs() <= 1e-9 * scale,
        "{case} ({what}): unpaired edges {} vs perimeter {boundary}",
        disv.unpaired_length()
    );
    let area: f64 = (0..disv.cells.len()).map(|c| disv.area(c)).sum();
    let expected = mesh_area(mesh);
    assert!(
        (area - expected).abs() <= 1e-9 * expected,
        "{case} ({what}): cell areas sum to {area}, the mesh to {expected}"
    );
}

/// Every shared geometry, the extreme-ratio cases included, meshed with the
/// default options (what a user gets): no face of the dual stays bent, and
/// no pair of cells, dual or triangle, shares more than one edge.
#[test]
fn every_face_is_one_edge_on_every_shared_geometry() {
    for case in common::shared_case_names() {
        let geometry = common::shared_case(&case);
        let options = Options::default();
        let started = std::time::Instant::now();
        let mesh = psmesh::generate(&geometry, &options).unwrap_or_else(|e| panic!("{case}: {e}"));
        let bent = voronoi_dual(&mesh).expect("dual").bent_faces;
        assert_eq!(bent, 0, "{case}: bent faces");
        check_faces(
            &case,
            "Voronoi dual",
            &mesh,
            &disv_of(&mesh, Format::DisvVoronoi),
            bent,
        );
        check_faces(&case, "triangles", &mesh, &disv_of(&mesh, Format::Disv), 0);
        println!(
            "{case}: {} nodes, {} triangles, {bent} pairs of dual cells sharing more than one edge, 0 of triangles ({:.1} s)",
            mesh.nodes.len(),
            mesh.triangles.len(),
            started.elapsed().as_secs_f64()
        );
    }
}

#[test]
fn thiem_disk_on_the_dual_within_0_3_percent() {
    let mesh = common::mesh_default(&thiem_disk());
    let grid = voronoi_dual(&mesh).expect("dual");
    assert_eq!(grid.bent_faces, 0);
    let disv = disv_of(&mesh, Format::DisvVoronoi);
    check_faces("thiem disk", "Voronoi dual", &mesh, &disv, 0);
    let drawdown = thiem_drawdown(&disv);
    let (max, mean, count) = relative_errors(&disv.centres, &drawdown, thiem);
    println!(
        "Voronoi dual, MODFLOW 6's rule: {} cells, max relative drawdown error {:.3} %, mean {:.3} % ({count} cells between 0.05 R and 0.9 R)",
        disv.cells.len(),
        100.0 * max,
        100.0 * mean
    );
    assert!(count > 1000, "{count} cells compared");
    assert!(max <= 0.003, "max relative error {max}");

    // Triangle cells need XT3D, which this check does not emulate: their
    // figures are printed for the record, and held to the real MODFLOW 6.
    let triangles = disv_of(&mesh, Format::Disv);
    check_faces("thiem disk", "triangles", &mesh, &triangles, 0);
    let drawdown = thiem_drawdown(&triangles);
    let (max, mean, _) = relative_errors(&triangles.centres, &drawdown, thiem);
    println!(
        "triangles (no XT3D), MODFLOW 6's rule: {} cells, max relative drawdown error {:.2} %, mean {:.2} %",
        triangles.cells.len(),
        100.0 * max,
        100.0 * mean
    );
    assert!(RADIUS > 0.0 && max.is_finite());
}

#[test]
fn layered_thiem_disk_on_the_dual() {
    use mf6_support::{layered_drawdown, layered_exact, LAYER_BOTM};
    let mesh = common::mesh_default(&thiem_disk());
    let options = WriteOptions {
        top: 0.0,
        layer_botm: LAYER_BOTM.to_vec(),
        ..WriteOptions::default()
    };
    let mut bytes = Vec::new();
    write_to(&mesh, &mut bytes, Format::DisvVoronoi, &options).expect("write");
    let disv = parse_disv(&String::from_utf8(bytes).expect("UTF-8"));
    assert_eq!(disv.nlay, 3);
    assert_eq!(disv.botm.len(), 3);
    let drawdown = layered_drawdown(&disv);
    for (layer, name) in [(0, "upper aquifer"), (2, "lower aquifer (pumped)")] {
        let (max, mean, count) =
            relative_errors(&disv.centres, &drawdown[layer], |r| layered_exact(layer, r));
        println!(
            "three layers, Voronoi dual, MODFLOW 6's rule, {name}: {} cells, max relative drawdown error {:.3} %, mean {:.3} %",
            disv.cells.len(),
            100.0 * max,
            100.0 * mean
        );
        assert!(count > 1000);
        assert!(max <= 0.005, "{name}: max relative error {max}");
    }
    // The leaky layer's drawdown lies between the aquifers'.
    for (c, &m) in drawdown[1].iter().enumerate() {
        let (a, b) = (drawdown[0][c], drawdown[2][c]);
        assert!(
            m >= a.min(b) - 1e-6 && m <= a.max(b) + 1e-6,
            "cell {c}: {a} {m} {b}"
        );
    }
}

/// The layered test on a disk of two domains whose elevations differ (domain
/// 2 the same thickness, [`mf6_support::DOMAIN_2_OFFSET`] lower): each cell
/// gets its domain's TOP and BOTM (a cell on the interface domain 1's), the
/// faces follow MODFLOW 6's rule, and the drawdown is Hunt and Scott's.
#[test]
fn layered_thiem_disk_with_elevations_by_domain() {
    use mf6_support::{
        layered_drawdown, layered_exact, thiem_disk_two_domains, two_domain_elevations,
        DOMAIN_2_OFFSET, LAYER_BOTM,
    };
    let mesh = common::mesh_default(&thiem_disk_two_domains());
    let grid = voronoi_dual(&mesh).expect("dual");
    assert_eq!(grid.bent_faces, 0);
    let mut bytes = Vec::new();
    write_to(
        &mesh,
        &mut bytes,
        Format::DisvVoronoi,
        &two_domain_elevations(),
    )
    .expect("write");
    let disv = parse_disv(&String::from_utf8(bytes).expect("UTF-8"));
    check_faces("two-domain disk", "Voronoi dual", &mesh, &disv, 0);
    assert_eq!(disv.nlay, 3);
    // A node's domains, from its triangles; only domain 2 lowers the cell.
    let mut domains = vec![Vec::new(); mesh.nodes.len()];
    for (t, &d) in mesh.triangles.iter().zip(&mesh.triangle_domain) {
        for &v in t {
            domains[v as usize].push(d);
        }
    }
    let mut lowered = 0;
    for (c, list) in domains.iter().enumerate() {
        let offset = if list.iter().all(|&d| d == 2) {
            lowered += 1;
            DOMAIN_2_OFFSET
        } else {
            0.0
        };
        assert_eq!(disv.top[c], -offset, "cell {c} ({list:?}): top");
        for (layer, bottom) in LAYER_BOTM.iter().enumerate() {
            assert_eq!(
                disv.botm[layer][c],
                bottom - offset,
                "cell {c} ({list:?}): layer {} bottom",
                layer + 1
            );
        }
    }
    assert!(
        lowered > 500 && lowered < disv.cells.len() - 500,
        "{lowered} of {} cells in domain 2",
        disv.cells.len()
    );
    let drawdown = layered_drawdown(&disv);
    for (layer, name) in [(0, "upper aquifer"), (2, "lower aquifer (pumped)")] {
        let (max, mean, count) =
            relative_errors(&disv.centres, &drawdown[layer], |r| layered_exact(layer, r));
        println!(
            "three layers, two domains 3 m apart, Voronoi dual, MODFLOW 6's rule, {name}: {} cells, max relative drawdown error {:.3} %, mean {:.3} %",
            disv.cells.len(),
            100.0 * max,
            100.0 * mean
        );
        assert!(count > 1000);
        assert!(max <= 0.005, "{name}: max relative error {max}");
    }
}
