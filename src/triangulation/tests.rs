use super::ops::SCAN_PARALLEL_FROM;
use super::*;
use crate::predicates::{incircle, orient2d, CircleSide, Orientation};
use glam::DVec2;

fn lcg(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*state >> 11) as f64) / ((1u64 << 53) as f64)
}

fn assert_delaunay(tr: &Triangulation) {
    for t in tr.live_triangles() {
        for i in 0..3 {
            if tr.is_constrained(t, i) {
                continue;
            }
            assert!(
                !tr.edge_is_illegal(t, i),
                "edge {t}/{i} not locally Delaunay"
            );
        }
    }
}

fn random_triangulation(n: usize, seed: u64) -> Triangulation {
    let mut tr = Triangulation::with_bounds(DVec2::ZERO, DVec2::ONE);
    let mut s = seed;
    for _ in 0..n {
        let p = DVec2::new(lcg(&mut s), lcg(&mut s));
        let v = tr.push_vertex(p, 0.1, VertexKind::Input);
        tr.insert_vertex(v).unwrap();
    }
    tr
}

/// The triangles of `tr` as sorted corner triples, sorted.
fn triangle_set(tr: &Triangulation) -> Vec<[u32; 3]> {
    let mut set: Vec<[u32; 3]> = tr
        .live_triangles()
        .map(|t| {
            let mut v = tr.triangle(t).v;
            v.sort_unstable();
            v
        })
        .collect();
    set.sort_unstable();
    set
}

#[test]
fn legalizing_around_moved_vertices_by_fans_or_by_a_scan_gives_the_delaunay_table() {
    for seed in [3u64, 11, 29] {
        let mut tr = random_triangulation(3000, seed);
        // Every third vertex moved by up to a fifth of the mean spacing,
        // where its fan stays counter-clockwise.
        let mut s = seed ^ 0x9E37;
        let mut moved = Vec::new();
        let mut fan = Fan::default();
        for v in (RECTANGLE_VERTICES..tr.vertex_count() as u32).step_by(3) {
            let old = tr.point(v);
            let d = DVec2::new(lcg(&mut s) - 0.5, lcg(&mut s) - 0.5) * 0.008;
            tr.set_position(v, old + d);
            tr.fan_into(v, &mut fan);
            let ccw = fan.triangles.iter().all(|&t| {
                let [a, b, c] = tr.corners(t);
                orient2d(a, b, c) == Orientation::CounterClockwise
            });
            if ccw {
                moved.push(v);
            } else {
                tr.set_position(v, old);
            }
        }
        assert!(moved.len() > 900, "{} moved", moved.len());
        let mut by_fans = tr.clone();
        let mut scanned = tr.clone();
        let (mut touched_fans, mut touched_scan) = (Vec::new(), Vec::new());
        let flips_fans = by_fans
            .legalize_fans(&moved, "test", Some(&mut touched_fans))
            .unwrap();
        let flips_scan = scanned
            .legalize_scanned(&moved, "test", Some(&mut touched_scan), 1)
            .unwrap();
        assert!(
            flips_fans > 20 && flips_scan > 20,
            "{flips_fans} / {flips_scan} flips"
        );
        assert_eq!(touched_scan.len(), 2 * flips_scan);
        for t in [&by_fans, &scanned] {
            t.verify_topology().unwrap();
            assert_delaunay(t);
        }
        assert_eq!(triangle_set(&by_fans), triangle_set(&scanned));
        // legalize_around takes the scan here (a third of the vertices moved).
        let mut around = tr.clone();
        assert_eq!(
            around.legalize_around(&moved, "test", None, 1).unwrap(),
            flips_scan
        );
        assert_eq!(triangle_set(&around), triangle_set(&scanned));
    }
}

#[test]
fn a_scan_on_threads_flips_as_one_scan_does() {
    // A table above the scan's parallel size, a third of it moved: one
    // thread or three, the same flips into the same slots.
    let mut tr = random_triangulation(34_000, 5);
    assert!(tr.triangle_slots() >= SCAN_PARALLEL_FROM);
    let mut s = 17u64;
    let mut moved = Vec::new();
    let mut fan = Fan::default();
    for v in (RECTANGLE_VERTICES..tr.vertex_count() as u32).step_by(3) {
        let old = tr.point(v);
        tr.set_position(
            v,
            old + DVec2::new(lcg(&mut s) - 0.5, lcg(&mut s) - 0.5) * 0.0025,
        );
        tr.fan_into(v, &mut fan);
        if fan.triangles.iter().all(|&t| {
            let [a, b, c] = tr.corners(t);
            orient2d(a, b, c) == Orientation::CounterClockwise
        }) {
            moved.push(v);
        } else {
            tr.set_position(v, old);
        }
    }
    let mut one = tr.clone();
    let mut three = tr;
    let (mut touched_one, mut touched_three) = (Vec::new(), Vec::new());
    let flips = one
        .legalize_scanned(&moved, "test", Some(&mut touched_one), 1)
        .unwrap();
    assert!(flips > 100, "{flips} flips");
    assert_eq!(
        three
            .legalize_scanned(&moved, "test", Some(&mut touched_three), 3)
            .unwrap(),
        flips
    );
    assert_eq!(touched_one, touched_three);
    assert_eq!(one.triangle_slots(), three.triangle_slots());
    for t in 0..one.triangle_slots() as u32 {
        assert_eq!(one.triangle(t), three.triangle(t), "slot {t}");
    }
    assert_delaunay(&three);
}

#[test]
fn initial_rectangle_is_valid() {
    let tr = Triangulation::with_bounds(DVec2::ZERO, DVec2::ONE);
    tr.verify_topology().unwrap();
    assert_eq!(tr.live_triangle_count(), 2);
}

#[test]
fn random_insertion_is_delaunay() {
    let tr = random_triangulation(2000, 7);
    tr.verify_topology().unwrap();
    assert_delaunay(&tr);
    // Euler: a triangulated rectangle with n + 4 vertices has 2(n + 4) - 2 - 2 triangles.
    assert_eq!(tr.live_triangle_count(), 2 * (2000 + 4) - 4 - 2);
}

#[test]
fn grid_points_with_cocircular_quads() {
    let mut tr = Triangulation::with_bounds(DVec2::ZERO, DVec2::splat(10.0));
    for i in 0..=10 {
        for j in 0..=10 {
            let v = tr.push_vertex(DVec2::new(i as f64, j as f64), 1.0, VertexKind::Input);
            tr.insert_vertex(v).unwrap();
        }
    }
    tr.verify_topology().unwrap();
    assert_delaunay(&tr);
    let v = tr.push_vertex(DVec2::new(3.0, 4.0), 1.0, VertexKind::Input);
    assert!(matches!(
        tr.insert_vertex(v),
        Err(InsertError::Duplicate { .. })
    ));
}

#[test]
fn collinear_points_on_a_line() {
    let mut tr = Triangulation::with_bounds(DVec2::ZERO, DVec2::ONE);
    for k in [0.0, 1.0, 0.5, 0.25, 0.75, 0.125] {
        let v = tr.push_vertex(DVec2::new(k, 0.0), 0.1, VertexKind::Input);
        tr.insert_vertex(v).unwrap();
    }
    tr.verify_topology().unwrap();
    assert_delaunay(&tr);
}

#[test]
fn find_edge_and_fans() {
    let tr = random_triangulation(300, 11);
    for t in tr.live_triangles() {
        let tri = tr.triangles[t as usize];
        for i in 0..3 {
            let (a, b) = (tri.v[ccw(i)], tri.v[cw(i)]);
            assert_eq!(tr.find_edge(a, b), Some((t, i)));
        }
    }
    for v in RECTANGLE_VERTICES..tr.vertex_count() as u32 {
        let fan = tr.fan(v);
        assert!(fan.closed, "interior vertex {v} has a closed fan");
        let degree = tr
            .live_triangles()
            .filter(|&t| tr.triangles[t as usize].index_of(v).is_some())
            .count();
        assert_eq!(fan.triangles.len(), degree);
    }
    let corner = tr.fan(0);
    assert!(!corner.closed);
}

#[test]
fn constrained_edge_survives_insertion() {
    let mut tr = Triangulation::with_bounds(DVec2::ZERO, DVec2::ONE);
    let a = tr.push_vertex(DVec2::new(0.0, 0.5), 0.1, VertexKind::Input);
    let b = tr.push_vertex(DVec2::new(1.0, 0.5), 0.1, VertexKind::Input);
    tr.insert_vertex(a).unwrap();
    tr.insert_vertex(b).unwrap();
    let (t, i) = tr.find_edge(a, b).expect("edge a-b");
    tr.set_edge_flags(t, i, CONSTRAINED);
    let mut s = 3u64;
    for _ in 0..500 {
        let p = DVec2::new(lcg(&mut s), lcg(&mut s));
        let v = tr.push_vertex(p, 0.1, VertexKind::Input);
        tr.insert_vertex(v).unwrap();
    }
    tr.verify_topology().unwrap();
    assert!(tr.find_edge(a, b).is_some(), "constrained edge was lost");
    assert_delaunay(&tr);
    // A point exactly on the constrained edge splits it into two constrained halves.
    let m = tr.push_vertex(DVec2::new(0.5, 0.5), 0.1, VertexKind::Input);
    tr.insert_vertex(m).unwrap();
    tr.verify_topology().unwrap();
    let (t1, i1) = tr.find_edge(a, m).expect("a-m");
    let (t2, i2) = tr.find_edge(m, b).expect("m-b");
    assert!(tr.is_constrained(t1, i1) && tr.is_constrained(t2, i2));
}

#[test]
fn flips_and_legalize_restore_delaunay() {
    let mut tr = random_triangulation(400, 5);
    // Make it non-Delaunay by flipping a bunch of edges, then legalise.
    let mut flipped = 0;
    for t in 0..tr.triangles.len() as u32 {
        if flipped > 100 {
            break;
        }
        if tr.flip(t, 0).is_some() {
            flipped += 1;
        }
    }
    tr.verify_topology().unwrap();
    let flips = tr.legalize("test").unwrap();
    assert!(flips > 0);
    tr.verify_topology().unwrap();
    assert_delaunay(&tr);
}

/// The corners `v` from the lowest vertex (the same triangle whatever
/// corner its record starts at).
fn from_lowest(mut v: [u32; 3]) -> [u32; 3] {
    let k = (0..3).min_by_key(|&k| v[k]).unwrap();
    v.rotate_left(k);
    v
}

/// Deletes the triangles that touch the rectangle corners (their
/// neighbours relinked to the outside); returns the corners, from the
/// lowest, of the triangles left.
fn delete_corner_triangles(tr: &mut Triangulation) -> Vec<[u32; 3]> {
    let live: Vec<u32> = tr.live_triangles().collect();
    let mut kept = Vec::new();
    for &t in &live {
        let tri = tr.triangles[t as usize];
        if tri.v.iter().any(|&v| v < RECTANGLE_VERTICES) {
            for k in 0..3 {
                let nb = tri.n[k];
                tr.relink(nb, t, NO_NEIGHBOR);
            }
            tr.kill_triangle(t);
        } else {
            kept.push(from_lowest(tri.v));
        }
    }
    assert!(kept.len() < live.len());
    kept
}

#[test]
fn filling_free_slots_keeps_the_triangles_and_their_links() {
    let mut tr = random_triangulation(200, 9);
    let mut kept = delete_corner_triangles(&mut tr);
    // No vertex names a dead slot (the corners none).
    tr.repair_vertex_triangles();
    tr.fill_free_slots();
    tr.verify_topology().unwrap();
    assert!(tr.triangles.iter().all(|t| t.is_alive()));
    assert!(tr.free.is_empty());
    let mut now: Vec<[u32; 3]> = tr.triangles.iter().map(|tri| from_lowest(tri.v)).collect();
    kept.sort_unstable();
    now.sort_unstable();
    assert_eq!(now, kept);
    for v in RECTANGLE_VERTICES..tr.vertex_count() as u32 {
        let t = tr.vertex_triangle[v as usize];
        assert!(t != NO_NEIGHBOR && tr.triangles[t as usize].v.contains(&v));
    }
    assert!((tr.last as usize) < tr.triangles.len());
}

#[test]
fn compact_keeps_topology() {
    let mut tr = random_triangulation(200, 9);
    delete_corner_triangles(&mut tr);
    tr.compact();
    tr.verify_topology().unwrap();
    assert!(tr.triangles.iter().all(|t| t.is_alive()));
    let [a, b, c] = tr.corners(0);
    assert_eq!(
        incircle(a, b, c, a + (b - a) * 0.5 + (c - a) * 0.25),
        CircleSide::Inside
    );
}

/// Where `p` lies in the closed live triangles of `tr`, by a scan: the
/// triangles that hold it and whether it is a vertex of one.
fn holders(tr: &Triangulation, p: DVec2) -> Vec<u32> {
    use crate::predicates::{orient2d, Orientation};
    tr.live_triangles()
        .filter(|&t| {
            let [a, b, c] = tr.corners(t);
            [(a, b), (b, c), (c, a)]
                .iter()
                .all(|&(x, y)| orient2d(x, y, p) != Orientation::Clockwise)
        })
        .collect()
}

#[test]
fn the_walk_along_a_segment_finds_the_triangle_in_a_table_that_is_not_convex() {
    // An integer grid (collinear rows, cocircular squares: segments pass
    // through vertices and run along sides), with a hole cut through its
    // middle and the rectangle's corner triangles gone: not convex.
    let mut tr = Triangulation::with_bounds(DVec2::splat(-1.0), DVec2::splat(11.0));
    for i in 0..=10 {
        for j in 0..=10 {
            let v = tr.push_vertex(
                DVec2::new(f64::from(i), f64::from(j)),
                1.0,
                VertexKind::Input,
            );
            tr.insert_vertex(v).unwrap();
        }
    }
    delete_corner_triangles(&mut tr);
    let hole: Vec<u32> = tr
        .live_triangles()
        .filter(|&t| {
            let [a, b, c] = tr.corners(t);
            let m = (a + b + c) / 3.0;
            m.x > 3.0 && m.x < 7.0 && m.y > 2.0 && m.y < 9.0
        })
        .collect();
    tr.delete_triangles(&hole);
    tr.repair_vertex_triangles();
    tr.verify_topology().unwrap();
    let vertices: Vec<u32> = (RECTANGLE_VERTICES..tr.vertex_count() as u32)
        .filter(|&v| tr.vertex_triangle[v as usize] != NO_NEIGHBOR)
        .collect();
    let mut s = 11u64;
    let (mut found, mut outside, mut visibility_lost) = (0, 0, 0);
    let (mut on_edge, mut on_vertex) = (0, 0);
    for k in 0..3000 {
        // Random points, and every eighth a grid point or a side's midpoint.
        let mut p = DVec2::new(lcg(&mut s) * 12.0 - 1.0, lcg(&mut s) * 12.0 - 1.0);
        if k % 8 == 0 {
            p = (p * 2.0).round() * 0.5;
        }
        let from = vertices[(lcg(&mut s) * vertices.len() as f64) as usize % vertices.len()];
        let held = holders(&tr, p);
        match tr.locate_along(from, p) {
            Location::Inside(t) => {
                assert_eq!(held, vec![t], "{p} from {from}");
                found += 1;
            }
            Location::OnEdge(t, i) => {
                // Two triangles hold it, or one where the side bounds the table.
                assert!(
                    held.len() <= 2 && held.contains(&t),
                    "{p} from {from}: {held:?}"
                );
                let tri = tr.triangle(t);
                let (a, b) = (tr.point(tri.v[ccw(i)]), tr.point(tri.v[cw(i)]));
                assert_eq!(
                    crate::predicates::orient2d(a, b, p),
                    crate::predicates::Orientation::Collinear
                );
                found += 1;
                on_edge += 1;
            }
            Location::OnVertex(v) => {
                assert_eq!(tr.point(v), p);
                found += 1;
                on_vertex += 1;
            }
            Location::Outside => {
                // The segment leaves the table somewhere: a point on it
                // that no live triangle holds.
                let q = tr.point(from);
                let leaves = (0..=1000)
                    .any(|j| holders(&tr, q + (p - q) * (f64::from(j) / 1000.0)).is_empty());
                assert!(leaves, "{p} from {from}: lost inside the table");
                outside += 1;
            }
        }
        // From a corner of the triangle that holds p, the segment lies in
        // it: always found.
        if let Some(&t) = held.first() {
            for corner in tr.triangle(t).v {
                assert_ne!(
                    tr.locate_along(corner, p),
                    Location::Outside,
                    "{p} from {corner}"
                );
            }
            let far = tr.vertex_triangle[from as usize];
            if tr.locate_from(p, far) == Location::Outside {
                visibility_lost += 1;
            }
        }
    }
    assert!(
        found > 500 && outside > 100 && on_edge > 10 && on_vertex > 10,
        "{found} found ({on_edge} on a side, {on_vertex} on a vertex), {outside} outside"
    );
    // The case the walk along a segment is for: the visibility walk from a
    // far triangle stops at the hole for some points inside the table.
    assert!(visibility_lost > 0);
}

#[test]
fn replacing_a_wheel_of_hundreds_of_triangles_links_every_side() {
    // A point joined to 400 points on a circle: the fan of a pseudo-point
    // with a long link, replaced by a fan from one of its ring points.
    let mut tr = Triangulation::with_bounds(DVec2::ZERO, DVec2::ONE);
    let centre = tr.push_vertex(DVec2::splat(0.5), 0.1, VertexKind::Input);
    tr.insert_vertex(centre).unwrap();
    let n = 400;
    for k in 0..n {
        let a = std::f64::consts::TAU * k as f64 / n as f64;
        let p = DVec2::splat(0.5) + 0.4 * DVec2::new(a.cos(), a.sin());
        let v = tr.push_vertex(p, 0.1, VertexKind::Input);
        tr.insert_vertex(v).unwrap();
    }
    let mut fan = Fan::default();
    tr.fan_into(centre, &mut fan);
    assert!(fan.closed);
    assert_eq!(fan.triangles.len(), n);
    let ring: Vec<u32> = fan
        .triangles
        .iter()
        .map(|&t| {
            let v = tr.triangle(t).v;
            let i = v.iter().position(|&x| x == centre).unwrap();
            v[ccw(i)]
        })
        .collect();
    let domain = tr.domain(fan.triangles[0]);
    let new: Vec<NewTriangle> = (1..n - 1)
        .map(|j| NewTriangle {
            v: [ring[0], ring[j], ring[j + 1]],
            domain,
        })
        .collect();
    let before = tr.live_triangles().count();
    let mut expected = triangle_set(&tr);
    tr.replace_region(&fan.triangles, &new, &[]);
    tr.set_kind(centre, VertexKind::Removed);
    tr.verify_topology().unwrap();
    assert_eq!(tr.live_triangles().count(), before - 2);
    // The table's triangles: the old ones outside the wheel, and the new.
    expected.retain(|t| !t.contains(&centre));
    for t in &new {
        let mut v = t.v;
        v.sort_unstable();
        expected.push(v);
    }
    expected.sort_unstable();
    assert_eq!(triangle_set(&tr), expected);
    // Every new triangle is linked to a new one or to the triangle outside
    // across each side, never left on the boundary (the wheel is inside the
    // rectangle).
    let on_ring = |v: u32| ring.contains(&v);
    for t in tr.live_triangles() {
        if tr.triangle(t).v.iter().all(|&v| on_ring(v)) {
            assert!(tr.triangle(t).n.iter().all(|&nb| nb != NO_NEIGHBOR));
        }
    }
    assert_eq!(tr.vertex_triangle[centre as usize], NO_NEIGHBOR);
}
