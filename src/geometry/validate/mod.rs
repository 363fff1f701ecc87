//! Validation: every rule of the geometry format, checked exactly, then the
//! normalised form ([`ValidGeometry`]) with its global edge graph.
//!
//! The checks run in this order, so that a later check may rely on the
//! earlier ones (the first broken rule is the one reported):
//!
//! 1. structure: domains, ids, ring lengths, point indices, curved flags,
//!    repeated indices, embedded lines;
//! 2. point values (every point, used or not); then the repairs of the
//!    topology users draw (`repair`: points on edges split them, embedded
//!    lines crossing lines or ring edges get a node there, pieces of lines
//!    outside every domain are dropped), after which structure is checked
//!    again and every later rule sees the repaired geometry; then
//!    coincident used points;
//! 3. ring area, then one sweep over all ring edges and embedded segments
//!    for crossings and touchings (exact `orient2d`);
//! 4. ring orientation, then rings that meet at a shared point must not
//!    cross there (their inside wedges must nest or be disjoint);
//! 5. no two identical outer rings; inner rings inside their outer ring and
//!    not nested;
//! 6. the edge graph, with the shared-edge rules (use count, direction,
//!    same domain on both sides, curved flags), then no domain inside another
//!    domain's region (an overlap along a shared edge is reported by the
//!    edge-direction rule, which names the edge);
//! 7. embedded features strictly inside some domain.
//!
//! Every geometric decision is taken by exact predicates on input
//! coordinates (no epsilon), so the result does not depend on rounding and
//! is the same on every run; the one computed point is a crossing node of
//! the repairs, which the rules then check like any input point. The predicates
//! see the coordinates times a power of two that brings them to order one
//! (`exact::Checker`): exact, and safe from overflow and underflow at any
//! scale of the input.

//!
//! The rules live in their own files by concern: `exact` (the exact
//! geometric helpers every rule uses), `repair` (the repairs), `sweep` (the
//! box sweep the repairs and the crossing rule share), `rules` (rule groups
//! 1, 2, 4b, 5 and 7), `crossings` (rule group 3b) and `edge_graph` (rule
//! group 6, the global edge graph).

mod crossings;
mod edge_graph;
mod exact;
mod repair;
mod rules;
mod sweep;

pub(in crate::geometry) use rules::check_embedded_line_shape;

use super::{CrossingPlace, Geometry, GeometryError, ValidGeometry};
use crate::predicates::{unit_scale, LocalFrame, Orientation};
use crossings::check_crossings;
use edge_graph::build_edge_graph;
use exact::{bounding_box, ring_is_ccw, Checker};
use glam::DVec2;
use repair::Repairs;
use rules::{
    check_coincident, check_domains_inside_domains, check_embedded_inside,
    check_identical_outer_rings, check_inner_rings, check_point_values, check_shared_points,
    check_structure,
};
use std::collections::HashMap;

/// One ring of the input, with what validation learns about it.
struct RingInfo<'a> {
    /// Position of the domain in `Geometry::domains`.
    domain_index: usize,
    /// Domain id.
    domain: i32,
    /// Ring position within the domain.
    ring: usize,
    /// Point indices as given.
    points: &'a [u32],
    /// Bounding box.
    min: DVec2,
    max: DVec2,
}

/// A ring in counter-clockwise order with the position of each point, for
/// point-in-ring and cone tests.
struct CcwRing {
    points: Vec<u32>,
    position: HashMap<u32, usize>,
    min: DVec2,
    max: DVec2,
}

/// Where something lies with respect to a ring.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Side {
    Inside,
    Outside,
    /// Exactly on the ring (only for points).
    On,
    /// The same cycle of point indices (only for rings).
    Identical,
}

/// Where a segment comes from, for error messages.
#[derive(Debug, Clone, Copy)]
enum Source {
    /// Edge `edge` (as given) of ring `ring` (index into the ring list).
    Ring { ring: usize, edge: usize },
    /// Segment `segment` of embedded line `line`.
    Line { line: usize, segment: usize },
}

/// One straight segment for the crossing sweep.
struct Segment {
    p: u32,
    q: u32,
    source: Source,
    min: DVec2,
    max: DVec2,
}

pub(crate) fn validate(g: &Geometry) -> Result<ValidGeometry, GeometryError> {
    check_structure(g)?;
    check_point_values(g)?;
    g.caller_fields.check()?;
    let (repaired, repairs) = repair::repair(g)?;
    let mut valid = match repaired {
        None => validate_checked(g, repairs)?,
        Some(repaired) => {
            check_structure(&repaired)?;
            let mut valid = validate_checked(&repaired, repairs)?;
            valid.repaired = Some(repaired);
            valid
        }
    };
    valid.caller_fields = g.caller_fields.clone();
    Ok(valid)
}

/// [`validate`] without the repairs.
pub(crate) fn validate_as_given(g: &Geometry) -> Result<ValidGeometry, GeometryError> {
    check_structure(g)?;
    check_point_values(g)?;
    validate_checked(g, Repairs::default())
}

/// [`validate`] on a geometry whose structure and point values passed.
fn validate_checked(g: &Geometry, repairs: Repairs) -> Result<ValidGeometry, GeometryError> {
    let mut used = vec![false; g.points.len()];
    let mut is_ring_point = vec![false; g.points.len()];
    for domain in &g.domains {
        for ring in &domain.rings {
            for &i in &ring.points {
                used[i as usize] = true;
                is_ring_point[i as usize] = true;
            }
        }
    }
    for &i in g
        .embedded
        .points
        .iter()
        .chain(g.embedded.lines.iter().flatten())
    {
        used[i as usize] = true;
    }
    check_coincident(g, &used)?;

    let largest = g
        .points
        .iter()
        .zip(&used)
        .filter(|(_, &u)| u)
        .fold(0.0f64, |m, (p, _)| m.max(p.x.abs()).max(p.y.abs()));
    let checker = Checker {
        geometry: g,
        scale: unit_scale(largest),
        frame: None,
    };
    let mut rings = Vec::new();
    let mut ring_start = Vec::with_capacity(g.domains.len());
    for (domain_index, domain) in g.domains.iter().enumerate() {
        ring_start.push(rings.len());
        for (ring, r) in domain.rings.iter().enumerate() {
            let (min, max) = bounding_box(&checker, &r.points);
            rings.push(RingInfo {
                domain_index,
                domain: domain.id,
                ring,
                points: &r.points,
                min,
                max,
            });
        }
    }
    for info in &rings {
        // Points are at distinct places, so points[0] != points[1]; the ring
        // has an area unless every point is on their line.
        let (p0, p1) = (info.points[0], info.points[1]);
        if info.points[2..]
            .iter()
            .all(|&p| checker.orient(p0, p1, p) == Orientation::Collinear)
        {
            return Err(GeometryError::ZeroAreaRing {
                domain: info.domain,
                ring: info.ring,
            });
        }
    }
    check_crossings(&checker, &rings, &g.embedded.lines)?;

    let ccw: Vec<bool> = rings
        .iter()
        .map(|info| ring_is_ccw(&checker, info.points))
        .collect();
    check_shared_points(&checker, &rings, &ccw)?;

    let ccw_rings: Vec<CcwRing> = rings
        .iter()
        .zip(&ccw)
        .map(|(info, &is_ccw)| {
            let mut points = info.points.to_vec();
            if !is_ccw {
                points.reverse();
            }
            let position = points.iter().enumerate().map(|(k, &p)| (p, k)).collect();
            CcwRing {
                points,
                position,
                min: info.min,
                max: info.max,
            }
        })
        .collect();
    check_identical_outer_rings(&checker, g, &rings, &ring_start, &ccw_rings)?;
    check_inner_rings(&checker, g, &rings, &ring_start, &ccw_rings)?;

    // Canonical form: outer counter-clockwise, inner clockwise.
    let reversed: Vec<bool> = rings
        .iter()
        .zip(&ccw)
        .map(|(info, &is_ccw)| (info.ring == 0) != is_ccw)
        .collect();
    debug_assert!(rings
        .iter()
        .enumerate()
        .all(|(r, info)| ring_start[info.domain_index] + info.ring == r));
    let (edges, domains) = build_edge_graph(g, &reversed, &ring_start)?;
    check_domains_inside_domains(&checker, g, &rings, &ring_start, &ccw_rings)?;

    check_embedded_inside(&checker, g, &ring_start, &ccw_rings, &is_ring_point)?;

    let mut min = [f64::INFINITY; 2];
    let mut max = [f64::NEG_INFINITY; 2];
    for (p, _) in g.points.iter().zip(&used).filter(|(_, &u)| u) {
        min = [min[0].min(p.x), min[1].min(p.y)];
        max = [max[0].max(p.x), max[1].max(p.y)];
    }
    check_resolution(
        g,
        &used,
        &rings,
        checker.scale,
        LocalFrame::centred(min, max),
        (&ring_start, &ccw_rings, &is_ring_point),
    )?;
    let curved_edges = g
        .domains
        .iter()
        .flat_map(|d| &d.rings)
        .map(|r| r.curved.iter().filter(|&&c| c).count())
        .sum();
    let segmentation = super::segments::segment(&edges, g.points.len());
    Ok(ValidGeometry {
        points: g.points.clone(),
        line_splits: repairs.line_splits,
        ring_splits: repairs.ring_splits,
        crossings: repairs.crossings,
        clipped_pieces: repairs.clipped_pieces,
        repaired: None,
        segmentation,
        edges,
        domains,
        embedded_points: g.embedded.points.clone(),
        curved_edges,
        min,
        max,
        caller_fields: Default::default(),
    })
}

/// The resolution check: the geometry, valid in its own coordinates, must
/// stay valid in the frame the mesher works in (`frame`, whose coordinates
/// are rounded to a grid of 2^-48 of the bounding box): no two used points
/// at one place, no flat ring, no crossing or touching, every ring turning
/// the same way, every embedded point still strictly inside a domain (a
/// well a fraction of a grid step from an edge may land on it, or across
/// it, and be lost with the exterior). A rule that breaks only there is
/// reported as [`GeometryError::BelowResolution`], naming the points
/// involved.
fn check_resolution(
    g: &Geometry,
    used: &[bool],
    rings: &[RingInfo],
    exact_scale: f64,
    frame: LocalFrame,
    (ring_start, ccw_rings, is_ring_point): (&[usize], &[CcwRing], &[bool]),
) -> Result<(), GeometryError> {
    let checker = Checker {
        geometry: g,
        scale: 1.0,
        frame: Some(frame),
    };
    let below =
        |points: Vec<u32>, detail: String| GeometryError::BelowResolution { points, detail };
    if let Some((a, b, _)) = rules::first_coincident_pair(used, |i| checker.at(i)) {
        return Err(below(vec![a, b], format!("points {a} and {b} coincide")));
    }
    for info in rings {
        let (p0, p1) = (info.points[0], info.points[1]);
        if info.points[2..]
            .iter()
            .all(|&p| checker.orient(p0, p1, p) == Orientation::Collinear)
        {
            return Err(below(
                info.points.to_vec(),
                format!(
                    "domain {}, ring {} has no area (all its points lie on one line)",
                    info.domain, info.ring
                ),
            ));
        }
    }
    if let Err(error) = check_crossings(&checker, rings, &g.embedded.lines) {
        let points = crossing_points(&error, rings, &g.embedded.lines);
        return Err(below(points, error.to_string()));
    }
    for info in rings {
        let exact = Checker {
            geometry: g,
            scale: exact_scale,
            frame: None,
        };
        if ring_is_ccw(&checker, info.points) != ring_is_ccw(&exact, info.points) {
            return Err(below(
                info.points.to_vec(),
                format!(
                    "domain {}, ring {} turns the other way",
                    info.domain, info.ring
                ),
            ));
        }
    }
    // The same rings with their boxes in the local frame.
    let local_rings: Vec<CcwRing> = ccw_rings
        .iter()
        .map(|ring| {
            let (mut min, mut max) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
            for &p in &ring.points {
                let q = checker.at(p);
                min = min.min(q);
                max = max.max(q);
            }
            CcwRing {
                points: ring.points.clone(),
                position: ring.position.clone(),
                min,
                max,
            }
        })
        .collect();
    if let Err(error) = check_embedded_inside(&checker, g, ring_start, &local_rings, is_ring_point)
    {
        let points = match error {
            GeometryError::EmbeddedPointOutside { point, .. }
            | GeometryError::EmbeddedLineOutside { point, .. } => vec![point],
            _ => Vec::new(),
        };
        return Err(below(points, format!("{error}, once rounded to the grid")));
    }
    Ok(())
}

/// The end points of the edges a crossing error names.
fn crossing_points(error: &GeometryError, rings: &[RingInfo], lines: &[Vec<u32>]) -> Vec<u32> {
    let ring_edge = |domain: i32, ring: usize, edge: usize| -> Vec<u32> {
        rings
            .iter()
            .find(|info| info.domain == domain && info.ring == ring)
            .map(|info| {
                let n = info.points.len();
                vec![info.points[edge % n], info.points[(edge + 1) % n]]
            })
            .unwrap_or_default()
    };
    let line_segment = |line: usize, segment: usize| -> Vec<u32> {
        lines
            .get(line)
            .and_then(|l| l.get(segment..segment + 2))
            .map(<[u32]>::to_vec)
            .unwrap_or_default()
    };
    let mut points: Vec<u32> = error
        .crossing_places()
        .into_iter()
        .flatten()
        .flat_map(|place| match place {
            CrossingPlace::RingEdge { domain, ring, edge } => ring_edge(domain, ring, edge),
            CrossingPlace::LineSegment { line, segment } => line_segment(line, segment),
        })
        .collect();
    points.sort_unstable();
    points.dedup();
    points
}
