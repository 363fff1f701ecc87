use super::*;
use crate::predicates::{incircle, CircleSide};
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
