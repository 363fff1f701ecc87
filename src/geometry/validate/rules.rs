//! Rule groups 1 (structure), 2 (point values, coincident points), 4b
//! (rings meeting at a shared point), 5 (outer and inner rings, domains in
//! domains) and 7 (embedded features inside a domain).

use super::exact::{box_within, Checker};
use super::{CcwRing, RingInfo, Side};
use crate::geometry::{Geometry, GeometryError};
use glam::DVec2;
use std::collections::HashMap;

/// An embedded line refers to existing points and has at least two of them.
pub(in crate::geometry) fn check_embedded_line_shape(
    line: usize,
    points: &[u32],
    point_count: usize,
) -> Result<(), GeometryError> {
    if let Some((position, &index)) = points
        .iter()
        .enumerate()
        .find(|(_, &i)| i as usize >= point_count)
    {
        return Err(GeometryError::EmbeddedLinePointOutOfRange {
            line,
            position,
            index,
            point_count,
        });
    }
    if points.len() < 2 {
        return Err(GeometryError::EmbeddedLineTooShort {
            line,
            points: points.len(),
        });
    }
    Ok(())
}

/// Rule group 1: structure and indices.
pub(super) fn check_structure(g: &Geometry) -> Result<(), GeometryError> {
    let point_count = g.points.len();
    if g.domains.is_empty() {
        return Err(GeometryError::NoDomains);
    }
    let mut seen_ids: HashMap<i32, ()> = HashMap::new();
    let mut first_position: HashMap<u32, usize> = HashMap::new();
    for domain in &g.domains {
        let id = domain.id;
        if id <= 0 {
            return Err(GeometryError::InvalidDomainId { id });
        }
        if seen_ids.insert(id, ()).is_some() {
            return Err(GeometryError::DuplicateDomainId { id });
        }
        if domain.rings.is_empty() {
            return Err(GeometryError::DomainWithoutRings { domain: id });
        }
        for (ring, r) in domain.rings.iter().enumerate() {
            if let Some((position, &index)) = r
                .points
                .iter()
                .enumerate()
                .find(|(_, &i)| i as usize >= point_count)
            {
                return Err(GeometryError::RingPointOutOfRange {
                    domain: id,
                    ring,
                    position,
                    index,
                    point_count,
                });
            }
            if r.points.len() < 3 {
                return Err(GeometryError::RingTooShort {
                    domain: id,
                    ring,
                    points: r.points.len(),
                });
            }
            if !r.curved.is_empty() && r.curved.len() != r.points.len() {
                return Err(GeometryError::CurvedFlagCount {
                    domain: id,
                    ring,
                    flags: r.curved.len(),
                    edges: r.points.len(),
                });
            }
            first_position.clear();
            for (position, &index) in r.points.iter().enumerate() {
                if let Some(&first) = first_position.get(&index) {
                    return Err(GeometryError::RepeatedRingPoint {
                        domain: id,
                        ring,
                        index,
                        first,
                        second: position,
                    });
                }
                first_position.insert(index, position);
            }
        }
    }
    for (position, &index) in g.embedded.points.iter().enumerate() {
        if index as usize >= point_count {
            return Err(GeometryError::EmbeddedPointOutOfRange {
                position,
                index,
                point_count,
            });
        }
    }
    for (line, points) in g.embedded.lines.iter().enumerate() {
        check_embedded_line_shape(line, points, point_count)?;
        first_position.clear();
        for (position, &index) in points.iter().enumerate() {
            if let Some(&first) = first_position.get(&index) {
                return Err(GeometryError::RepeatedLinePoint {
                    line,
                    index,
                    first,
                    second: position,
                });
            }
            first_position.insert(index, position);
        }
    }
    Ok(())
}

/// Rule group 2a: every point (used or not) has finite coordinates and a
/// positive finite spacing.
pub(super) fn check_point_values(g: &Geometry) -> Result<(), GeometryError> {
    for (i, p) in g.points.iter().enumerate() {
        let point = i as u32;
        if !p.x.is_finite() || !p.y.is_finite() {
            return Err(GeometryError::NonFiniteCoordinate {
                point,
                x: p.x,
                y: p.y,
            });
        }
        if !(p.spacing > 0.0 && p.spacing.is_finite()) {
            return Err(GeometryError::InvalidSpacing {
                point,
                spacing: p.spacing,
            });
        }
    }
    Ok(())
}

/// The first two used points (lowest indices first) at the same place by
/// `at`, with that place; -0.0 and 0.0 are the same place.
pub(super) fn first_coincident_pair(
    used: &[bool],
    at: impl Fn(u32) -> DVec2,
) -> Option<(u32, u32, DVec2)> {
    // `+ 0.0` turns -0.0 into 0.0, so that total_cmp sorts equal places together.
    let key = |i: u32| {
        let p = at(i);
        (p.x + 0.0, p.y + 0.0)
    };
    let mut order: Vec<u32> = (0..used.len() as u32)
        .filter(|&i| used[i as usize])
        .collect();
    order.sort_by(|&a, &b| {
        let (ka, kb) = (key(a), key(b));
        ka.0.total_cmp(&kb.0)
            .then(ka.1.total_cmp(&kb.1))
            .then(a.cmp(&b))
    });
    order.windows(2).find_map(|pair| {
        let (ka, kb) = (key(pair[0]), key(pair[1]));
        (ka == kb).then(|| {
            (
                pair[0].min(pair[1]),
                pair[0].max(pair[1]),
                DVec2::new(ka.0, ka.1),
            )
        })
    })
}

/// Rule group 2b: no two used point indices at the same place.
pub(super) fn check_coincident(g: &Geometry, used: &[bool]) -> Result<(), GeometryError> {
    let at = |i: u32| {
        let p = &g.points[i as usize];
        DVec2::new(p.x, p.y)
    };
    match first_coincident_pair(&used[..g.points.len().min(used.len())], at) {
        Some((first, second, p)) => Err(GeometryError::CoincidentPoints {
            first,
            second,
            x: p.x,
            y: p.y,
        }),
        None => Ok(()),
    }
}

/// Rule group 4b: rings meeting at a shared point touch there but do not cross.
pub(super) fn check_shared_points(
    checker: &Checker,
    rings: &[RingInfo],
    ccw: &[bool],
) -> Result<(), GeometryError> {
    // (point, ring, inside wedge start, inside wedge end)
    let mut corners: Vec<(u32, usize, u32, u32)> = Vec::new();
    for (r, info) in rings.iter().enumerate() {
        let n = info.points.len();
        for k in 0..n {
            let prev = info.points[(k + n - 1) % n];
            let next = info.points[(k + 1) % n];
            let wedge = if ccw[r] { (next, prev) } else { (prev, next) };
            corners.push((info.points[k], r, wedge.0, wedge.1));
        }
    }
    corners.sort_unstable_by_key(|c| (c.0, c.1));
    for group in corners.chunk_by(|a, b| a.0 == b.0) {
        for (i, a) in group.iter().enumerate() {
            for b in &group[i + 1..] {
                if !checker.wedges_laminar(a.0, (a.2, a.3), (b.2, b.3)) {
                    return Err(GeometryError::RingsCrossAtPoint {
                        domain_a: rings[a.1].domain,
                        ring_a: rings[a.1].ring,
                        domain_b: rings[b.1].domain,
                        ring_b: rings[b.1].ring,
                        point: a.0,
                    });
                }
            }
        }
    }
    Ok(())
}

/// Rule group 5a: no two domains have the same outer ring.
pub(super) fn check_identical_outer_rings(
    checker: &Checker,
    g: &Geometry,
    rings: &[RingInfo],
    ring_start: &[usize],
    ccw_rings: &[CcwRing],
) -> Result<(), GeometryError> {
    for a in 0..g.domains.len() {
        let outer_a = &ccw_rings[ring_start[a]];
        for b in a + 1..g.domains.len() {
            let outer_b = &ccw_rings[ring_start[b]];
            if outer_a.min == outer_b.min
                && outer_a.max == outer_b.max
                && outer_a.points.len() == outer_b.points.len()
                && checker.ring_side(rings[ring_start[b]].points, outer_a) == Side::Identical
            {
                return Err(GeometryError::IdenticalOuterRings {
                    first: g.domains[a].id,
                    second: g.domains[b].id,
                });
            }
        }
    }
    Ok(())
}

/// Rule group 5b: inner rings lie inside their outer ring and not inside
/// each other.
pub(super) fn check_inner_rings(
    checker: &Checker,
    g: &Geometry,
    rings: &[RingInfo],
    ring_start: &[usize],
    ccw_rings: &[CcwRing],
) -> Result<(), GeometryError> {
    for (d, domain) in g.domains.iter().enumerate() {
        let first = ring_start[d];
        let count = domain.rings.len();
        let outer = &ccw_rings[first];
        for h in 1..count {
            if checker.ring_side(rings[first + h].points, outer) != Side::Inside {
                return Err(GeometryError::InnerRingOutside {
                    domain: domain.id,
                    ring: h,
                });
            }
        }
        for i in 1..count {
            for j in i + 1..count {
                let (ri, rj) = (&ccw_rings[first + i], &ccw_rings[first + j]);
                if box_within(rj.min, rj.max, ri.min, ri.max)
                    && checker.ring_side(rings[first + j].points, ri) != Side::Outside
                {
                    return Err(GeometryError::NestedInnerRings {
                        domain: domain.id,
                        outer: i,
                        inner: j,
                    });
                }
                if box_within(ri.min, ri.max, rj.min, rj.max)
                    && checker.ring_side(rings[first + i].points, rj) != Side::Outside
                {
                    return Err(GeometryError::NestedInnerRings {
                        domain: domain.id,
                        outer: j,
                        inner: i,
                    });
                }
            }
        }
    }
    Ok(())
}

/// Rule group 5c: no domain's outer ring lies in another domain's region
/// (inside its outer ring and not inside one of its holes). Rings do not
/// cross (checked before), so one ring lies wholly on one side of another.
pub(super) fn check_domains_inside_domains(
    checker: &Checker,
    g: &Geometry,
    rings: &[RingInfo],
    ring_start: &[usize],
    ccw_rings: &[CcwRing],
) -> Result<(), GeometryError> {
    for (a, domain_a) in g.domains.iter().enumerate() {
        let outer_a = &ccw_rings[ring_start[a]];
        for (b, domain_b) in g.domains.iter().enumerate() {
            if a == b {
                continue;
            }
            let outer_b = &ccw_rings[ring_start[b]];
            if !box_within(outer_b.min, outer_b.max, outer_a.min, outer_a.max) {
                continue;
            }
            let ring_b = rings[ring_start[b]].points;
            if checker.ring_side(ring_b, outer_a) != Side::Inside {
                continue;
            }
            let in_a_hole = (1..domain_a.rings.len())
                .any(|h| checker.ring_side(ring_b, &ccw_rings[ring_start[a] + h]) != Side::Outside);
            if !in_a_hole {
                return Err(GeometryError::DomainInsideDomain {
                    inner: domain_b.id,
                    outer: domain_a.id,
                });
            }
        }
    }
    Ok(())
}

/// How an embedded feature is probed against the domains.
#[derive(Clone, Copy)]
pub(super) enum Probe {
    /// A point that is not a ring point.
    Point(u32),
    /// The open segment u -> v between two ring points (it crosses no ring,
    /// so its direction at u tells which face it runs through).
    Direction(u32, u32),
}

pub(super) fn strictly_in_some_domain(
    checker: &Checker,
    g: &Geometry,
    ring_start: &[usize],
    ccw_rings: &[CcwRing],
    probe: Probe,
) -> bool {
    let inside = |ring: &CcwRing| -> Side {
        match probe {
            Probe::Point(p) => checker.point_in_ring(checker.at(p), ring),
            Probe::Direction(u, v) => {
                if ring.position.contains_key(&u) {
                    if checker.cone_inside(u, v, ring) {
                        Side::Inside
                    } else {
                        Side::Outside
                    }
                } else {
                    checker.point_in_ring(checker.at(u), ring)
                }
            }
        }
    };
    g.domains.iter().enumerate().any(|(d, domain)| {
        let first = ring_start[d];
        inside(&ccw_rings[first]) == Side::Inside
            && (1..domain.rings.len()).all(|h| inside(&ccw_rings[first + h]) == Side::Outside)
    })
}

/// Rule group 7: embedded points and lines lie strictly inside some domain.
pub(super) fn check_embedded_inside(
    checker: &Checker,
    g: &Geometry,
    ring_start: &[usize],
    ccw_rings: &[CcwRing],
    is_ring_point: &[bool],
) -> Result<(), GeometryError> {
    let in_domain = |probe| strictly_in_some_domain(checker, g, ring_start, ccw_rings, probe);
    for (position, &point) in g.embedded.points.iter().enumerate() {
        if !is_ring_point[point as usize] && !in_domain(Probe::Point(point)) {
            return Err(GeometryError::EmbeddedPointOutside { position, point });
        }
    }
    for (line, points) in g.embedded.lines.iter().enumerate() {
        // Segments cross no ring (checked before), so the vertices of a run
        // between ring points all lie in one face: testing the first vertex of
        // each run keeps long lines in large domains from costing
        // (line length x ring size).
        for (position, &point) in points.iter().enumerate() {
            let run_start = position == 0 || is_ring_point[points[position - 1] as usize];
            if run_start && !is_ring_point[point as usize] && !in_domain(Probe::Point(point)) {
                return Err(GeometryError::EmbeddedLineOutside {
                    line,
                    position,
                    point,
                });
            }
        }
        for (position, pair) in points.windows(2).enumerate() {
            let (u, v) = (pair[0], pair[1]);
            if is_ring_point[u as usize]
                && is_ring_point[v as usize]
                && !in_domain(Probe::Direction(u, v))
            {
                return Err(GeometryError::EmbeddedLineOutside {
                    line,
                    position,
                    point: u,
                });
            }
        }
    }
    Ok(())
}
