//! Unit tests of the geometry module: builder helpers, JSON reader, every
//! validation rule (one small hand-made geometry per rule), orientation
//! normalisation, the edge graph, and the shared geometry cases.

use super::*;
use std::collections::HashSet;

const CASES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/geometries/");
const ALL_CASES: [&str; 8] = [
    "square",
    "concave_slots",
    "nested_three",
    "curved_two_domains",
    "nine_domains",
    "flange",
    "aquifer_utm",
    "disk",
];

fn case(name: &str) -> Geometry {
    let path = format!("{CASES}{name}.json");
    Geometry::from_json_file(Path::new(&path)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Points with spacing 0.1 and domains given as (id, rings).
fn build(points: &[(f64, f64)], domains: &[(i32, &[&[u32]])]) -> Geometry {
    let mut g = Geometry::new();
    for &(x, y) in points {
        g.add_point(x, y, 0.1);
    }
    for &(id, rings) in domains {
        g.add_domain(id).unwrap();
        for ring in rings {
            g.add_ring(id, ring, None).unwrap();
        }
    }
    g
}

const SQUARE: [(f64, f64); 4] = [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)];

fn err(g: &Geometry) -> GeometryError {
    g.validate().expect_err("geometry should be invalid")
}

/// Twice the signed area (shoelace), for checking orientation in tests.
fn signed_area(g: &Geometry, ring: &[u32]) -> f64 {
    let n = ring.len();
    (0..n)
        .map(|k| {
            let (p, q) = (
                g.points[ring[k] as usize],
                g.points[ring[(k + 1) % n] as usize],
            );
            p.x * q.y - q.x * p.y
        })
        .sum()
}

// ---------------------------------------------------------------- builder

#[test]
fn add_points_appends_interleaved_and_checks_lengths() {
    let mut g = Geometry::new();
    g.add_point(9.0, 9.0, 1.0);
    let first = g.add_points(&[0.0, 1.0, 2.0, 3.0], &[0.5, 0.25]).unwrap();
    assert_eq!(first, 1);
    assert_eq!(
        g.points[2],
        InputPoint {
            x: 2.0,
            y: 3.0,
            spacing: 0.25
        }
    );
    let e = g.add_points(&[0.0, 1.0, 2.0], &[0.5, 0.25]).unwrap_err();
    assert_eq!(
        e,
        GeometryError::PointArrayMismatch {
            xy_len: 3,
            spacing_len: 2
        }
    );
    assert_eq!(g.points.len(), 3, "a failed call adds nothing");
}

#[test]
fn add_domain_rejects_non_positive_and_duplicate_ids() {
    let mut g = Geometry::new();
    assert_eq!(
        g.add_domain(0),
        Err(GeometryError::InvalidDomainId { id: 0 })
    );
    assert_eq!(
        g.add_domain(-3),
        Err(GeometryError::InvalidDomainId { id: -3 })
    );
    g.add_domain(7).unwrap();
    let e = g.add_domain(7).unwrap_err();
    assert_eq!(e, GeometryError::DuplicateDomainId { id: 7 });
    assert_eq!(e.kind(), GeometryErrorKind::InvalidGeometry);
    assert_eq!(g.domains.len(), 1);
}

#[test]
fn add_ring_checks_domain_indices_and_curved_flags() {
    let mut g = build(&SQUARE, &[(1, &[&[0, 1, 2, 3]])]);
    let e = g.add_ring(2, &[0, 1, 2], None).unwrap_err();
    assert_eq!(e, GeometryError::UnknownDomain { id: 2 });
    assert_eq!(e.kind(), GeometryErrorKind::InvalidIndex);
    let e = g.add_ring(1, &[0, 1, 9, 2], None).unwrap_err();
    assert_eq!(
        e,
        GeometryError::RingPointOutOfRange {
            domain: 1,
            ring: 1,
            position: 2,
            index: 9,
            point_count: 4
        }
    );
    assert_eq!(e.kind(), GeometryErrorKind::InvalidIndex);
    assert!(e
        .to_string()
        .contains("domain 1, ring 1: position 2 refers to point 9"));
    let e = g.add_ring(1, &[0, 1, 2], Some(&[true, false])).unwrap_err();
    assert_eq!(
        e,
        GeometryError::CurvedFlagCount {
            domain: 1,
            ring: 1,
            flags: 2,
            edges: 3
        }
    );
    assert_eq!(g.add_ring(1, &[0, 1, 2], Some(&[true, false, true])), Ok(1));
    assert_eq!(g.domains[0].rings[1].curved, vec![true, false, true]);
}

#[test]
fn add_embedded_features_check_indices() {
    let mut g = build(&SQUARE, &[(1, &[&[0, 1, 2, 3]])]);
    let e = g.add_embedded_point(4).unwrap_err();
    assert_eq!(
        e,
        GeometryError::EmbeddedPointOutOfRange {
            position: 0,
            index: 4,
            point_count: 4
        }
    );
    assert_eq!(e.kind(), GeometryErrorKind::InvalidIndex);
    let well = g.add_point(1.0, 1.0, 0.1);
    g.add_embedded_point(well).unwrap();
    let e = g.add_embedded_line(&[well, 8]).unwrap_err();
    assert_eq!(
        e,
        GeometryError::EmbeddedLinePointOutOfRange {
            line: 0,
            position: 1,
            index: 8,
            point_count: 5
        }
    );
    assert_eq!(
        g.add_embedded_line(&[well]),
        Err(GeometryError::EmbeddedLineTooShort { line: 0, points: 1 })
    );
    let other = g.add_point(2.0, 1.0, 0.1);
    assert_eq!(g.add_embedded_line(&[well, other]), Ok(0));
    let valid = g.validate().unwrap();
    assert_eq!(valid.embedded_points, vec![well]);
    assert_eq!(valid.edges.len(), 5);
    assert_eq!(
        valid.edges[4].kind,
        EdgeKind::Embedded {
            line: 0,
            segment: 0
        }
    );
    assert!(valid.edges[4].uses.is_empty());
    assert_eq!(valid.edges[4].left_domain, None);
}

// ---------------------------------------------------------------- structure rules

#[test]
fn no_domain_is_rejected() {
    let g = build(&SQUARE, &[]);
    assert_eq!(err(&g), GeometryError::NoDomains);
}

#[test]
fn domain_without_ring_is_rejected() {
    let g = build(&SQUARE, &[(1, &[&[0, 1, 2, 3]]), (2, &[])]);
    assert_eq!(err(&g), GeometryError::DomainWithoutRings { domain: 2 });
}

#[test]
fn validate_rechecks_ids_and_indices_of_hand_built_structs() {
    let mut g = build(&SQUARE, &[(1, &[&[0, 1, 2, 3]])]);
    g.domains[0].rings[0].points[3] = 11;
    assert_eq!(
        err(&g),
        GeometryError::RingPointOutOfRange {
            domain: 1,
            ring: 0,
            position: 3,
            index: 11,
            point_count: 4
        }
    );
    let mut g = build(&SQUARE, &[(1, &[&[0, 1, 2, 3]])]);
    g.domains[0].id = -1;
    assert_eq!(err(&g), GeometryError::InvalidDomainId { id: -1 });
    let mut g = build(&SQUARE, &[(1, &[&[0, 1, 2, 3]])]);
    g.domains[0].rings[0].curved = vec![true];
    assert_eq!(
        err(&g),
        GeometryError::CurvedFlagCount {
            domain: 1,
            ring: 0,
            flags: 1,
            edges: 4
        }
    );
    let mut g = build(&SQUARE, &[(1, &[&[0, 1, 2, 3]])]);
    g.embedded.points.push(4);
    assert_eq!(
        err(&g),
        GeometryError::EmbeddedPointOutOfRange {
            position: 0,
            index: 4,
            point_count: 4
        }
    );
}

#[test]
fn ring_with_two_points_is_rejected() {
    let g = build(&SQUARE, &[(1, &[&[0, 1, 2, 3], &[1, 2]])]);
    assert_eq!(
        err(&g),
        GeometryError::RingTooShort {
            domain: 1,
            ring: 1,
            points: 2
        }
    );
}

#[test]
fn repeated_point_in_ring_is_rejected() {
    let g = build(&SQUARE, &[(1, &[&[0, 1, 2, 1, 3]])]);
    assert_eq!(
        err(&g),
        GeometryError::RepeatedRingPoint {
            domain: 1,
            ring: 0,
            index: 1,
            first: 1,
            second: 3
        }
    );
}

#[test]
fn repeated_point_in_line_is_rejected() {
    let mut g = build(&SQUARE, &[(1, &[&[0, 1, 2, 3]])]);
    let a = g.add_point(1.0, 1.0, 0.1);
    let b = g.add_point(2.0, 1.0, 0.1);
    g.add_embedded_line(&[a, b, a]).unwrap();
    assert_eq!(
        err(&g),
        GeometryError::RepeatedLinePoint {
            line: 0,
            index: a,
            first: 0,
            second: 2
        }
    );
}

// ---------------------------------------------------------------- point rules

#[test]
fn negative_spacing_is_rejected_naming_the_point() {
    let mut g = build(&SQUARE, &[(1, &[&[0, 1, 2, 3]])]);
    g.points[2].spacing = -0.5;
    let e = err(&g);
    assert_eq!(
        e,
        GeometryError::InvalidSpacing {
            point: 2,
            spacing: -0.5
        }
    );
    assert!(e.to_string().starts_with("point 2: spacing -0.5"));
}

#[test]
fn zero_infinite_and_nan_spacing_are_rejected_even_on_unused_points() {
    for bad in [0.0, f64::INFINITY, f64::NAN] {
        let mut g = build(&SQUARE, &[(1, &[&[0, 1, 2, 3]])]);
        g.add_point(2.0, 2.0, bad); // used by nothing
        match err(&g) {
            GeometryError::InvalidSpacing { point: 4, .. } => {}
            other => panic!("spacing {bad}: {other:?}"),
        }
    }
}

#[test]
fn non_finite_coordinate_is_rejected() {
    let mut g = build(&SQUARE, &[(1, &[&[0, 1, 2, 3]])]);
    g.points[1].y = f64::NAN;
    match err(&g) {
        GeometryError::NonFiniteCoordinate { point: 1, .. } => {}
        other => panic!("{other:?}"),
    }
}

#[test]
fn coincident_used_points_are_rejected() {
    let mut points = SQUARE.to_vec();
    points.push((4.0, 4.0)); // same place as point 2
    let g = build(&points, &[(1, &[&[0, 1, 4, 3]]), (2, &[&[1, 2, 3]])]);
    assert_eq!(
        err(&g),
        GeometryError::CoincidentPoints {
            first: 2,
            second: 4,
            x: 4.0,
            y: 4.0
        }
    );
    // Unused duplicates are harmless.
    let g = build(&points, &[(1, &[&[0, 1, 2, 3]])]);
    assert!(g.validate().is_ok());
}

// ---------------------------------------------------------------- ring shape rules

#[test]
fn collinear_ring_has_zero_area() {
    let g = build(&[(0.0, 0.0), (1.0, 1.0), (3.0, 3.0)], &[(1, &[&[0, 1, 2]])]);
    assert_eq!(err(&g), GeometryError::ZeroAreaRing { domain: 1, ring: 0 });
}

#[test]
fn bow_tie_ring_is_rejected_naming_the_crossing_edges() {
    let g = build(
        &[(0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0)],
        &[(3, &[&[0, 1, 2, 3]])],
    );
    let e = err(&g);
    assert_eq!(
        e,
        GeometryError::RingSelfIntersection {
            meeting: Meeting::Crosses,
            domain: 3,
            ring: 0,
            first_edge: 0,
            second_edge: 2
        }
    );
    assert_eq!(
        e.to_string(),
        "domain 3, ring 0: edge 0 crosses edge 2 (a ring must not cross, touch or overlap itself)"
    );
    assert_eq!(e.kind(), GeometryErrorKind::InvalidGeometry);
}

#[test]
fn adjacent_edges_folding_back_are_rejected() {
    // Edge 1 runs from (2,0) back to (1,0), over edge 0.
    let g = build(
        &[(0.0, 0.0), (2.0, 0.0), (1.0, 0.0), (1.0, 1.0)],
        &[(1, &[&[0, 1, 2, 3]])],
    );
    assert_eq!(
        err(&g),
        GeometryError::RingSelfIntersection {
            meeting: Meeting::Overlaps,
            domain: 1,
            ring: 0,
            first_edge: 0,
            second_edge: 1
        }
    );
}

#[test]
fn ring_vertex_touching_its_own_edge_is_rejected() {
    // Point 4 = (2,0) lies on edge 0 (0,0)-(4,0) without being one of its ends.
    let g = build(
        &[
            (0.0, 0.0),
            (4.0, 0.0),
            (4.0, 4.0),
            (2.0, 1.0),
            (2.0, 0.0),
            (0.0, 4.0),
        ],
        &[(1, &[&[0, 1, 2, 3, 4, 3, 5]])],
    );
    // (The repeated point 3 is reported first: structure before geometry.)
    assert!(matches!(err(&g), GeometryError::RepeatedRingPoint { .. }));
    let g = build(
        &[(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (2.0, 0.0), (0.0, 4.0)],
        &[(1, &[&[0, 1, 2, 3, 4]])],
    );
    // Edges 2 and 3 both end at point 3 on edge 0; the sweep meets edge 3 first.
    assert_eq!(
        err(&g),
        GeometryError::RingSelfIntersection {
            meeting: Meeting::Touches,
            domain: 1,
            ring: 0,
            first_edge: 0,
            second_edge: 3
        }
    );
}

#[test]
fn crossing_rings_of_two_domains_are_rejected() {
    let g = build(
        &[
            (0.0, 0.0),
            (2.0, 0.0),
            (2.0, 2.0),
            (0.0, 2.0),
            (1.0, 1.0),
            (3.0, 1.0),
            (3.0, 3.0),
            (1.0, 3.0),
        ],
        &[(1, &[&[0, 1, 2, 3]]), (2, &[&[4, 5, 6, 7]])],
    );
    assert_eq!(
        err(&g),
        GeometryError::RingsIntersect {
            meeting: Meeting::Crosses,
            domain_a: 1,
            ring_a: 0,
            edge_a: 2,
            domain_b: 2,
            ring_b: 0,
            edge_b: 3
        }
    );
}

#[test]
fn rings_crossing_at_shared_points_are_rejected() {
    // Ring of domain 2 enters the square at its corner 0 and leaves at corner 2,
    // meeting the square only at those shared points.
    let g = build(
        &[
            (0.0, 0.0),
            (2.0, 0.0),
            (2.0, 2.0),
            (0.0, 2.0),
            (-1.0, 1.0),
            (1.0, 1.0),
            (3.0, 1.0),
            (3.0, -1.0),
            (-1.0, -1.0),
        ],
        &[(1, &[&[0, 1, 2, 3]]), (2, &[&[4, 0, 5, 2, 6, 7, 8]])],
    );
    assert_eq!(
        err(&g),
        GeometryError::RingsCrossAtPoint {
            domain_a: 1,
            ring_a: 0,
            domain_b: 2,
            ring_b: 0,
            point: 0
        }
    );
}

// ---------------------------------------------------------------- containment rules

#[test]
fn hole_outside_the_outer_ring_is_rejected() {
    let mut points = SQUARE.to_vec();
    points.extend([(5.0, 5.0), (5.0, 6.0), (6.0, 6.0), (6.0, 5.0)]);
    let g = build(&points, &[(1, &[&[0, 1, 2, 3], &[4, 5, 6, 7]])]);
    assert_eq!(
        err(&g),
        GeometryError::InnerRingOutside { domain: 1, ring: 1 }
    );
}

#[test]
fn hole_inside_another_hole_is_rejected() {
    let g = build(
        &[
            (0.0, 0.0),
            (10.0, 0.0),
            (10.0, 10.0),
            (0.0, 10.0),
            (1.0, 1.0),
            (1.0, 9.0),
            (9.0, 9.0),
            (9.0, 1.0),
            (3.0, 3.0),
            (3.0, 5.0),
            (5.0, 5.0),
            (5.0, 3.0),
        ],
        &[(4, &[&[0, 1, 2, 3], &[4, 5, 6, 7], &[8, 9, 10, 11]])],
    );
    assert_eq!(
        err(&g),
        GeometryError::NestedInnerRings {
            domain: 4,
            outer: 1,
            inner: 2
        }
    );
}

#[test]
fn identical_outer_rings_are_rejected() {
    let g = build(&SQUARE, &[(1, &[&[0, 1, 2, 3]]), (2, &[&[2, 3, 0, 1]])]);
    assert_eq!(
        err(&g),
        GeometryError::IdenticalOuterRings {
            first: 1,
            second: 2
        }
    );
    // Also when given the other way round.
    let g = build(&SQUARE, &[(1, &[&[0, 1, 2, 3]]), (2, &[&[3, 2, 1, 0]])]);
    assert_eq!(
        err(&g),
        GeometryError::IdenticalOuterRings {
            first: 1,
            second: 2
        }
    );
}

#[test]
fn domain_inside_another_domain_is_rejected_unless_it_fills_a_hole() {
    let mut points = vec![(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)];
    points.extend([(2.0, 2.0), (4.0, 2.0), (4.0, 4.0), (2.0, 4.0)]);
    let g = build(&points, &[(1, &[&[0, 1, 2, 3]]), (2, &[&[4, 5, 6, 7]])]);
    assert_eq!(
        err(&g),
        GeometryError::DomainInsideDomain { inner: 2, outer: 1 }
    );
    // The same with the small square as a hole of domain 1: a nested domain.
    let g = build(
        &points,
        &[(1, &[&[0, 1, 2, 3], &[7, 6, 5, 4]]), (2, &[&[4, 5, 6, 7]])],
    );
    let valid = g.validate().unwrap();
    assert_eq!(valid.edges.len(), 8);
    // A domain that contains the other's hole overlaps it.
    let mut points2 = points.clone();
    points2.extend([(1.0, 1.0), (6.0, 1.0), (6.0, 6.0), (1.0, 6.0)]);
    let g = build(
        &points2,
        &[
            (1, &[&[0, 1, 2, 3], &[7, 6, 5, 4]]),
            (2, &[&[8, 9, 10, 11]]),
        ],
    );
    assert_eq!(
        err(&g),
        GeometryError::DomainInsideDomain { inner: 2, outer: 1 }
    );
}

#[test]
fn domain_touching_another_from_inside_at_corners_is_rejected() {
    // Domain 2 encloses the square of domain 1, touching it at corners 0 and 2.
    let g = build(
        &[
            (0.0, 0.0),
            (2.0, 0.0),
            (2.0, 2.0),
            (0.0, 2.0),
            (3.0, -1.0),
            (-1.0, 3.0),
        ],
        &[(1, &[&[0, 1, 2, 3]]), (2, &[&[0, 4, 2, 5]])],
    );
    assert_eq!(
        err(&g),
        GeometryError::DomainInsideDomain { inner: 1, outer: 2 }
    );
}

// ---------------------------------------------------------------- shared-edge rules

#[test]
fn edge_run_in_the_same_direction_by_two_domains_is_rejected() {
    let mut points = SQUARE.to_vec();
    points.push((2.0, 1.0));
    let g = build(&points, &[(1, &[&[0, 1, 2, 3]]), (2, &[&[0, 1, 4]])]);
    assert_eq!(
        err(&g),
        GeometryError::EdgeSameDirection {
            a: 0,
            b: 1,
            domain_a: 1,
            ring_a: 0,
            edge_a: 0,
            domain_b: 2,
            ring_b: 0,
            edge_b: 0
        }
    );
}

#[test]
fn edge_used_by_three_rings_is_rejected() {
    let mut points = SQUARE.to_vec();
    points.extend([(2.0, 1.0), (0.0, -4.0), (4.0, -4.0)]);
    let g = build(
        &points,
        &[(1, &[&[0, 1, 2, 3], &[0, 4, 1]]), (2, &[&[5, 6, 1, 0]])],
    );
    assert_eq!(
        err(&g),
        GeometryError::EdgeUsedTooOften {
            a: 0,
            b: 1,
            uses: 3
        }
    );
}

#[test]
fn hole_touching_the_outer_ring_along_an_edge_is_rejected() {
    let mut points = SQUARE.to_vec();
    points.push((2.0, 1.0));
    let g = build(&points, &[(1, &[&[0, 1, 2, 3], &[0, 4, 1]])]);
    assert_eq!(
        err(&g),
        GeometryError::EdgeSameDomainBothSides {
            a: 0,
            b: 1,
            domain: 1,
            ring_a: 0,
            ring_b: 1
        }
    );
}

#[test]
fn shared_edge_curved_on_one_side_only_is_rejected() {
    let mut g = build(
        &[
            (0.0, 0.0),
            (1.0, 0.0),
            (1.0, 1.0),
            (0.0, 1.0),
            (2.0, 0.0),
            (2.0, 1.0),
        ],
        &[(1, &[]), (2, &[&[1, 4, 5, 2]])],
    );
    g.add_ring(1, &[0, 1, 2, 3], Some(&[false, true, false, false]))
        .unwrap();
    assert_eq!(
        err(&g),
        GeometryError::CurvedMismatch {
            a: 1,
            b: 2,
            curved_domain: 1,
            curved_ring: 0,
            curved_edge: 1,
            straight_domain: 2,
            straight_ring: 0,
            straight_edge: 3
        }
    );
    // Curved on both sides is fine, and counted once per ring use.
    g.domains[1].rings[0].curved = vec![false, false, false, true];
    let valid = g.validate().unwrap();
    assert_eq!(valid.curved_edges, 2);
    let shared: Vec<_> = valid.edges.iter().filter(|e| e.uses.len() == 2).collect();
    assert_eq!(shared.len(), 1);
    assert!(shared[0].curved);
}

// ---------------------------------------------------------------- embedded rules

#[test]
fn embedded_point_outside_or_in_a_hole_is_rejected_and_on_a_boundary_splits_it() {
    let mut points = vec![(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)];
    points.extend([(4.0, 4.0), (4.0, 6.0), (6.0, 6.0), (6.0, 4.0)]);
    let base = build(&points, &[(1, &[&[0, 1, 2, 3], &[4, 5, 6, 7]])]);
    for (x, y) in [(11.0, 5.0), (5.0, 5.0)] {
        let mut g = base.clone();
        let p = g.add_point(x, y, 0.1);
        g.add_embedded_point(1).unwrap(); // a ring point: fine
        g.add_embedded_point(p).unwrap();
        assert_eq!(
            err(&g),
            GeometryError::EmbeddedPointOutside {
                position: 1,
                point: p
            },
            "({x}, {y})"
        );
    }
    // On the outer ring or on the hole: the ring edge is split there.
    for ((x, y), ring, edge) in [((5.0, 0.0), 0, (0, 1)), ((4.0, 5.0), 1, (4, 5))] {
        let mut g = base.clone();
        let p = g.add_point(x, y, 0.1);
        g.add_embedded_point(p).unwrap();
        let valid = g.validate().unwrap();
        check_edge_graph(&valid);
        assert_eq!(
            valid.ring_splits,
            vec![RingSplit {
                a: edge.0,
                b: edge.1,
                point: p
            }]
        );
        assert!(valid.domains[0].rings[ring].points.contains(&p));
    }
    let mut g = base.clone();
    let p = g.add_point(2.0, 5.0, 0.1);
    g.add_embedded_point(p).unwrap();
    assert_eq!(g.validate().unwrap().embedded_points, vec![p]);
}

#[test]
fn embedded_line_in_a_hole_is_rejected() {
    let mut points = vec![(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)];
    points.extend([(4.0, 4.0), (4.0, 6.0), (6.0, 6.0), (6.0, 4.0)]);
    points.extend([(2.0, 2.0), (4.5, 5.0), (5.5, 5.0)]);
    let mut g = build(&points, &[(1, &[&[0, 1, 2, 3], &[4, 5, 6, 7]])]);
    g.add_embedded_line(&[8, 0]).unwrap();
    g.add_embedded_line(&[9, 10]).unwrap();
    assert_eq!(
        err(&g),
        GeometryError::EmbeddedLineOutside {
            line: 1,
            position: 0,
            point: 9
        }
    );
}

#[test]
fn embedded_line_crossing_a_ring_or_another_line_is_repaired_and_along_a_ring_edge_rejected() {
    let mut points = SQUARE.to_vec();
    points.extend([(1.0, 1.0), (5.0, 1.0), (3.0, 0.5), (3.0, 3.0)]);
    // Leaving through edge 1 (x = 4): split there, the piece outside dropped.
    let mut g = build(&points, &[(1, &[&[0, 1, 2, 3]])]);
    g.add_embedded_line(&[4, 5]).unwrap();
    let valid = g.validate().unwrap();
    check_edge_graph(&valid);
    assert_eq!(valid.crossings.len(), 1);
    assert_eq!((valid.crossings[0].x, valid.crossings[0].y), (4.0, 1.0));
    assert_eq!(valid.clipped_pieces.len(), 1);
    assert_eq!(valid.clipped_pieces[0].points, vec![8, 5]);
    assert_eq!(valid.domains[0].rings[0].points, vec![0, 1, 8, 2, 3]);
    // Two lines crossing get a node at the crossing, in both.
    let mut g = build(&points, &[(1, &[&[0, 1, 2, 3]])]);
    g.add_embedded_line(&[4, 6]).unwrap();
    let p = g.add_point(2.0, 0.5, 0.1);
    g.add_embedded_line(&[p, 7]).unwrap();
    let valid = g.validate().unwrap();
    check_edge_graph(&valid);
    assert_eq!(valid.crossings.len(), 1);
    let embedded: Vec<(u32, u32)> = valid
        .edges
        .iter()
        .filter(|e| matches!(e.kind, EdgeKind::Embedded { .. }))
        .map(|e| (e.a, e.b))
        .collect();
    assert_eq!(embedded, vec![(4, 9), (9, 6), (8, 9), (9, 7)]);
    // An embedded line along a ring edge overlaps it.
    let mut g = build(&points, &[(1, &[&[0, 1, 2, 3]])]);
    g.add_embedded_line(&[0, 1]).unwrap();
    assert_eq!(
        err(&g),
        GeometryError::EmbeddedLineCrossesRing {
            meeting: Meeting::Overlaps,
            line: 0,
            segment: 0,
            domain: 1,
            ring: 0,
            edge: 0
        }
    );
}

#[test]
fn embedded_chord_between_ring_points_through_a_notch_is_rejected() {
    // A U-shaped domain; the chord from point 6 to point 3 spans the notch.
    let g_points = [
        (0.0, 0.0),
        (3.0, 0.0),
        (3.0, 3.0),
        (2.0, 3.0),
        (2.0, 1.0),
        (1.0, 1.0),
        (1.0, 3.0),
        (0.0, 3.0),
    ];
    let mut g = build(&g_points, &[(1, &[&[0, 1, 2, 3, 4, 5, 6, 7]])]);
    g.add_embedded_line(&[6, 3]).unwrap();
    assert_eq!(
        err(&g),
        GeometryError::EmbeddedLineOutside {
            line: 0,
            position: 0,
            point: 6
        }
    );
    // A chord through the inside is fine.
    let mut g = build(&g_points, &[(1, &[&[0, 1, 2, 3, 4, 5, 6, 7]])]);
    g.add_embedded_line(&[5, 0]).unwrap();
    g.add_embedded_line(&[4, 1]).unwrap();
    let valid = g.validate().unwrap();
    assert_eq!(valid.edges.len(), 10);
}

// ---------------------------------------------------------------- normalisation and edge graph

#[test]
fn clockwise_outer_and_counter_clockwise_inner_rings_are_reversed() {
    let mut points = vec![(0.0, 0.0), (0.0, 10.0), (10.0, 10.0), (10.0, 0.0)];
    points.extend([(4.0, 4.0), (6.0, 4.0), (6.0, 6.0), (4.0, 6.0)]);
    let g = build(&points, &[(1, &[&[0, 1, 2, 3], &[4, 5, 6, 7]])]);
    let valid = g.validate().unwrap();
    let outer = &valid.domains[0].rings[0];
    let inner = &valid.domains[0].rings[1];
    assert!(outer.reversed && inner.reversed);
    assert_eq!(outer.points, vec![3, 2, 1, 0]);
    assert_eq!(inner.points, vec![7, 6, 5, 4]);
    assert!(signed_area(&g, &outer.points) > 0.0);
    assert!(signed_area(&g, &inner.points) < 0.0);
    // Canonical edge 0 of the outer ring (3 -> 2) is input edge 2 (2 -> 3).
    let (index, forward) = outer.edges[0];
    let edge = &valid.edges[index as usize];
    assert_eq!((edge.a, edge.b, forward), (3, 2, true));
    assert_eq!(
        edge.uses,
        vec![EdgeUse {
            domain: 1,
            ring: 0,
            edge: 2,
            forward: true
        }]
    );
    assert_eq!(edge.left_domain, Some(1));
    // The last canonical edge (0 -> 3) is input edge 3 (3 -> 0).
    let edge = &valid.edges[outer.edges[3].0 as usize];
    assert_eq!((edge.a, edge.b, edge.uses[0].edge), (0, 3, 3));
    // Given the right way round, nothing is reversed.
    let g = build(&SQUARE, &[(1, &[&[0, 1, 2, 3]])]);
    let valid = g.validate().unwrap();
    assert!(!valid.domains[0].rings[0].reversed);
    assert_eq!(valid.domains[0].rings[0].points, vec![0, 1, 2, 3]);
    assert_eq!(valid.min, [0.0, 0.0]);
    assert_eq!(valid.max, [4.0, 4.0]);
}

/// Every ring edge of a valid geometry has its domain on its left.
fn check_edge_graph(valid: &ValidGeometry) {
    let mut pairs = HashSet::new();
    for e in &valid.edges {
        assert!(
            pairs.insert((e.a.min(e.b), e.a.max(e.b))),
            "edge {}-{} twice",
            e.a,
            e.b
        );
    }
    for domain in &valid.domains {
        for ring in &domain.rings {
            let n = ring.points.len();
            assert_eq!(ring.edges.len(), n);
            for (j, &(index, forward)) in ring.edges.iter().enumerate() {
                let e = &valid.edges[index as usize];
                let (a, b) = (ring.points[j], ring.points[(j + 1) % n]);
                if forward {
                    assert_eq!((e.a, e.b), (a, b));
                    assert_eq!(e.left_domain, Some(domain.id));
                } else {
                    assert_eq!((e.a, e.b), (b, a));
                    assert_eq!(e.right_domain, Some(domain.id));
                }
                assert!(e
                    .uses
                    .iter()
                    .any(|u| u.domain == domain.id && u.ring == ring.input_ring));
            }
        }
    }
}

#[test]
fn nested_three_edge_graph_has_each_shared_edge_once_with_both_domains() {
    let g = case("nested_three");
    let valid = g.validate().unwrap();
    check_edge_graph(&valid);
    assert_eq!(valid.edges.len(), 12, "three squares of four edges");
    let shared: Vec<_> = valid.edges.iter().filter(|e| e.uses.len() == 2).collect();
    assert_eq!(shared.len(), 8);
    for e in &shared {
        let (l, r) = (e.left_domain.unwrap(), e.right_domain.unwrap());
        assert_ne!(l, r);
        assert!(e.uses[0].forward != e.uses[1].forward);
        assert_eq!(e.kind, EdgeKind::Ring);
    }
    let mut sides: Vec<(i32, i32)> = shared
        .iter()
        .map(|e| {
            let (l, r) = (e.left_domain.unwrap(), e.right_domain.unwrap());
            (l.min(r), l.max(r))
        })
        .collect();
    sides.sort();
    sides.dedup();
    assert_eq!(sides, vec![(1, 2), (2, 3)]);
    let outer: Vec<_> = valid.edges.iter().filter(|e| e.uses.len() == 1).collect();
    assert!(outer
        .iter()
        .all(|e| e.left_domain == Some(1) && e.right_domain.is_none()));
    // Domain 1 is a frame (outer + hole), 3 the core.
    assert_eq!(valid.domains[0].rings.len(), 2);
    assert_eq!(valid.domains[2].id, 3);
}

#[test]
fn all_shared_cases_parse_and_validate() {
    for name in ALL_CASES {
        let g = case(name);
        assert_eq!(g.name, name);
        let valid = g.validate().unwrap_or_else(|e| panic!("{name}: {e}"));
        check_edge_graph(&valid);
        assert_eq!(valid.domains.len(), g.domains.len());
        assert!(valid.min[0] < valid.max[0] && valid.min[1] < valid.max[1]);
        let flagged: usize = g
            .domains
            .iter()
            .flat_map(|d| &d.rings)
            .map(|r| r.curved.iter().filter(|&&c| c).count())
            .sum();
        assert_eq!(valid.curved_edges, flagged, "{name}");
        for d in &valid.domains {
            for (r, ring) in d.rings.iter().enumerate() {
                let area = signed_area(&g, &ring.points);
                assert!(if r == 0 { area > 0.0 } else { area < 0.0 }, "{name}");
            }
        }
        assert_eq!(g.validate().unwrap(), valid, "{name}: deterministic");
    }
}

#[test]
fn shared_case_details() {
    let aquifer = case("aquifer_utm").validate().unwrap();
    assert_eq!(aquifer.embedded_points, vec![20, 21, 22]);
    let river: Vec<_> = aquifer
        .edges
        .iter()
        .filter(|e| matches!(e.kind, EdgeKind::Embedded { line: 0, .. }))
        .collect();
    assert_eq!(river.len(), 5);
    assert!(aquifer.min[0] > 4e5 && aquifer.min[1] > 4e6);
    let disk = case("disk").validate().unwrap();
    assert_eq!(disk.curved_edges, 16);
    assert_eq!(disk.edges.len(), 16);
    let nine = case("nine_domains").validate().unwrap();
    assert!(nine.edges.iter().all(|e| e.uses.len() <= 2));
    assert_eq!(nine.domains.len(), 9);
    let curved = case("curved_two_domains").validate().unwrap();
    let shared: Vec<_> = curved.edges.iter().filter(|e| e.uses.len() == 2).collect();
    assert!(!shared.is_empty());
}

// ---------------------------------------------------------------- JSON reader

const MINIMAL: &str = r#"{
  "format": "psmesh-geometry",
  "version": 1,
  "name": "tri",
  "extra": {"ignored": true},
  "points": [[0, 0, 0.5], [1, 0, 0.5], [0, 1, 0.5], [0.2, 0.2, 0.1]],
  "domains": [{"id": 5, "colour": "red", "rings": [{"points": [0, 1, 2], "curved": [1]}]}],
  "embedded": {"points": [3]}
}"#;

#[test]
fn json_minimal_reads_fields_and_ignores_unknown_ones() {
    let g = Geometry::from_json_str(MINIMAL).unwrap();
    assert_eq!(g.name, "tri");
    assert_eq!(g.points.len(), 4);
    assert_eq!(g.domains[0].id, 5);
    assert_eq!(g.domains[0].rings[0].curved, vec![false, true, false]);
    assert_eq!(g.embedded.points, vec![3]);
    assert!(g.embedded.lines.is_empty());
    assert_eq!(g.validate().unwrap().curved_edges, 1);
}

#[test]
fn json_syntax_error_reports_line_and_column() {
    let text =
        "{\n  \"format\": \"psmesh-geometry\",\n  \"version\": 1,\n  \"points\": [[0, 0, 1],, ]\n}";
    let e = Geometry::from_json_str(text).unwrap_err();
    match &e {
        GeometryError::Json { line, column, .. } => {
            assert_eq!(*line, 4);
            assert_eq!(*column, 24, "the second comma");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(e.kind(), GeometryErrorKind::Parse);
    assert!(e.to_string().starts_with("line 4, column 24: "));
}

#[test]
fn json_wrong_format_or_version_is_rejected() {
    let e = Geometry::from_json_str(&MINIMAL.replace("psmesh-geometry", "gmsh")).unwrap_err();
    assert_eq!(
        e,
        GeometryError::WrongFormat {
            found: "\"gmsh\"".into()
        }
    );
    assert_eq!(e.kind(), GeometryErrorKind::Parse);
    let e =
        Geometry::from_json_str(&MINIMAL.replace("\"version\": 1", "\"version\": 2")).unwrap_err();
    assert_eq!(e, GeometryError::UnsupportedVersion { found: "2".into() });
    let e = Geometry::from_json_str(r#"{"format": "psmesh-geometry"}"#).unwrap_err();
    assert_eq!(
        e,
        GeometryError::UnsupportedVersion {
            found: "missing".into()
        }
    );
    // A missing required field is a structure error with its place.
    let e = Geometry::from_json_str(r#"{"format": "psmesh-geometry", "version": 1, "points": []}"#)
        .unwrap_err();
    assert!(matches!(e, GeometryError::Json { line: 1, .. }), "{e:?}");
    assert!(e.to_string().contains("domains"));
}

#[test]
fn json_curved_position_out_of_range_and_bad_index_are_rejected() {
    let e = Geometry::from_json_str(&MINIMAL.replace("\"curved\": [1]", "\"curved\": [3]"))
        .unwrap_err();
    assert_eq!(
        e,
        GeometryError::CurvedEdgeOutOfRange {
            domain: 5,
            ring: 0,
            edge: 3,
            edges: 3
        }
    );
    let e = Geometry::from_json_str(&MINIMAL.replace("[0, 1, 2]", "[0, 1, 7]")).unwrap_err();
    assert_eq!(
        e,
        GeometryError::RingPointOutOfRange {
            domain: 5,
            ring: 0,
            position: 2,
            index: 7,
            point_count: 4
        }
    );
    let e = Geometry::from_json_str(&MINIMAL.replace("\"id\": 5", "\"id\": 0")).unwrap_err();
    assert_eq!(e, GeometryError::InvalidDomainId { id: 0 });
}

#[test]
fn json_negative_spacing_is_rejected_by_validation_naming_the_point() {
    let g = Geometry::from_json_str(&MINIMAL.replace("[1, 0, 0.5]", "[1, 0, -0.5]")).unwrap();
    assert_eq!(
        g.validate(),
        Err(GeometryError::InvalidSpacing {
            point: 1,
            spacing: -0.5
        })
    );
}

#[test]
fn missing_file_is_an_io_error_naming_the_path() {
    let path = Path::new("/nonexistent/psmesh/none.json");
    let e = Geometry::from_json_file(path).unwrap_err();
    assert_eq!(e.kind(), GeometryErrorKind::Io);
    assert!(
        e.to_string().contains("/nonexistent/psmesh/none.json"),
        "{e}"
    );
}

// ---------------------------------------------------------------- scale

#[test]
fn ring_with_100k_points_validates_without_quadratic_work() {
    let n = 100_000u32;
    let mut g = Geometry::new();
    for k in 0..n {
        let t = std::f64::consts::TAU * f64::from(k) / f64::from(n);
        g.add_point(t.cos(), t.sin(), 0.01);
    }
    // A comb-like inner ring would be worse; a circle with a wavy hole is
    // the realistic large case.
    let hole: Vec<u32> = (0..1000u32)
        .map(|k| {
            let t = -std::f64::consts::TAU * f64::from(k) / 1000.0;
            let r = 0.5 + 0.05 * (7.0 * t).sin();
            g.add_point(r * t.cos(), r * t.sin(), 0.01)
        })
        .collect();
    g.add_domain(1).unwrap();
    let outer: Vec<u32> = (0..n).collect();
    g.add_ring(1, &outer, None).unwrap();
    g.add_ring(1, &hole, None).unwrap();
    let start = std::time::Instant::now();
    let valid = g.validate().unwrap();
    assert_eq!(valid.edges.len(), 101_000);
    // Generous bound (debug build, shared machine); quadratic work would take minutes.
    assert!(start.elapsed().as_secs() < 30, "{:?}", start.elapsed());
    // Break it: swap two neighbouring points far from the start to make a tiny bow-tie.
    let mut broken = g.clone();
    broken.domains[0].rings[0].points.swap(50_000, 50_001);
    assert_eq!(
        broken.validate(),
        Err(GeometryError::RingSelfIntersection {
            meeting: Meeting::Crosses,
            domain: 1,
            ring: 0,
            first_edge: 49_999,
            second_edge: 50_001
        })
    );
}

// ---------------------------------------------------------------- touching that is allowed

#[test]
fn rings_touching_at_shared_points_are_accepted() {
    // Two triangular holes touching each other at point 5, and one of them
    // touching the outer ring at its corner 0.
    let g = build(
        &[
            (0.0, 0.0),
            (10.0, 0.0),
            (10.0, 10.0),
            (0.0, 10.0),
            (3.0, 1.0),
            (3.0, 3.0),
            (1.0, 3.0),
            (6.0, 3.0),
            (5.0, 5.0),
        ],
        &[(1, &[&[0, 1, 2, 3], &[0, 6, 5, 4], &[5, 8, 7]])],
    );
    let valid = g.validate().unwrap();
    check_edge_graph(&valid);
    assert_eq!(valid.edges.len(), 4 + 4 + 3);
    assert!(
        !valid.domains[0].rings[2].reversed,
        "hole 2 was given clockwise"
    );
}

#[test]
fn river_crossing_an_interface_at_a_shared_point_is_accepted() {
    let mut g = build(
        &[
            (0.0, 0.0),
            (1.0, 0.0),
            (1.0, 1.0),
            (0.0, 1.0),
            (2.0, 0.0),
            (2.0, 1.0),
        ],
        &[(1, &[&[0, 1, 2, 3]]), (2, &[&[1, 4, 5, 2]])],
    );
    let a = g.add_point(0.5, 0.5, 0.05);
    let b = g.add_point(1.5, 0.5, 0.05);
    g.add_embedded_line(&[a, 2, b]).unwrap();
    let valid = g.validate().unwrap();
    check_edge_graph(&valid);
    assert_eq!(valid.edges.len(), 7 + 2);
    // The same river cutting the interface between points gets a node
    // there, in the river and in both rings.
    let mut g2 = g.clone();
    g2.embedded.lines[0] = vec![a, b];
    let valid = g2.validate().unwrap();
    check_edge_graph(&valid);
    let node = valid.crossings[0].point;
    assert_eq!((valid.crossings[0].x, valid.crossings[0].y), (1.0, 0.5));
    assert_eq!(valid.domains[0].rings[0].points, vec![0, 1, node, 2, 3]);
    assert_eq!(valid.domains[1].rings[0].points, vec![1, 4, 5, 2, node]);
}
