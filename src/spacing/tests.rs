use std::collections::HashMap;

use glam::DVec2;

use super::*;
use crate::triangulation::{Triangulation, VertexKind, CONSTRAINED};

/// A unit square's table with the given corner spacings and, optionally, a
/// well at `well` with its spacing; every triangle inside tagged domain 1,
/// the rest 0.
fn square(spacings: [f64; 4], well: Option<(DVec2, f64)>) -> Triangulation {
    let mut tri = Triangulation::with_bounds(DVec2::ZERO, DVec2::ONE);
    let corners = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
    let ids: Vec<u32> = corners
        .iter()
        .zip(spacings)
        .map(|(&(x, y), s)| tri.push_vertex(DVec2::new(x, y), s, VertexKind::Input))
        .collect();
    for &v in &ids {
        tri.insert_vertex(v).unwrap();
    }
    if let Some((p, s)) = well {
        let v = tri.push_vertex(p, s, VertexKind::Input);
        tri.insert_vertex(v).unwrap();
    }
    for k in 0..4 {
        let (t, i) = tri.find_edge(ids[k], ids[(k + 1) % 4]).unwrap();
        tri.set_edge_flags(t, i, CONSTRAINED);
    }
    let live: Vec<u32> = tri.live_triangles().collect();
    for t in live {
        let [a, b, c] = tri.corners(t);
        let m = (a + b + c) / 3.0;
        let inside = m.cmpgt(DVec2::ZERO).all() && m.cmplt(DVec2::ONE).all();
        tri.set_domain(t, i32::from(inside));
    }
    tri
}

fn field_of(tri: &Triangulation, gradation: f64) -> SpacingField {
    build_field(tri, &[], &HashMap::new(), gradation, 100_000, None)
        .unwrap()
        .0
}

/// Deterministic points in the unit square.
fn samples(n: usize) -> Vec<DVec2> {
    let mut z = 0x2545_F491_4F6C_DD1Du64;
    let mut next = || {
        z ^= z << 13;
        z ^= z >> 7;
        z ^= z << 17;
        (z >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n).map(|_| DVec2::new(next(), next())).collect()
}

#[test]
fn a_uniform_spacing_is_that_constant_exactly() {
    let field = field_of(&square([0.05; 4], None), 0.2);
    assert_eq!(field.constant_value(), Some(0.05));
    let mut cursor = FieldCursor::new(&field);
    for p in samples(100) {
        assert_eq!(cursor.at(p).to_bits(), 0.05f64.to_bits());
    }
    // The ideal count of the unit square: 4 / (sqrt 3 h^2).
    let ideal = field.ideal_triangles(&[1]);
    let expected = 4.0 / (3f64.sqrt() * 0.05 * 0.05);
    assert!(
        (ideal - expected).abs() < 1e-9 * expected,
        "{ideal} {expected}"
    );
}

#[test]
fn a_fine_well_grows_by_the_gradation_and_no_faster() {
    let g = 0.2;
    let well = DVec2::new(0.3, 0.4);
    let field = field_of(&square([1.0; 4], Some((well, 0.001))), g);
    assert!(field.constant_value().is_none());
    assert!(
        field.background_nodes() > 5,
        "the background is refined around the well"
    );
    let mut cursor = FieldCursor::new(&field);
    let points = samples(2000);
    for &p in &points {
        let h = cursor.at(p);
        // Never far above the cone of the well (the nodes are graded along
        // the background's edges exactly, the interpolant between them to
        // within its triangles' shape), nor above the corners' 1.0.
        assert!(
            h <= 1.15 * (0.001 + g * p.distance(well)) + 1e-12,
            "{p:?}: {h}"
        );
        assert!(h <= 1.0 && h > 0.0);
    }
    // The linear interpolant of the graded nodes grows by about g: between
    // any two sample points at most 2 g per unit length (the background's
    // triangles are not equilateral).
    for w in points.windows(2) {
        let (a, b) = (cursor.at(w[0]), cursor.at(w[1]));
        assert!(
            (a - b).abs() <= 2.0 * g * w[0].distance(w[1]) + 1e-12,
            "{w:?}: {a} {b}"
        );
    }
    // Far from the well it is not much below the cone either (the
    // refinement carries the limit, it does not flood the square).
    let far = DVec2::new(0.9, 0.9);
    let cone = 0.001 + g * far.distance(well);
    assert!(
        cursor.at(far) >= 0.7 * cone,
        "{} against {cone}",
        cursor.at(far)
    );
}

#[test]
fn the_value_does_not_depend_on_the_hint() {
    let field = field_of(
        &square([0.5, 0.1, 0.02, 0.3], Some((DVec2::new(0.6, 0.2), 0.004))),
        0.2,
    );
    let points = samples(500);
    let mut forward = FieldCursor::new(&field);
    let a: Vec<u64> = points.iter().map(|&p| forward.at(p).to_bits()).collect();
    let mut backward = FieldCursor::new(&field);
    let mut b: Vec<u64> = points
        .iter()
        .rev()
        .map(|&p| backward.at(p).to_bits())
        .collect();
    b.reverse();
    assert_eq!(a, b);
    let mut hint = NONE;
    for (k, &p) in points.iter().enumerate() {
        hint = NONE;
        assert_eq!(field.at(p, &mut hint).to_bits(), a[k]);
    }
    let _ = hint;
}

#[test]
fn the_feature_size_limits_the_spacing_between_features_that_are_not_incident() {
    // Two wells 0.05 apart in a square of spacing 1: each well is a feature
    // of its own, so each gets at most their distance (above the floor of
    // 1/64 of its spacing).
    let mut tri = square([1.0; 4], Some((DVec2::new(0.5, 0.5), 1.0)));
    let v = tri.push_vertex(DVec2::new(0.55, 0.5), 1.0, VertexKind::Input);
    tri.insert_vertex(v).unwrap();
    let live: Vec<u32> = tri.live_triangles().collect();
    for t in live {
        let [a, b, c] = tri.corners(t);
        let m = (a + b + c) / 3.0;
        let inside = m.cmpgt(DVec2::ZERO).all() && m.cmplt(DVec2::ONE).all();
        tri.set_domain(t, i32::from(inside));
    }
    let features: Vec<Feature> = (0..tri.vertex_count() as u32).map(Feature::Point).collect();
    let (field, _) = build_field(&tri, &features, &HashMap::new(), 0.2, 10_000, None).unwrap();
    let mut cursor = FieldCursor::new(&field);
    let h = cursor.at(DVec2::new(0.5, 0.5));
    assert!(h <= 0.05 * (1.0 + 1e-12), "{h}");
    assert!(h >= 1.0 / 64.0, "{h}");
    // Without features nothing limits it.
    let free = field_of(&tri, 0.2);
    assert_eq!(free.constant_value(), Some(1.0));
}

#[test]
fn the_tie_breaking_after_each_round_leaves_no_tie_to_flip() {
    // A lattice of nodes (every cell of it four cocircular nodes) and a
    // fine well: the refinement rounds insert centroids among the ties,
    // and each round's pass looks at the new triangles alone; under test
    // every pass checks that no side of the table is left to flip.
    let mut tri = square([0.5; 4], Some((DVec2::new(0.43, 0.57), 0.002)));
    for i in 1..10 {
        for j in 1..10 {
            let p = DVec2::new(f64::from(i) * 0.1, f64::from(j) * 0.1);
            let v = tri.push_vertex(p, 0.5, VertexKind::Input);
            tri.insert_vertex(v).unwrap();
        }
    }
    let live: Vec<u32> = tri.live_triangles().collect();
    for t in live {
        let [a, b, c] = tri.corners(t);
        let m = (a + b + c) / 3.0;
        let inside = m.cmpgt(DVec2::ZERO).all() && m.cmplt(DVec2::ONE).all();
        tri.set_domain(t, i32::from(inside));
    }
    let field = field_of(&tri, 0.2);
    assert!(
        field.background_nodes() > 100,
        "the well refines the background"
    );
    let mut cursor = FieldCursor::new(&field);
    let near = cursor.at(DVec2::new(0.43, 0.57));
    assert_eq!(near, 0.002);
}

/// A fine wall along y = 0 (`n` nodes) under a strip 0.3 high whose top
/// corners are coarse: the table's triangles fan from the top corners to
/// the wall.
fn fine_wall(n: usize) -> Triangulation {
    let mut tri = Triangulation::with_bounds(DVec2::ZERO, DVec2::new(1.0, 0.3));
    let wall: Vec<u32> = (0..=n)
        .map(|i| {
            tri.push_vertex(
                DVec2::new(i as f64 / n as f64, 0.0),
                1e-3,
                VertexKind::Input,
            )
        })
        .collect();
    let top = [DVec2::new(1.0, 0.3), DVec2::new(0.0, 0.3)]
        .map(|p| tri.push_vertex(p, 0.2, VertexKind::Input));
    for &v in wall.iter().chain(&top) {
        tri.insert_vertex(v).unwrap();
    }
    let ring: Vec<u32> = wall.iter().copied().chain(top).collect();
    for k in 0..ring.len() {
        let (t, i) = tri.find_edge(ring[k], ring[(k + 1) % ring.len()]).unwrap();
        tri.set_edge_flags(t, i, CONSTRAINED);
    }
    let live: Vec<u32> = tri.live_triangles().collect();
    for t in live {
        let [a, b, c] = tri.corners(t);
        let m = (a + b + c) / 3.0;
        let inside = m.cmpgt(DVec2::ZERO).all() && m.cmplt(DVec2::new(1.0, 0.3)).all();
        tri.set_domain(t, i32::from(inside));
    }
    tri
}

#[test]
fn a_point_rounded_off_the_boundary_finds_the_triangle_the_cell_search_finds() {
    let n = 400;
    let field = field_of(&fine_wall(n), 0.2);
    let triangle = |w: &Walk| match *w {
        Walk::Inside(t) | Walk::Outside(t) => t,
    };
    let mut shortcut = 0;
    let mut points = 0;
    for i in 0..n {
        // Just below the wall: inside a piece, and at a wall node.
        for x in [(i as f64 + 0.37) / n as f64, i as f64 / n as f64] {
            let p = DVec2::new(x, -1e-17);
            points += 1;
            let mut hint = NONE;
            field.at(DVec2::new(x, 1e-3), &mut hint);
            let (holders, exit) = field.short_walk(p, hint);
            assert!(holders.is_none(), "({x}, -1e-17) is outside the background");
            let searched = field.nearest_in_cells(p, field.grid.cell_coords(p), None);
            if let Some(near) = exit.and_then(|t| field.nearest_by_rounding(p, t)) {
                shortcut += 1;
                assert_eq!(near, triangle(&searched), "at ({x}, -1e-17)");
            }
            // The value, whichever way the query goes.
            let mut from_hint = hint;
            let value = field.at(p, &mut from_hint);
            let expected = field.interpolate(triangle(&searched), p, false);
            assert_eq!(value.to_bits(), expected.to_bits(), "at ({x}, -1e-17)");
        }
    }
    // The shortcut answers for most such points (700 of 800 here).
    assert!(shortcut * 4 >= points * 3, "{shortcut} of {points}");
}

/// The refinement splits a boundary side its centroids would encroach,
/// where it used to insert the centroid: a square graded from a corner
/// (spacing 1e-3 there, 0.5 at the others), and one with a fine well next
/// to a side, get nodes on their sides near the fine spacing, and no
/// background triangle is a sliver (the rounds piled the centroids of the
/// triangles on a side ever nearer the side).
#[test]
fn the_refinement_splits_the_sides_it_would_encroach() {
    let corner = square([1e-3, 0.5, 0.5, 0.5], None);
    let well = square([0.5; 4], Some((DVec2::new(0.5, 0.2), 1e-3)));
    for (name, table) in [("corner", corner), ("well", well)] {
        let field = field_of(&table, 0.2);
        let on_sides = field
            .points
            .iter()
            .filter(|p| {
                let on_side = p.x == 0.0 || p.y == 0.0 || p.x == 1.0 || p.y == 1.0;
                let corner = (p.x == 0.0 || p.x == 1.0) && (p.y == 0.0 || p.y == 1.0);
                on_side && !corner
            })
            .count();
        let flattest = field
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| field.points[v as usize]);
                let longest = a.distance(b).max(b.distance(c)).max(c.distance(a));
                (b - a).perp_dot(c - a).abs() / (longest * longest)
            })
            .fold(f64::INFINITY, f64::min);
        eprintln!("{name}: {on_sides} nodes on the sides, flattest {flattest:e}");
        assert!(
            on_sides > 0,
            "{name}: no background node on the square's sides"
        );
        assert!(
            flattest > 1e-3,
            "{name}: a triangle of height {flattest} x its longest side"
        );
    }
}
