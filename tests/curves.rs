//! Curved boundaries (III.C, eq. (2)-(6)): every boundary node of a curved
//! segment lies on the segment's interpolating B-spline, straight edges stay
//! straight, corners at special corner points stay sharp, both sides of a
//! curved interface share their nodes, and a curve that overshoots across
//! another boundary is refused with the curve named.

mod common;

use common::*;
use psmesh::bspline::BSpline;
use psmesh::geometry::CurvedSegment;
use psmesh::{Geometry, Mesh, MeshError, Options, ValidGeometry};

/// The interpolating curve of `segment`, built from the user's coordinates
/// with the default degree (what SciPy's make_interp_spline builds).
fn curve_of(valid: &ValidGeometry, segment: &CurvedSegment) -> BSpline {
    let points: Vec<glam::DVec2> = segment
        .points
        .iter()
        .map(|&i| {
            let p = valid.points[i as usize];
            glam::DVec2::new(p.x, p.y)
        })
        .collect();
    if segment.closed {
        BSpline::interpolate_closed(&points, 3).unwrap()
    } else {
        BSpline::interpolate_open(&points, 3).unwrap()
    }
}

/// Distance from `p` to `curve`: the nearest of dense samples, refined by
/// Newton steps on (C(u) - p) . C'(u) = 0 (across the seam of a closed
/// curve).
fn distance_to_curve(curve: &BSpline, p: glam::DVec2) -> f64 {
    let (lo, hi) = curve.domain();
    let samples = 64 * curve.parameters().len();
    let mut best = (f64::INFINITY, lo);
    for k in 0..=samples {
        let u = lo + (hi - lo) * k as f64 / samples as f64;
        let d = curve.point(u).distance(p);
        if d < best.0 {
            best = (d, u);
        }
    }
    let mut u = best.1;
    for _ in 0..50 {
        let [c, d1, d2] = curve.derivatives(u);
        let f = (c - p).dot(d1);
        let df = d1.dot(d1) + (c - p).dot(d2);
        if df == 0.0 {
            break;
        }
        let step = f / df;
        // A closed curve wraps at its seam (the first data point): a point
        // just before it is reached from a sample just after it.
        u = if curve.is_periodic() {
            lo + (u - step - lo).rem_euclid(hi - lo)
        } else {
            (u - step).clamp(lo, hi)
        };
        if step.abs() < 1e-16 * (hi - lo) {
            break;
        }
    }
    curve.point(u).distance(p).min(best.0)
}

/// Per curved segment, the mesh nodes on its boundary edges (from the
/// boundary edges whose ring edge is one of the segment's graph edges).
fn segment_nodes(mesh: &Mesh, valid: &ValidGeometry, segment: &CurvedSegment) -> Vec<u32> {
    let mut uses = Vec::new();
    for &(e, _) in &segment.edges {
        for u in &valid.edges[e as usize].uses {
            uses.push((u.domain, u.ring, u.edge));
        }
    }
    let mut nodes: Vec<u32> = mesh
        .boundary_edges
        .iter()
        .filter(|b| uses.contains(&(b.domain, b.ring, b.edge)))
        .flat_map(|b| b.nodes)
        .collect();
    nodes.sort_unstable();
    nodes.dedup();
    nodes
}

/// Every boundary node of every curved segment lies on its curve within
/// `tolerance` x the size of the geometry; returns the count checked.
fn assert_nodes_on_curves(mesh: &Mesh, geometry: &Geometry, tolerance: f64) -> usize {
    let valid = geometry.validate().unwrap();
    let size = (valid.max[0] - valid.min[0]).max(valid.max[1] - valid.min[1]);
    let mut checked = 0;
    for segment in &valid.segmentation.curved {
        let curve = curve_of(&valid, segment);
        let nodes = segment_nodes(mesh, &valid, segment);
        assert!(nodes.len() > segment.points.len(), "{:?}", segment.points);
        for n in nodes {
            let p = glam::DVec2::from(mesh.nodes[n as usize]);
            let d = distance_to_curve(&curve, p);
            assert!(
                d <= tolerance * size,
                "{}: node {n} at {p:?} is {d:e} from the curve through {:?}",
                geometry.name,
                segment.points
            );
            checked += 1;
        }
    }
    checked
}

fn mesh_area(mesh: &Mesh) -> f64 {
    mesh.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| mesh.nodes[v as usize]);
            0.5 * orient(a, b, c)
        })
        .sum()
}

#[test]
fn disk_nodes_lie_on_the_curve_and_the_area_is_pi() {
    let geometry = shared_case("disk.json");
    let mesh = mesh_default(&geometry);
    verify_mesh(&mesh, &geometry).unwrap();
    let checked = assert_nodes_on_curves(&mesh, &geometry, 1e-12);
    let mut worst_radius = 0.0f64;
    let (mut shortest, mut longest) = (f64::INFINITY, 0.0f64);
    for edge in &mesh.boundary_edges {
        let [a, b] = edge
            .nodes
            .map(|n| glam::DVec2::from(mesh.nodes[n as usize]));
        worst_radius = worst_radius.max((a.length() - 1.0).abs());
        let spacing = 0.5
            * (mesh.node_spacing[edge.nodes[0] as usize]
                + mesh.node_spacing[edge.nodes[1] as usize]);
        let ratio = a.distance(b) / spacing;
        shortest = shortest.min(ratio);
        longest = longest.max(ratio);
    }
    let area = mesh_area(&mesh);
    println!(
        "disk: {checked} boundary nodes on the curve; |r - 1| <= {worst_radius:e}; area {area} (pi - area = {:e}); boundary edges {shortest:.3}-{longest:.3} x spacing",
        std::f64::consts::PI - area
    );
    assert!(worst_radius <= 5e-4, "{worst_radius}");
    assert!((area - std::f64::consts::PI).abs() <= 1e-3, "{area}");
    assert!(shortest >= 0.7 && longest <= 1.3, "{shortest} {longest}");
    assert_eq!(mesh.report.curved_segments, 1);
}

#[test]
fn flange_follows_its_curves_and_keeps_straight_edges_straight() {
    let geometry = shared_case("flange.json");
    let mesh = mesh_default(&geometry);
    verify_mesh(&mesh, &geometry).unwrap();
    check_euler(&mesh, 7).unwrap();
    let valid = geometry.validate().unwrap();
    assert_eq!(count_holes(&geometry), 7);
    let checked = assert_nodes_on_curves(&mesh, &geometry, 1e-12);
    // Straight graph edges: every node of their chain on the chord, exactly
    // up to rounding of the change of frame.
    let size = (valid.max[0] - valid.min[0]).max(valid.max[1] - valid.min[1]);
    let mut straight = 0;
    for (e, edge) in valid.edges.iter().enumerate() {
        if valid.segmentation.segment_of_edge[e].is_some() {
            continue;
        }
        let (a, b) = (valid.points[edge.a as usize], valid.points[edge.b as usize]);
        let (pa, pb) = (glam::DVec2::new(a.x, a.y), glam::DVec2::new(b.x, b.y));
        let u = edge.uses[0];
        for be in mesh
            .boundary_edges
            .iter()
            .filter(|x| (x.domain, x.ring, x.edge) == (u.domain, u.ring, u.edge))
        {
            for n in be.nodes {
                let p = glam::DVec2::from(mesh.nodes[n as usize]);
                let off = (pb - pa).perp_dot(p - pa).abs() / pa.distance(pb);
                assert!(
                    off <= 1e-12 * size,
                    "node {n} {off:e} off the straight edge {}-{}",
                    edge.a,
                    edge.b
                );
                straight += 1;
            }
        }
    }
    assert!(straight > 0);
    // The mesh covers exactly the area inside its discretised boundary.
    let inside: f64 = discretised_domain_areas(&mesh, &geometry)
        .iter()
        .map(|a| a.1)
        .sum();
    let area = mesh_area(&mesh);
    println!("flange: {checked} curve nodes, {straight} straight-edge node uses; area {area}, inside the boundary {inside}");
    assert!(
        (area - inside).abs() <= 1e-12 * inside,
        "{area} vs {inside}"
    );
}

#[test]
fn a_curve_meeting_a_straight_edge_leaves_a_sharp_corner() {
    // A rectangle whose right side bulges out on a curve through (2.3, 1):
    // edges 1-2 and 2-3 curved, the others straight.
    let mut g = Geometry::new();
    for &(x, y) in &[(0.0, 0.0), (2.0, 0.0), (2.3, 1.0), (2.0, 2.0), (0.0, 2.0)] {
        g.add_point(x, y, 0.1);
    }
    g.add_domain(1).unwrap();
    g.add_ring(
        1,
        &[0, 1, 2, 3, 4],
        Some(&[false, true, true, false, false]),
    )
    .unwrap();
    let valid = g.validate().unwrap();
    assert_eq!(valid.segmentation.curved.len(), 1);
    assert_eq!(valid.segmentation.curved[0].points, vec![1, 2, 3]);
    let mesh = psmesh::generate(&g, &Options::default()).unwrap();
    verify_mesh(&mesh, &g).unwrap();
    assert_nodes_on_curves(&mesh, &g, 1e-12);
    // The corners are nodes at exactly the data points, and the edges on
    // either side leave them in different directions (no rounding off).
    for (corner, x, y) in [(1, 2.0, 0.0), (3, 2.0, 2.0)] {
        let n = mesh
            .nodes
            .iter()
            .position(|p| *p == [x, y])
            .unwrap_or_else(|| panic!("no node exactly at data point {corner}"));
        let directions: Vec<glam::DVec2> = mesh
            .boundary_edges
            .iter()
            .filter_map(|e| {
                let other = if e.nodes[0] as usize == n {
                    e.nodes[1]
                } else if e.nodes[1] as usize == n {
                    e.nodes[0]
                } else {
                    return None;
                };
                Some(
                    (glam::DVec2::from(mesh.nodes[other as usize]) - glam::DVec2::new(x, y))
                        .normalize(),
                )
            })
            .collect();
        assert_eq!(directions.len(), 2);
        let angle = directions[0].angle_to(directions[1]).abs().to_degrees();
        assert!(
            angle < 150.0,
            "corner {corner}: {angle} degrees between its two boundary edges"
        );
    }
}

#[test]
fn nine_domains_curved_top_meets_its_special_corner_points_sharply() {
    let geometry = shared_case("nine_domains.json");
    let valid = geometry.validate().unwrap();
    let segments: Vec<Vec<u32>> = valid
        .segmentation
        .curved
        .iter()
        .map(|s| s.points.clone())
        .collect();
    assert_eq!(segments.len(), 3, "{segments:?}");
    for s in &valid.segmentation.curved {
        assert!(!s.closed);
    }
    assert!(valid.segmentation.special_points.contains(&20));
    assert!(valid.segmentation.special_points.contains(&21));
    // The three segments end at the special corner points 20 and 21.
    let ends: Vec<(u32, u32)> = valid
        .segmentation
        .curved
        .iter()
        .map(|s| (s.points[0], *s.points.last().unwrap()))
        .collect();
    let mut expected = vec![(12, 20), (20, 21), (21, 19)];
    let mut got: Vec<(u32, u32)> = ends
        .iter()
        .map(|&(a, b)| if a < b { (a, b) } else { (b, a) })
        .collect();
    expected
        .iter_mut()
        .for_each(|e| *e = if e.0 < e.1 { *e } else { (e.1, e.0) });
    got.sort_unstable();
    expected.sort_unstable();
    assert_eq!(got, expected, "{segments:?}");
    let mesh = mesh_default(&geometry);
    verify_mesh(&mesh, &geometry).unwrap();
    assert_nodes_on_curves(&mesh, &geometry, 1e-12);
    for corner in [20usize, 21] {
        let p = valid.points[corner];
        assert!(
            mesh.nodes.contains(&[p.x, p.y]),
            "no node exactly at special corner point {corner}"
        );
    }
}

/// Every ring edge that two domains share is the same chain of mesh edges
/// seen from both sides (one reversed); returns the count of mesh edges on
/// shared ring edges.
fn assert_sides_agree(mesh: &Mesh, geometry: &Geometry) -> usize {
    let valid = geometry.validate().unwrap();
    let mut shared = 0;
    for edge in valid.edges.iter().filter(|e| e.uses.len() == 2) {
        let chain = |u: &psmesh::geometry::EdgeUse| -> Vec<[u32; 2]> {
            mesh.boundary_edges
                .iter()
                .filter(|b| (b.domain, b.ring, b.edge) == (u.domain, u.ring, u.edge))
                .map(|b| b.nodes)
                .collect()
        };
        let first = chain(&edge.uses[0]);
        let mut second: Vec<[u32; 2]> = chain(&edge.uses[1])
            .into_iter()
            .map(|[a, b]| [b, a])
            .collect();
        second.reverse();
        assert!(!first.is_empty());
        assert_eq!(
            first, second,
            "{}: edge {}-{}: the two sides differ",
            geometry.name, edge.a, edge.b
        );
        shared += first.len();
    }
    shared
}

#[test]
fn curved_interface_has_the_same_nodes_and_edges_on_both_sides() {
    let geometry = shared_case("curved_two_domains.json");
    let mesh = mesh_default(&geometry);
    verify_mesh(&mesh, &geometry).unwrap();
    assert_nodes_on_curves(&mesh, &geometry, 1e-12);
    let shared = assert_sides_agree(&mesh, &geometry);
    assert!(shared > 20, "{shared}");
}

/// Nested random stars whose curved interface carries a spacing jump of
/// 1e3, in cases where the quality guarantee's interface passes split an
/// interface segment: the split node is the B-spline's point, not the
/// chord's midpoint, and both domains have it. The bar is 34 degrees: at
/// the default 30 the frontal stage's triangles along these interfaces
/// need no split (none of the first 600 cases splits one), and since a
/// frontal point is placed for the mean spacing of its triangle's three
/// corners (`frontal::APEX_WEIGHT`), of the first 150 cases 38, 90 and 144
/// split one at 34 degrees with no triangle left below it (47, 131 and 135
/// split one and keep triangles below; cases 23, 99 and 147 run out of
/// their budget there, 147 since the smoothing of tables of 4,096 to
/// 16,384 nodes goes block by block). With the front edge's spacing alone they were 91, 135
/// and 144 (131 and 147 keeping triangles below, 23 out of budget).
#[test]
fn a_curved_interface_split_by_the_guarantee_keeps_its_nodes_on_the_curve() {
    let mut split = 0;
    for k in [90, 144] {
        let geometry = common::nested::nested_stars(k, true);
        let mesh = psmesh::generate(
            &geometry,
            &Options {
                min_angle: 34.0,
                ..Options::default()
            },
        )
        .unwrap_or_else(|e| panic!("case {k}: {e}"));
        verify_mesh_with(&mesh, &geometry, false).unwrap_or_else(|e| panic!("case {k}: {e}"));
        assert_nodes_on_curves(&mesh, &geometry, 1e-12);
        let shared = assert_sides_agree(&mesh, &geometry);
        let plain = psmesh::generate(
            &geometry,
            &Options {
                min_angle: 0.0,
                ..Options::default()
            },
        )
        .unwrap();
        let plain_shared = assert_sides_agree(&plain, &geometry);
        assert!(
            shared >= plain_shared,
            "case {k}: {shared} < {plain_shared}"
        );
        split += usize::from(shared > plain_shared);
    }
    // Each case split an interface segment when this test was written.
    assert!(
        split == 2,
        "{split} of 2 cases split their curved interface"
    );
}

#[test]
fn a_curve_that_overshoots_across_another_ring_is_refused_and_named() {
    // A square plate with a hole of four data points near its bottom edge,
    // all of its edges curved: the periodic cubic through the four corners
    // of the hole bulges out below y = 0, through the plate's edge.
    let mut g = Geometry::new();
    for &(x, y) in &[(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)] {
        g.add_point(x, y, 0.5);
    }
    for &(x, y) in &[(1.0, 0.3), (1.0, 3.0), (9.0, 3.0), (9.0, 0.3)] {
        g.add_point(x, y, 0.5);
    }
    g.add_domain(1).unwrap();
    g.add_ring(1, &[0, 1, 2, 3], None).unwrap();
    g.add_ring(1, &[4, 5, 6, 7], Some(&[true; 4])).unwrap();
    g.validate()
        .expect("the data points alone are a valid geometry");
    let error = psmesh::generate(&g, &Options::default()).unwrap_err();
    let text = error.to_string();
    println!("{text}");
    match error {
        MeshError::Geometry(psmesh::GeometryError::CurveCrosses { points, breaks }) => {
            let mut sorted = points.clone();
            sorted.sort_unstable();
            assert_eq!(sorted, vec![4, 5, 6, 7]);
            assert!(breaks.contains("domain 1, ring 0"), "{breaks}");
            // The bulge passes through the plate's bottom edge.
            assert!(breaks.starts_with("crosses "), "{breaks}");
        }
        other => panic!("expected CurveCrosses, got {other:?}"),
    }
}

#[test]
fn curvature_option_caps_the_spacing_on_curves() {
    // The unit disk with a coarse spacing of 0.5: a full turn would get
    // about 12 boundary edges; with min_points_per_turn = 64 it gets at
    // least 64, and the option leaves straight-edged cases alone.
    let mut disk = shared_case("disk.json");
    for p in &mut disk.points {
        p.spacing = 0.5;
    }
    let plain = psmesh::generate(&disk, &Options::default()).unwrap();
    let refined = psmesh::generate(
        &disk,
        &Options {
            min_points_per_turn: 64.0,
            ..Options::default()
        },
    )
    .unwrap();
    verify_mesh(&refined, &disk).unwrap();
    let (coarse, fine) = (plain.boundary_edges.len(), refined.boundary_edges.len());
    println!("disk at spacing 0.5: {coarse} boundary edges, {fine} with 64 points per turn");
    assert!(coarse < 64 && fine >= 64, "{coarse} {fine}");
    let square = shared_case("square.json");
    let a = mesh_default(&square);
    let b = psmesh::generate(
        &square,
        &Options {
            min_points_per_turn: 64.0,
            ..Options::default()
        },
    )
    .unwrap();
    assert_eq!(a.nodes, b.nodes);
    for bad in [-1.0, 0.5, 20_000.0, f64::NAN] {
        let options = Options {
            min_points_per_turn: bad,
            ..Options::default()
        };
        assert!(matches!(
            psmesh::generate(&disk, &options),
            Err(MeshError::InvalidOption {
                name: "min_points_per_turn",
                ..
            })
        ));
    }
}

#[test]
fn spline_degree_option_changes_the_curve_and_degree_one_is_the_polygon() {
    let disk = shared_case("disk.json");
    let linear = psmesh::generate(
        &disk,
        &Options {
            spline_degree: 1,
            ..Options::default()
        },
    )
    .unwrap();
    verify_mesh(&linear, &disk).unwrap();
    // Degree 1 interpolates the 16-gon: its boundary nodes lie on the chords.
    let polygon_area = 0.5 * 16.0 * (std::f64::consts::TAU / 16.0).sin();
    let area = mesh_area(&linear);
    assert!(
        (area - polygon_area).abs() <= 1e-12 * polygon_area,
        "{area} vs {polygon_area}"
    );
    let quintic = psmesh::generate(
        &disk,
        &Options {
            spline_degree: 5,
            ..Options::default()
        },
    )
    .unwrap();
    verify_mesh(&quintic, &disk).unwrap();
    assert!((mesh_area(&quintic) - std::f64::consts::PI).abs() <= 1e-3);
    for bad in [0, 8] {
        let options = Options {
            spline_degree: bad,
            ..Options::default()
        };
        assert!(psmesh::generate(&disk, &options).is_err());
    }
}
