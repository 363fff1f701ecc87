//! The interface passes of the quality guarantee: the segments two
//! domains share, split on both sides where a domain's guarantee needed it.
//!
//! A domain's guarantee (`interior::guarantee`) splits only the domain's
//! own segments; a triangle whose every candidate met an interface segment
//! is left, and the segment noted (`DomainTable::blocked`). Once every
//! domain has its first mesh (round 1, each independent of the others),
//! a pass splits every interface segment that either of its two domains
//! noted, at a point that depends only on the segment (the guarantee's
//! [`split_fraction`]: the midpoint, or the concentric-shell point next to
//! an input point; on a curved segment the point of its B-spline at that
//! fraction of the parameters), in both domains' tables, and runs each
//! such domain's guarantee again (the next round). A segment is split only
//! when both sides take the new node (its triangles stay counter-clockwise
//! in both tables) and its pieces keep [`MIN_SPLIT_OVER_FIELD`] x the
//! field; each interface segment is split once at most (its pieces are not
//! split again). The new round's splits can leave a triangle blocked by a
//! next interface segment: up to [`PASSES`] passes run, each deciding from
//! the round before it, so the work is bounded.
//!
//! Every decision depends on the current round's meshes of the segment's
//! two domains alone, and a domain's next round on its own mesh and the
//! decisions on its interfaces: by induction, a domain's mesh after round
//! r depends only on the domains up to r - 1 interfaces away. A run over a
//! subset of the domains meshes the domains up to [`PASSES`] interfaces
//! away too (those r away for the first [`PASSES`] + 1 - r rounds; their
//! triangles are not output) and finds the same splits, nodes and
//! triangles as the whole-model run, on any number of threads.

use std::collections::{BTreeSet, HashMap};

use crate::boundary::bspline::BSpline;
use crate::boundary::SegmentNode;
use crate::domains::{self, DomainTable, Interfaces};
use crate::error::MeshError;
use crate::interior::guarantee::{
    split_fraction, split_side_at, GuaranteeCounts, MIN_SPLIT_OVER_FIELD,
};
use crate::mesher::Options;
use crate::spacing::{FieldCursor, SpacingField};
use crate::triangulation::NO_VERTEX;
use glam::DVec2;

/// How many interface passes run at most: a round's splits can leave a
/// triangle blocked by another interface segment next to them, which the
/// next pass splits; a subset run meshes the domains up to this many
/// interfaces away (fewer rounds for those further away). At 34 degrees
/// ratio_nested keeps one triangle (26.2 degrees, beside a corner of
/// domain 3) after two passes, blocked by a third segment along the same
/// interface, and none after three.
pub(super) const PASSES: usize = 3;

/// One interface segment to split.
struct Split {
    /// Its ends, boundary-stage ids, lower first.
    ends: [u32; 2],
    /// Its two domains' indices among the tables.
    tables: [usize; 2],
    /// The new node.
    point: DVec2,
    /// Where it lies along the segment from `ends[0]`.
    at: f64,
    /// Its parameter on the segment's curve (NaN on a straight one).
    parameter: f64,
}

/// The interface passes (see the module docs) over `tables`: those at
/// `distance` 0 are the run's domains, in order, and come first; the
/// others are the domains around them, `distance` interfaces away, meshed
/// for the decisions only (a domain at distance r takes part in the first
/// [`PASSES`] + 1 - r rounds). `boundary_vertices` is the boundary stage's
/// vertex count: the new nodes get the shared ids from it on, in the order
/// of the passes and, within one, of their segments. The guarantee's bar is
/// `options.min_angle`. Returns, per run domain, the counts of its later
/// guarantee rounds (`None` when none of its interfaces was split).
pub(super) fn interface_passes(
    tables: &mut [DomainTable],
    distance: &[usize],
    interfaces: &Interfaces,
    boundary_vertices: usize,
    options: &Options,
    field: &SpacingField,
    curves: &[BSpline],
) -> Result<Vec<Option<GuaranteeCounts>>, MeshError> {
    let selected = distance.iter().take_while(|&&d| d == 0).count();
    let mut results: Vec<Option<GuaranteeCounts>> = vec![None; selected];
    let index: HashMap<i32, usize> = tables.iter().enumerate().map(|(k, d)| (d.id, k)).collect();
    let locals: Vec<Vec<u32>> = tables
        .iter()
        .map(|d| d.local_of_global(boundary_vertices))
        .collect();
    let mut cursor = FieldCursor::new(field);
    let mut done: BTreeSet<[u32; 2]> = BTreeSet::new();
    let mut next_id = boundary_vertices;
    for pass in 1..=PASSES {
        // The tables with a mesh of this round, and those that get the next.
        let alive = |k: usize| distance[k] + pass <= PASSES + 1;
        let next = |k: usize| distance[k] + pass <= PASSES;
        // The interface segments (not split yet) that a table noted, with
        // both domains meshed this round and one of them meshed next.
        let wanted: BTreeSet<[u32; 2]> = (0..tables.len())
            .filter(|&k| alive(k))
            .flat_map(|k| tables[k].blocked.iter().copied())
            .filter(|ends| {
                !done.contains(ends)
                    && interfaces.get(&(ends[0], ends[1])).is_some_and(|i| {
                        let sides = i.domains.map(|d| index.get(&d).copied());
                        sides.iter().all(|s| s.is_some_and(alive))
                            && sides.iter().any(|s| s.is_some_and(next))
                    })
            })
            .collect();
        let splits = decide(
            tables,
            &locals,
            &index,
            interfaces,
            &wanted,
            &mut cursor,
            curves,
        );
        if splits.is_empty() {
            break;
        }
        // Into both tables, in the order of the segments (both sides of a
        // segment took its node on this round's tables; a table that no
        // longer does after its earlier splits is an error, never a
        // one-sided split).
        let mut split_any = vec![false; tables.len()];
        let first_new: Vec<u32> = tables.iter().map(|d| d.tri.vertex_count() as u32).collect();
        for split in &splits {
            done.insert(split.ends);
            let shared = u32::try_from(next_id).map_err(|_| MeshError::Internal {
                stage: "interface pass",
                detail: "too many vertices".into(),
            })?;
            next_id += 1;
            let spacing = cursor.at(split.point);
            // A table not meshed again only served the decision.
            for &side in split.tables.iter().filter(|&&side| next(side)) {
                let d = &mut tables[side];
                let [x, y] = split.ends.map(|g| locals[side][g as usize]);
                let (t, i) =
                    d.tri.side_for_split(x, y, split.point).ok_or_else(|| MeshError::Internal {
                        stage: "interface pass",
                        detail: format!(
                            "domain {}: the split of the interface segment between boundary vertices {} and {} no longer fits its triangle",
                            d.id, split.ends[0], split.ends[1]
                        ),
                    })?;
                let v = split_side_at(&mut d.tri, t, i, split.point, spacing)?;
                d.renumber_appended();
                d.global[v as usize] = shared;
                d.segment_nodes.push(SegmentNode {
                    vertex: v,
                    ends: split.ends,
                    at: split.at,
                    parameter: split.parameter,
                });
                split_any[side] = true;
            }
        }
        // The next round, in the tables whose interfaces were split.
        let rounds = domains::for_each(options.threads, tables, |d| {
            let k = index[&d.id];
            if !split_any[k] {
                return Ok(None);
            }
            round(d, first_new[k], options, field, curves).map(Some)
        })?;
        for (slot, counts) in results.iter_mut().zip(rounds) {
            let Some(counts) = counts else { continue };
            *slot = Some(slot.unwrap_or_default().then(counts));
        }
    }
    Ok(results)
}

/// The splits of the `wanted` interface segments that both their domains'
/// tables take, in the order of the segments.
fn decide(
    tables: &[DomainTable],
    locals: &[Vec<u32>],
    index: &HashMap<i32, usize>,
    interfaces: &Interfaces,
    wanted: &BTreeSet<[u32; 2]>,
    cursor: &mut FieldCursor<'_>,
    curves: &[BSpline],
) -> Vec<Split> {
    let mut splits = Vec::new();
    for &ends in wanted {
        let interface = interfaces[&(ends[0], ends[1])];
        let sides = interface.domains.map(|d| index[&d]);
        let local = |k: usize| ends.map(|g| locals[k][g as usize]);
        if sides.iter().any(|&k| local(k).contains(&NO_VERTEX)) {
            continue;
        }
        let [x, y] = local(sides[0]);
        let tri = &tables[sides[0]].tri;
        let (px, py) = (tri.point(x), tri.point(y));
        let at = split_fraction(tri, x, y);
        let (point, parameter) = match interface.piece {
            Some(piece) => {
                let Some(curve) = curves.get(piece.curve as usize) else {
                    continue;
                };
                let [u0, u1] = piece.parameters;
                let u = u0 + (u1 - u0) * at;
                (curve.point(u), u)
            }
            None => (px + (py - px) * at, f64::NAN),
        };
        let piece = point.distance(px).min(point.distance(py));
        if !point.is_finite()
            || piece < MIN_SPLIT_OVER_FIELD * cursor.at(point)
            || point == px
            || point == py
        {
            continue;
        }
        // Both sides must take the node.
        let takes = sides.iter().all(|&k| {
            let [x, y] = local(k);
            tables[k].tri.side_for_split(x, y, point).is_some()
        });
        if takes {
            splits.push(Split {
                ends,
                tables: sides,
                point,
                at,
                parameter,
            });
        }
    }
    splits
}

/// A later guarantee round of `d` after its interface splits (its
/// vertices from `first_new` on): as in the first round, the guarantee,
/// the max-min optimisation around the new points, the boundary row, the
/// guarantee again where anything moved, and the interior nodes' spacings.
/// The nodes the boundary row adds count as inserted.
fn round(
    d: &mut DomainTable,
    first_new: u32,
    options: &Options,
    field: &SpacingField,
    curves: &[BSpline],
) -> Result<GuaranteeCounts, MeshError> {
    let mut cursor = FieldCursor::new(field);
    let (mut counts, smoothed) = super::per_domain::guarantee_and_optimize(
        d,
        &mut cursor,
        options,
        Vec::new(),
        first_new,
        curves,
    )?;
    // The boundary row's nodes count with the guarantee's.
    counts.inserted += smoothed.inserted;
    Ok(counts)
}
