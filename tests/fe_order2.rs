//! Element order 2 on the shared curved cases: one mid-edge node per edge,
//! shared by its triangles; on a curved boundary or interface edge on the
//! B-spline the geometry format defines (within 1e-12), elsewhere at the
//! chord midpoint exactly; no element with a non-positive Jacobian; the
//! disk's quadratic area within 1e-7 of the area its spline encloses.

mod common;
mod export_support;

use std::collections::{BTreeMap, HashMap};

use glam::DVec2;
use psmesh::bspline::BSpline;
use psmesh::fe::order2::{quadratic_area, scaled_jacobian, triangle6_nodes};
use psmesh::{Geometry, Mesh, Options, PatternMeasures, Renumber};

const CURVED_CASES: [&str; 4] = [
    "disk.json",
    "flange.json",
    "curved_two_domains.json",
    "nine_domains.json",
];

fn order2(geometry: &Geometry, renumber: Renumber) -> Mesh {
    psmesh::generate(
        geometry,
        &Options {
            element_order: 2,
            renumber,
            ..Options::default()
        },
    )
    .unwrap_or_else(|e| panic!("{}: {e}", geometry.name))
}

/// The curves of the geometry in the user's frame (the same B-splines as
/// SciPy's make_interp_spline with chord-length parameters, see
/// tests/data/bspline).
fn splines(geometry: &Geometry) -> Vec<BSpline> {
    let valid = geometry.validate().expect("valid shared case");
    valid
        .segmentation
        .curved
        .iter()
        .map(|segment| {
            let points: Vec<DVec2> = segment
                .points
                .iter()
                .map(|&i| {
                    let p = &valid.points[i as usize];
                    DVec2::new(p.x, p.y)
                })
                .collect();
            if segment.closed {
                BSpline::interpolate_closed(&points, 3).unwrap()
            } else {
                BSpline::interpolate_open(&points, 3).unwrap()
            }
        })
        .collect()
}

/// Distance from `p` to `curve`: the best of a sampling, then Newton on
/// (C(u) - p) . C'(u) = 0.
fn distance_to(curve: &BSpline, p: DVec2) -> f64 {
    let (a, b) = curve.domain();
    let samples = 64 * curve.parameters().len();
    let mut u = (0..=samples)
        .map(|k| a + (b - a) * k as f64 / samples as f64)
        .min_by(|&x, &y| {
            curve
                .point(x)
                .distance(p)
                .total_cmp(&curve.point(y).distance(p))
        })
        .unwrap();
    for _ in 0..50 {
        let [c, d1, d2] = curve.derivatives(u);
        let f = (c - p).dot(d1);
        let df = d1.dot(d1) + (c - p).dot(d2);
        if df <= 0.0 {
            break;
        }
        let next = u - f / df;
        let next = if curve.is_periodic() {
            next
        } else {
            next.clamp(a, b)
        };
        if next == u {
            break;
        }
        u = next;
    }
    curve.point(u).distance(p)
}

/// The area the closed `curve` encloses: 1/2 of the integral of
/// x y' - y x', by 8-point Gauss-Legendre on 16 pieces of every span
/// between data points.
fn enclosed_area(curve: &BSpline) -> f64 {
    const X: [f64; 4] = [
        0.183_434_642_495_649_8,
        0.525_532_409_916_329,
        0.796_666_477_413_626_7,
        0.960_289_856_497_536_3,
    ];
    const W: [f64; 4] = [
        0.362_683_783_378_362,
        0.313_706_645_877_887_3,
        0.222_381_034_453_374_5,
        0.101_228_536_290_376_3,
    ];
    let t = curve.parameters();
    let mut ends: Vec<f64> = t.to_vec();
    let (_, b) = curve.domain();
    if *ends.last().unwrap() < b {
        ends.push(b);
    }
    let mut twice = 0.0;
    for w in ends.windows(2) {
        for piece in 0..16 {
            let lo = w[0] + (w[1] - w[0]) * f64::from(piece) / 16.0;
            let hi = w[0] + (w[1] - w[0]) * f64::from(piece + 1) / 16.0;
            let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
            for k in 0..4 {
                for s in [-1.0, 1.0] {
                    let u = mid + s * half * X[k];
                    let [c, d, _] = curve.derivatives(u);
                    twice += W[k] * half * c.perp_dot(d);
                }
            }
        }
    }
    0.5 * twice
}

/// Curved flag of each mesh boundary edge, by its sorted end nodes.
fn curved_boundary_edges(mesh: &Mesh, geometry: &Geometry) -> HashMap<(u32, u32), bool> {
    let mut out = HashMap::new();
    for e in &mesh.boundary_edges {
        let curved = if e.domain == 0 {
            false
        } else {
            let domain = geometry.domains.iter().find(|d| d.id == e.domain).unwrap();
            let ring = &domain.rings[e.ring as usize];
            ring.curved.get(e.edge as usize).copied().unwrap_or(false)
        };
        let [a, b] = e.nodes;
        *out.entry((a.min(b), a.max(b))).or_insert(false) |= curved;
    }
    out
}

#[test]
fn mid_edge_nodes_lie_on_the_curves_and_every_element_is_valid() {
    for case in CURVED_CASES {
        let geometry = common::shared_case(case);
        let mesh = order2(&geometry, Renumber::Hilbert);
        let curves = splines(&geometry);
        let curved = curved_boundary_edges(&mesh, &geometry);
        assert_eq!(mesh.triangles6.len(), mesh.triangles.len(), "{case}");
        let mut mid_of_edge: BTreeMap<(u32, u32), u32> = BTreeMap::new();
        let (mut worst_distance, mut on_curves, mut min_jacobian) = (0.0f64, 0, f64::INFINITY);
        for (t, element) in mesh.triangles6.iter().enumerate() {
            assert_eq!(element[..3], mesh.triangles[t], "{case}: corners first");
            for k in 0..3 {
                let (a, b) = (element[k], element[(k + 1) % 3]);
                let mid = element[3 + k];
                let key = (a.min(b), a.max(b));
                let previous = *mid_of_edge.entry(key).or_insert(mid);
                assert_eq!(previous, mid, "{case}: edge {key:?} has one mid-edge node");
                let p = mesh.nodes[mid as usize];
                if curved.get(&key).copied().unwrap_or(false) {
                    let p = DVec2::from(p);
                    let d = curves
                        .iter()
                        .map(|c| distance_to(c, p))
                        .fold(f64::INFINITY, f64::min);
                    worst_distance = worst_distance.max(d);
                    on_curves += 1;
                } else {
                    let (pa, pb) = (mesh.nodes[a as usize], mesh.nodes[b as usize]);
                    let chord = [0.5 * (pa[0] + pb[0]), 0.5 * (pa[1] + pb[1])];
                    assert_eq!(
                        p, chord,
                        "{case}: straight edge {key:?} at its chord midpoint"
                    );
                }
            }
            min_jacobian = min_jacobian.min(scaled_jacobian(&triangle6_nodes(&mesh, t)));
        }
        let corners = mesh.triangles.iter().flatten().max().unwrap() + 1;
        assert_eq!(
            mesh.nodes.len(),
            corners as usize + mid_of_edge.len(),
            "{case}: one mid-edge node per edge, after the corners"
        );
        assert_eq!(mesh.report.mid_edge_nodes, mid_of_edge.len());
        assert!(on_curves > 0, "{case}: curved edges found");
        assert!(
            worst_distance <= 1e-12,
            "{case}: a mid-edge node {worst_distance} off its curve"
        );
        assert!(
            min_jacobian > 0.0,
            "{case}: min scaled Jacobian {min_jacobian}"
        );
        println!(
            "{case}: {} nodes ({} mid-edge, {on_curves} on curves, farthest {worst_distance:.1e}), min scaled Jacobian {min_jacobian:.4}, {} pulled",
            mesh.nodes.len(),
            mid_of_edge.len(),
            mesh.report.mid_edge_nodes_pulled
        );
    }
}

#[test]
fn the_quadratic_disk_has_the_area_of_its_spline() {
    let geometry = common::shared_case("disk.json");
    let curve = &splines(&geometry)[0];
    let exact = enclosed_area(curve);
    // SciPy's spline (make_interp_spline, periodic, chord lengths) gives
    // 3.14137739716512 by the same quadrature: 6.85e-5 relative below pi.
    assert!(
        (exact - 3.141_377_397_165_12).abs() < 1e-12,
        "spline area {exact}"
    );
    let linear = common::mesh_default(&geometry);
    let linear_area: f64 = linear
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| DVec2::from(linear.nodes[v as usize]));
            0.5 * (b - a).perp_dot(c - a)
        })
        .sum();
    let mesh = order2(&geometry, Renumber::Hilbert);
    let area: f64 = (0..mesh.triangles6.len())
        .map(|t| quadratic_area(&triangle6_nodes(&mesh, t)))
        .sum();
    let (e1, e2) = (
        (linear_area - exact).abs() / exact,
        (area - exact).abs() / exact,
    );
    println!("disk: spline area {exact:.10}, P1 error {e1:.2e}, P2 error {e2:.2e}");
    assert!(e2 <= 1e-7, "P2 area {area} vs {exact}: {e2:.2e}");
    assert!(e1 > 1e-5, "the linear mesh misses the curve ({e1:.2e})");
}

#[test]
fn rcm_interleaves_corner_and_mid_edge_nodes_and_keeps_the_elements() {
    let geometry = common::shared_case("curved_two_domains.json");
    let hilbert = order2(&geometry, Renumber::Hilbert);
    let rcm = order2(&geometry, Renumber::Rcm);
    let key = |m: &Mesh| {
        let mut elements: Vec<Vec<[u64; 2]>> = m
            .triangles6
            .iter()
            .map(|e| {
                e.iter()
                    .map(|&v| m.nodes[v as usize].map(f64::to_bits))
                    .collect()
            })
            .collect();
        elements.sort();
        elements
    };
    assert_eq!(key(&hilbert), key(&rcm));
    let measures = PatternMeasures::of_mesh(&rcm);
    assert_eq!(measures.bandwidth as usize, rcm.report.bandwidth);
    assert_eq!(rcm.report.bandwidth_before, hilbert.report.bandwidth);
    assert!(
        rcm.report.bandwidth * 5 < hilbert.report.bandwidth,
        "{:?}",
        rcm.report
    );
    let pattern = rcm.node_adjacency();
    // Quadratic pattern: a triangle's six nodes are all adjacent.
    for e in &rcm.triangles6 {
        for &a in e {
            for &b in e {
                assert!(pattern.row(a as usize).binary_search(&b).is_ok());
            }
        }
    }
}

#[test]
fn a_domain_meshed_alone_gets_the_whole_models_mid_edge_nodes() {
    let geometry = common::shared_case("curved_two_domains.json");
    let whole = order2(&geometry, Renumber::Hilbert);
    let ids: Vec<i32> = geometry.domains.iter().map(|d| d.id).collect();
    for &id in &ids {
        let part = psmesh::generate(
            &geometry,
            &Options {
                element_order: 2,
                domains: vec![id],
                ..Options::default()
            },
        )
        .unwrap();
        // Every element of the part is an element of the whole, all six
        // nodes bit for bit (the curved interface's mid-edge nodes included).
        let elements = |m: &Mesh, domain: i32| {
            let mut out: Vec<Vec<[u64; 2]>> = m
                .triangles6
                .iter()
                .zip(&m.triangle_domain)
                .filter(|(_, &d)| d == domain)
                .map(|(e, _)| {
                    e.iter()
                        .map(|&v| m.nodes[v as usize].map(f64::to_bits))
                        .collect()
                })
                .collect();
            out.sort();
            out
        };
        let mine = elements(&part, id);
        assert!(!mine.is_empty());
        assert_eq!(mine, elements(&whole, id), "domain {id}");
    }
}

#[test]
fn every_writer_writes_or_refuses_the_quadratic_mesh() {
    use psmesh::export::{read_file, write_file, Format, WriteOptions};
    let geometry = common::shared_case("curved_two_domains.json");
    let mesh = order2(&geometry, Renumber::Hilbert);
    let dir = tempfile::tempdir().unwrap();
    let (nodes, triangles) = (
        mesh.nodes.len().to_string(),
        mesh.triangles.len().to_string(),
    );
    for (name, format) in [
        ("v41.msh", Format::Msh41),
        ("v22.msh", Format::Msh22),
        ("mesh.vtu", Format::Vtu),
    ] {
        let path = dir.path().join(name);
        write_file(&mesh, &path, format, &WriteOptions::default()).unwrap();
        export_support::python(
            "check_order2.py",
            &[path.to_str().unwrap(), &nodes, &triangles],
        );
        // psmesh's own readers take linear triangles only, and say so.
        let error = read_file(&path).unwrap_err().to_string();
        assert!(error.contains("type"), "{name}: {error}");
    }
    // Triangle: 6 nodes per element, the mid-edge nodes opposite the corners.
    let path = dir.path().join("mesh.node");
    write_file(&mesh, &path, Format::Triangle, &WriteOptions::default()).unwrap();
    let ele = std::fs::read_to_string(dir.path().join("mesh.ele")).unwrap();
    let mut records = ele.lines().filter(|l| !l.starts_with('#'));
    assert_eq!(records.next().unwrap(), format!("{triangles} 6 1"));
    let first: Vec<u32> = records
        .next()
        .unwrap()
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect();
    let six = mesh.triangles6[0].map(|v| v + 1);
    assert_eq!(
        first[1..7],
        [six[0], six[1], six[2], six[4], six[5], six[3]]
    );
    // SVG: the curved edges as quadratic Beziers.
    let path = dir.path().join("mesh.svg");
    write_file(&mesh, &path, Format::Svg, &WriteOptions::default()).unwrap();
    let svg = std::fs::read_to_string(&path).unwrap();
    let boundary = svg.split("id=\"boundary\"").nth(1).unwrap();
    assert!(
        boundary.contains('q'),
        "curved boundary edges drawn as Beziers"
    );
    // MODFLOW DISV cannot hold it, and says why.
    let error = write_file(
        &mesh,
        &dir.path().join("mesh.disv"),
        Format::Disv,
        &WriteOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        error.contains("element order 2") && error.contains("DISV"),
        "{error}"
    );
    assert!(!dir.path().join("mesh.disv").exists());
}
