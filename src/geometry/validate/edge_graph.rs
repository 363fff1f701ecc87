//! Rule group 6: the global edge graph, in which every geometric edge
//! appears once with its left and right domains, and the shared-edge rules.

use crate::geometry::{
    EdgeKind, EdgeUse, Geometry, GeometryError, GraphEdge, ValidDomain, ValidRing,
};
use std::collections::HashMap;

/// Rule group 6: the global edge graph and the shared-edge rules.
pub(super) fn build_edge_graph(
    g: &Geometry,
    reversed: &[bool],
    ring_start: &[usize],
) -> Result<(Vec<GraphEdge>, Vec<ValidDomain>), GeometryError> {
    let mut edges: Vec<GraphEdge> = Vec::new();
    let mut by_pair: HashMap<(u32, u32), u32> = HashMap::new();
    let mut domains = Vec::with_capacity(g.domains.len());
    for (d, domain) in g.domains.iter().enumerate() {
        let mut valid_rings = Vec::with_capacity(domain.rings.len());
        for (r, ring) in domain.rings.iter().enumerate() {
            let is_reversed = reversed[ring_start[d] + r];
            let n = ring.points.len();
            let mut points = ring.points.clone();
            if is_reversed {
                points.reverse();
            }
            let mut ring_edges = Vec::with_capacity(n);
            for j in 0..n {
                let (a, b) = (points[j], points[(j + 1) % n]);
                // Canonical edge j is input edge k, run backwards when reversed:
                // canonical point j is input point n-1-j.
                let k = if is_reversed { (2 * n - 2 - j) % n } else { j };
                let curved = ring.curved.get(k).copied().unwrap_or(false);
                let key = (a.min(b), a.max(b));
                let index = *by_pair.entry(key).or_insert_with(|| {
                    edges.push(GraphEdge {
                        a,
                        b,
                        left_domain: None,
                        right_domain: None,
                        curved,
                        kind: EdgeKind::Ring,
                        uses: Vec::new(),
                    });
                    (edges.len() - 1) as u32
                });
                let edge = &mut edges[index as usize];
                let forward = edge.a == a;
                edge.uses.push(EdgeUse {
                    domain: domain.id,
                    ring: r as u32,
                    edge: k as u32,
                    forward,
                });
                let side = if forward {
                    &mut edge.left_domain
                } else {
                    &mut edge.right_domain
                };
                if side.is_none() {
                    *side = Some(domain.id);
                }
                ring_edges.push((index, forward));
            }
            valid_rings.push(ValidRing {
                input_ring: r as u32,
                reversed: is_reversed,
                points,
                edges: ring_edges,
            });
        }
        domains.push(ValidDomain {
            id: domain.id,
            rings: valid_rings,
        });
    }
    let curved_flag = |u: &EdgeUse| {
        let d = g.domains.iter().find(|d| d.id == u.domain);
        d.and_then(|d| {
            d.rings[u.ring as usize]
                .curved
                .get(u.edge as usize)
                .copied()
        })
        .unwrap_or(false)
    };
    for edge in &edges {
        let (a, b) = (edge.a, edge.b);
        if edge.uses.len() > 2 {
            return Err(GeometryError::EdgeUsedTooOften {
                a,
                b,
                uses: edge.uses.len(),
            });
        }
        if let [first, second] = edge.uses[..] {
            if first.forward == second.forward {
                return Err(GeometryError::EdgeSameDirection {
                    a,
                    b,
                    domain_a: first.domain,
                    ring_a: first.ring as usize,
                    edge_a: first.edge as usize,
                    domain_b: second.domain,
                    ring_b: second.ring as usize,
                    edge_b: second.edge as usize,
                });
            }
            if first.domain == second.domain {
                return Err(GeometryError::EdgeSameDomainBothSides {
                    a,
                    b,
                    domain: first.domain,
                    ring_a: first.ring as usize,
                    ring_b: second.ring as usize,
                });
            }
            let (curved_first, curved_second) = (curved_flag(&first), curved_flag(&second));
            if curved_first != curved_second {
                let (c, s) = if curved_first {
                    (first, second)
                } else {
                    (second, first)
                };
                return Err(GeometryError::CurvedMismatch {
                    a,
                    b,
                    curved_domain: c.domain,
                    curved_ring: c.ring as usize,
                    curved_edge: c.edge as usize,
                    straight_domain: s.domain,
                    straight_ring: s.ring as usize,
                    straight_edge: s.edge as usize,
                });
            }
        }
    }
    for (line, points) in g.embedded.lines.iter().enumerate() {
        for (segment, pair) in points.windows(2).enumerate() {
            edges.push(GraphEdge {
                a: pair[0],
                b: pair[1],
                left_domain: None,
                right_domain: None,
                curved: false,
                kind: EdgeKind::Embedded {
                    line: line as u32,
                    segment: segment as u32,
                },
                uses: Vec::new(),
            });
        }
    }
    Ok((edges, domains))
}
