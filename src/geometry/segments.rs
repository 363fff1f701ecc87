//! Segmentation of the boundary (III.C): the global edge graph cut into
//! curved segments at special corner points.
//!
//! A special corner point is a point where three or more edges of the graph
//! meet (ring edges and embedded line segments alike). A straight edge is a
//! segment by itself. Consecutive curved edges form one segment, which ends
//! at a special corner point or where a curved edge meets a straight one; a
//! closed chain of curved edges that meets no special corner point is one
//! closed segment. Segmentation works on the graph, where an edge shared by
//! two rings appears once, so both rings see the same segment and get the
//! same boundary points.
//!
//! Every segment has a canonical direction that does not depend on how the
//! rings were given: an open segment starts at the end with the smaller
//! point index, a closed one at its smallest point index, and where that
//! leaves a choice the segment runs towards the smaller neighbour.

use super::GraphEdge;

/// One curved segment of the boundary: a chain of curved graph edges
/// between special corner points (or where curved meets straight), or a
/// closed chain of curved edges.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CurvedSegment {
    /// Data points (input indices) in the segment's direction. A closed
    /// segment lists each point once; its last edge runs from the last point
    /// back to the first.
    pub points: Vec<u32>,
    /// For edge `k` of the segment (`points[k] -> points[k + 1]`, cyclically
    /// for a closed one): the graph edge and whether the segment runs it
    /// forward (from its end `a` to its end `b`).
    pub edges: Vec<(u32, bool)>,
    /// True for a closed segment (periodic curve).
    pub closed: bool,
}

/// The segmentation of a geometry's edge graph.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Segmentation {
    /// The curved segments, ordered by their first point, then their second.
    pub curved: Vec<CurvedSegment>,
    /// Special corner points (input indices, ascending): where three or more
    /// graph edges meet.
    pub special_points: Vec<u32>,
    /// For every graph edge: `(segment, position)` of a curved edge in
    /// [`Segmentation::curved`], `None` for a straight edge.
    pub segment_of_edge: Vec<Option<(u32, u32)>>,
}

/// Cuts the edge graph into segments. `point_count` is the number of input
/// points. Work is linear in the number of edges.
pub fn segment(edges: &[GraphEdge], point_count: usize) -> Segmentation {
    // Incident edges of every point, in graph order.
    let mut incident: Vec<Vec<u32>> = vec![Vec::new(); point_count];
    for (e, edge) in edges.iter().enumerate() {
        incident[edge.a as usize].push(e as u32);
        incident[edge.b as usize].push(e as u32);
    }
    let special_points: Vec<u32> = (0..point_count as u32)
        .filter(|&p| incident[p as usize].len() >= 3)
        .collect();
    let other_end = |e: u32, p: u32| {
        let edge = &edges[e as usize];
        if edge.a == p {
            edge.b
        } else {
            edge.a
        }
    };
    // The curved edge that continues a chain arriving at `p` along `e`, if
    // the chain goes on through `p`.
    let continuation = |e: u32, p: u32| -> Option<u32> {
        let at = &incident[p as usize];
        if at.len() != 2 {
            return None;
        }
        let next = if at[0] == e { at[1] } else { at[0] };
        (next != e && edges[next as usize].curved).then_some(next)
    };

    let mut taken = vec![false; edges.len()];
    let mut curved = Vec::new();
    for (start, edge) in edges.iter().enumerate() {
        if !edge.curved || taken[start] {
            continue;
        }
        // Walk back from `a` to the chain's first end (or around a cycle).
        let start = start as u32;
        let mut first_edge = start;
        let mut first_point = edge.a;
        let mut closed = false;
        for _ in 0..edges.len() {
            match continuation(first_edge, first_point) {
                Some(previous) if previous == start => {
                    closed = true;
                    break;
                }
                Some(previous) => {
                    first_point = other_end(previous, first_point);
                    first_edge = previous;
                }
                None => break,
            }
        }
        // Walk forward from there, collecting the chain.
        let mut points = vec![first_point];
        let mut chain = Vec::new();
        let (mut e, mut p) = (first_edge, first_point);
        for _ in 0..edges.len() {
            taken[e as usize] = true;
            let forward = edges[e as usize].a == p;
            chain.push((e, forward));
            p = other_end(e, p);
            match continuation(e, p) {
                Some(next) if !taken[next as usize] => {
                    points.push(p);
                    e = next;
                }
                _ => {
                    if !closed {
                        points.push(p);
                    }
                    break;
                }
            }
        }
        curved.push(canonical(points, chain, closed));
    }
    curved.sort_by(|x, y| (x.points[0], x.points.get(1)).cmp(&(y.points[0], y.points.get(1))));
    let mut segment_of_edge = vec![None; edges.len()];
    for (s, segment) in curved.iter().enumerate() {
        for (k, &(e, _)) in segment.edges.iter().enumerate() {
            segment_of_edge[e as usize] = Some((s as u32, k as u32));
        }
    }
    Segmentation {
        curved,
        special_points,
        segment_of_edge,
    }
}

/// The chain in its canonical direction (see the module documentation).
fn canonical(points: Vec<u32>, edges: Vec<(u32, bool)>, closed: bool) -> CurvedSegment {
    let reverse = |points: Vec<u32>, edges: Vec<(u32, bool)>| {
        let points: Vec<u32> = points.into_iter().rev().collect();
        let edges: Vec<(u32, bool)> = edges.into_iter().rev().map(|(e, f)| (e, !f)).collect();
        (points, edges)
    };
    if !closed {
        let (first, last) = (points[0], points[points.len() - 1]);
        let backwards = last < first
            || (last == first && points.len() > 2 && points[points.len() - 2] < points[1]);
        let (points, edges) = if backwards {
            reverse(points, edges)
        } else {
            (points, edges)
        };
        return CurvedSegment {
            points,
            edges,
            closed,
        };
    }
    // Closed: rotate to the smallest point, then run towards its smaller
    // neighbour. Edge k runs points[k] -> points[k + 1 (mod n)].
    let n = points.len();
    let at = (0..n).min_by_key(|&k| points[k]).unwrap_or(0);
    let mut points = points;
    let mut edges = edges;
    points.rotate_left(at);
    edges.rotate_left(at);
    if n > 2 && points[n - 1] < points[1] {
        // Reverse the cycle, keeping points[0] first: the edge into point 0
        // becomes the first edge.
        let (p, e) = reverse(points, edges);
        points = p;
        edges = e;
        points.rotate_right(1);
    }
    CurvedSegment {
        points,
        edges,
        closed,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::EdgeKind;

    fn edge(a: u32, b: u32, curved: bool) -> GraphEdge {
        GraphEdge {
            a,
            b,
            left_domain: Some(1),
            right_domain: None,
            curved,
            kind: EdgeKind::Ring,
            uses: Vec::new(),
        }
    }

    /// Checks that the segment's edges join its points in order.
    fn assert_consistent(edges: &[GraphEdge], s: &CurvedSegment) {
        let n = s.points.len();
        let count = if s.closed { n } else { n - 1 };
        assert_eq!(s.edges.len(), count, "{s:?}");
        for (k, &(e, forward)) in s.edges.iter().enumerate() {
            let (p, q) = (s.points[k], s.points[(k + 1) % n]);
            let g = &edges[e as usize];
            let (from, to) = if forward { (g.a, g.b) } else { (g.b, g.a) };
            assert_eq!((from, to), (p, q), "edge {k} of {s:?}");
        }
    }

    #[test]
    fn closed_ring_of_curved_edges_is_one_closed_segment() {
        // 3 -> 1 -> 4 -> 0 -> 2 -> 3, all curved.
        let edges = vec![
            edge(3, 1, true),
            edge(1, 4, true),
            edge(4, 0, true),
            edge(0, 2, true),
            edge(2, 3, true),
        ];
        let s = segment(&edges, 5);
        assert_eq!(s.curved.len(), 1);
        let c = &s.curved[0];
        assert!(c.closed);
        assert_eq!(c.points, vec![0, 2, 3, 1, 4]);
        assert_consistent(&edges, c);
        assert!(s.special_points.is_empty());
        assert!(s.segment_of_edge.iter().all(Option::is_some));
    }

    #[test]
    fn closed_segment_direction_does_not_depend_on_the_ring_direction() {
        let forward = vec![
            edge(0, 1, true),
            edge(1, 2, true),
            edge(2, 3, true),
            edge(3, 0, true),
        ];
        let backward: Vec<GraphEdge> = forward.iter().map(|e| edge(e.b, e.a, true)).collect();
        let a = segment(&forward, 4);
        let b = segment(&backward, 4);
        assert_eq!(a.curved[0].points, b.curved[0].points);
        assert_eq!(a.curved[0].points, vec![0, 1, 2, 3]);
        assert_consistent(&forward, &a.curved[0]);
        assert_consistent(&backward, &b.curved[0]);
    }

    #[test]
    fn straight_edges_cut_curves_and_stand_alone() {
        // Square 0-1-2-3 with 1 -> 2 -> 3 curved through 4: 1-4, 4-2 curved,
        // 2-3 curved, 3-0 and 0-1 straight.
        let edges = vec![
            edge(0, 1, false),
            edge(1, 4, true),
            edge(4, 2, true),
            edge(2, 3, true),
            edge(3, 0, false),
        ];
        let s = segment(&edges, 5);
        assert_eq!(s.curved.len(), 1);
        let c = &s.curved[0];
        assert!(!c.closed);
        assert_eq!(c.points, vec![1, 4, 2, 3]);
        assert_consistent(&edges, c);
        assert_eq!(s.segment_of_edge[0], None);
        assert_eq!(s.segment_of_edge[4], None);
        assert_eq!(s.segment_of_edge[2], Some((0, 1)));
    }

    #[test]
    fn special_corner_points_split_a_curve() {
        // Curve 0-1-2-3-4 (all curved) with a straight edge 2-5 meeting it at
        // 2: two segments, 0-1-2 and 2-3-4; 2 is special.
        let edges = vec![
            edge(0, 1, true),
            edge(1, 2, true),
            edge(2, 3, true),
            edge(3, 4, true),
            edge(2, 5, false),
        ];
        let s = segment(&edges, 6);
        assert_eq!(s.special_points, vec![2]);
        let points: Vec<Vec<u32>> = s.curved.iter().map(|c| c.points.clone()).collect();
        assert_eq!(points, vec![vec![0, 1, 2], vec![2, 3, 4]]);
        for c in &s.curved {
            assert_consistent(&edges, c);
        }
    }

    #[test]
    fn loop_through_a_special_corner_is_an_open_segment() {
        // Cycle 0-1-2-0, all curved, and a straight edge 0-3: the curve starts
        // and ends at the special corner 0.
        let edges = vec![
            edge(0, 1, true),
            edge(1, 2, true),
            edge(2, 0, true),
            edge(0, 3, false),
        ];
        let s = segment(&edges, 4);
        assert_eq!(s.curved.len(), 1);
        let c = &s.curved[0];
        assert!(!c.closed);
        assert_eq!(c.points, vec![0, 1, 2, 0]);
        assert_consistent(&edges, c);
    }
}
