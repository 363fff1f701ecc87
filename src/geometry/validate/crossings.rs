//! Rule group 3b: one sweep over every ring edge and embedded segment for
//! crossings and touchings, by exact orient2d.

use super::exact::Checker;
use super::sweep::overlapping_boxes;
use super::{RingInfo, Segment, Source};
use crate::geometry::{GeometryError, Meeting};
use glam::DVec2;
use std::ops::ControlFlow;

/// Rule group 3b: one sweep over all segments ([`overlapping_boxes`]): a
/// segment is compared only with the segments whose boxes meet its box.
/// Work is bounded by the square of the segment count, and is near-linear
/// for rings whose edges are short against the ring, whichever way the
/// rings run.
pub(super) fn check_crossings(
    checker: &Checker,
    rings: &[RingInfo],
    lines: &[Vec<u32>],
) -> Result<(), GeometryError> {
    let mut segments = Vec::new();
    let mut push = |p: u32, q: u32, source: Source| {
        let (a, b) = (checker.at(p), checker.at(q));
        segments.push(Segment {
            p,
            q,
            source,
            min: a.min(b),
            max: a.max(b),
        });
    };
    for (r, info) in rings.iter().enumerate() {
        let n = info.points.len();
        for k in 0..n {
            push(
                info.points[k],
                info.points[(k + 1) % n],
                Source::Ring { ring: r, edge: k },
            );
        }
    }
    for (line, points) in lines.iter().enumerate() {
        for (segment, pair) in points.windows(2).enumerate() {
            push(pair[0], pair[1], Source::Line { line, segment });
        }
    }
    let boxes: Vec<(DVec2, DVec2)> = segments.iter().map(|s| (s.min, s.max)).collect();
    match overlapping_boxes(&boxes, |a, b| {
        let (other, current) = (&segments[a], &segments[b]);
        if checker.segments_conflict(other, current) {
            ControlFlow::Break(crossing_error(
                rings,
                other.source,
                current.source,
                checker.meeting(other, current),
            ))
        } else {
            ControlFlow::Continue(())
        }
    }) {
        ControlFlow::Break(error) => Err(error),
        ControlFlow::Continue(()) => Ok(()),
    }
}

pub(super) fn crossing_error(
    rings: &[RingInfo],
    a: Source,
    b: Source,
    meeting: Meeting,
) -> GeometryError {
    match (a, b) {
        (Source::Ring { ring: ra, edge: ea }, Source::Ring { ring: rb, edge: eb }) => {
            if ra == rb {
                let info = &rings[ra];
                GeometryError::RingSelfIntersection {
                    meeting,
                    domain: info.domain,
                    ring: info.ring,
                    first_edge: ea.min(eb),
                    second_edge: ea.max(eb),
                }
            } else {
                let ((ra, ea), (rb, eb)) = if ra < rb {
                    ((ra, ea), (rb, eb))
                } else {
                    ((rb, eb), (ra, ea))
                };
                GeometryError::RingsIntersect {
                    meeting,
                    domain_a: rings[ra].domain,
                    ring_a: rings[ra].ring,
                    edge_a: ea,
                    domain_b: rings[rb].domain,
                    ring_b: rings[rb].ring,
                    edge_b: eb,
                }
            }
        }
        (Source::Ring { ring, edge }, Source::Line { line, segment })
        | (Source::Line { line, segment }, Source::Ring { ring, edge }) => {
            GeometryError::EmbeddedLineCrossesRing {
                meeting,
                line,
                segment,
                domain: rings[ring].domain,
                ring: rings[ring].ring,
                edge,
            }
        }
        (
            Source::Line {
                line: la,
                segment: sa,
            },
            Source::Line {
                line: lb,
                segment: sb,
            },
        ) => {
            let ((la, sa), (lb, sb)) = if (la, sa) <= (lb, sb) {
                ((la, sa), (lb, sb))
            } else {
                ((lb, sb), (la, sa))
            };
            GeometryError::EmbeddedLinesCross {
                meeting,
                line_a: la,
                segment_a: sa,
                line_b: lb,
                segment_b: sb,
            }
        }
    }
}
