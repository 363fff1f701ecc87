//! The stages every domain's own table goes through (see `crate::domains`):
//! interior points by the chosen method, with the gradation rounds, and
//! smoothing, with the quality method's clean-up.

use crate::boundary::bspline::BSpline;
use crate::domains::DomainTable;
use crate::error::MeshError;
use crate::interior::guarantee::{GuaranteeCounts, SplitSegments};
use crate::interior::{
    clean_up, guarantee, insert_direct, insert_frontal, insert_lattice, insert_pretest,
    InteriorCounts,
};
use crate::mesher::{InteriorMethod, Options};
use crate::smooth::{
    grow_short_rows, mend_boundary_fans, optimize_angles, smooth, smooth_worst, SmoothCounts,
};
use crate::spacing::{FieldCursor, SpacingField};
use crate::triangulation::{Triangulation, VertexKind};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// The smallest angle, degrees, the quality method's clean-up aims at.
const QUALITY_ANGLE_BAR_DEG: f64 = 30.0;

/// III.F.1-3: interior points by `options.method` within the table's
/// budget, the table reserved once for its expected node count (from the
/// field); every new point takes its spacing from `field`, so no grading
/// rounds are needed (the field is graded already); then the Hilbert
/// renumbering.
pub(super) fn interior_points(
    d: &mut DomainTable,
    options: &Options,
    field: &SpacingField,
) -> Result<InteriorCounts, MeshError> {
    let budget = d.budget;
    let expected = (0.5 * field.ideal_triangles(&[d.id])) as usize + d.tri.vertex_count();
    let room = budget.saturating_sub(d.tri.vertex_count());
    d.tri
        .reserve(expected.saturating_sub(d.tri.vertex_count()).min(room));
    let mut cursor = FieldCursor::new(field);
    let counts = match options.method {
        InteriorMethod::Direct => insert_direct(&mut d.tri, &mut cursor, options.alpha, budget)?,
        InteriorMethod::PreTest => insert_pretest(&mut d.tri, &mut cursor, budget)?,
        InteriorMethod::Quality => {
            let mut counts = insert_lattice(&mut d.tri, &cursor, budget)?;
            counts.absorb(insert_frontal(&mut d.tri, &mut cursor, budget)?);
            counts
        }
    };
    let new_of_old = d.tri.reorder_spatially();
    d.renumber(&new_of_old);
    Ok(counts)
}

/// III.F.4: the paper's Laplacian smoothing (eq. (14)) and flips, or for
/// the quality method smoothing that never worsens a star's worst triangle,
/// the clean-up of triangles below the bar, a second such smoothing, and
/// the guarantee refinement (`interior::guarantee`) at `options.min_angle`.
/// Every interior node then gets the field's spacing at its final position.
/// Returns the smoothing counts and the clean-up's and the guarantee's
/// insertions.
pub(super) fn smoothing(
    d: &mut DomainTable,
    options: &Options,
    field: &SpacingField,
    curves: &[BSpline],
) -> Result<(SmoothCounts, InteriorCounts), MeshError> {
    let mut cursor = FieldCursor::new(field);
    if options.method != InteriorMethod::Quality {
        let s = smooth(&mut d.tri, options.smoothing_iterations, options.relaxation)?;
        respace_interior(&mut d.tri, &mut cursor, d.threads);
        return Ok((s, InteriorCounts::default()));
    }
    let mut seeds = Vec::new();
    let first = smooth_worst(
        &mut d.tri,
        options.smoothing_iterations,
        None,
        &mut seeds,
        d.threads,
    )?;
    let max_new = d.tri.vertex_count() / 4 + 64;
    let before = d.tri.vertex_count() as u32;
    let cleaned = clean_up(
        &mut d.tri,
        &mut cursor,
        QUALITY_ANGLE_BAR_DEG.min(options.min_angle),
        max_new,
        d.budget,
    )?;
    // The second smoothing starts at the clean-up's points: elsewhere the
    // first one has already settled.
    let added: Vec<u32> = (before..d.tri.vertex_count() as u32).collect();
    let polished = smooth_worst(
        &mut d.tri,
        options.smoothing_iterations,
        Some(&added),
        &mut Vec::new(),
        d.threads,
    )?;
    let (guaranteed, optimized) =
        guarantee_and_optimize(d, &mut cursor, options, seeds, before, curves)?;
    let smoothed = first.plus(polished).plus(optimized);
    let exhausted = (cleaned.budget_exhausted && d.tri.vertex_count() >= d.budget)
        || guaranteed.budget_exhausted;
    Ok((
        smoothed,
        InteriorCounts {
            inserted: cleaned.inserted + guaranteed.inserted,
            budget_exhausted: exhausted,
            left_below_bar: guaranteed.left,
            ..InteriorCounts::default()
        },
    ))
}

/// The quality method's last steps on `d`: the guarantee at
/// `options.min_angle`, then the max-min optimisation of the worst stars
/// (`seeds`, and around every vertex from `first_new` on) and the boundary
/// row's mending with the optimisation from there (`mend_row`), the guarantee
/// again where anything moved, and every interior node's spacing from the
/// field. The optimisation's moves keep every triangle at the bar that
/// was, but a flip after them can move a bad angle off a sharp corner,
/// hence the second guarantee (an empty pass when nothing is below the
/// bar). `smoothing_iterations` = 0 asks for no moves at all. Returns the
/// guarantee's counts (both runs) and the optimisation's.
pub(super) fn guarantee_and_optimize(
    d: &mut DomainTable,
    cursor: &mut FieldCursor<'_>,
    options: &Options,
    seeds: Vec<u32>,
    first_new: u32,
    curves: &[BSpline],
) -> Result<(GuaranteeCounts, SmoothCounts), MeshError> {
    let mut guaranteed = guarantee_in(d, cursor, options.min_angle, curves)?;
    let mut optimized = if options.smoothing_iterations > 0 {
        optimize_angles(&mut d.tri, options.min_angle, seeds, first_new, d.threads)?
    } else {
        SmoothCounts::default()
    };
    if options.smoothing_iterations > 0 && options.min_angle > 0.0 {
        optimized = optimized.plus(mend_row(
            &mut d.tri,
            options.min_angle,
            d.budget,
            d.threads,
        )?);
        d.renumber_appended();
    }
    if optimized.moves > 0 {
        guaranteed = guaranteed.then(guarantee_in(d, cursor, options.min_angle, curves)?);
    }
    respace_interior(&mut d.tri, cursor, d.threads);
    Ok((guaranteed, optimized))
}

/// The boundary row mended: a straight boundary node with two triangles
/// gets a node inserted beside it (`smooth::grow_short_rows`, at most up
/// to `max_nodes` vertices), one with four its middle edge flipped
/// (`smooth::mend_boundary_fans`), each where that gains; then the
/// max-min optimisation from the changed nodes and around the new ones.
/// Returns the passes' counts together.
fn mend_row(
    tri: &mut Triangulation,
    bar_deg: f64,
    max_nodes: usize,
    threads: usize,
) -> Result<SmoothCounts, MeshError> {
    let first_new = tri.vertex_count() as u32;
    let (grown, mut touched) = grow_short_rows(tri, bar_deg, max_nodes)?;
    let (mended, more) = mend_boundary_fans(tri, bar_deg)?;
    touched.extend(more);
    touched.sort_unstable();
    touched.dedup();
    let counts = grown.plus(mended);
    if touched.is_empty() {
        return Ok(counts);
    }
    Ok(counts.plus(optimize_angles(tri, bar_deg, touched, first_new, threads)?))
}

/// The guarantee refinement (`interior::guarantee`) of the domain's table
/// at `bar_deg`, its segment splits recorded (those of an earlier run
/// known to it) and the new vertices numbered; the interface segments it
/// could not split for a triangle it left go to `d.blocked`.
pub(super) fn guarantee_in(
    d: &mut DomainTable,
    cursor: &mut FieldCursor<'_>,
    bar_deg: f64,
    curves: &[BSpline],
) -> Result<GuaranteeCounts, MeshError> {
    let known = d.segment_nodes.clone();
    let first_new = known.len();
    let mut segments = SplitSegments::with_known(&d.global, &d.own_segments, curves, known);
    let counts = guarantee(&mut d.tri, cursor, bar_deg, d.budget, &mut segments)?;
    let added = segments.added.split_off(first_new);
    d.blocked = std::mem::take(&mut segments.blocked);
    drop(segments);
    d.segment_nodes.extend(added);
    d.renumber_appended();
    Ok(counts)
}

/// Every interior node's spacing becomes the field's at its position
/// (smoothing moved them since they were placed).
pub(super) fn respace_interior(
    tri: &mut Triangulation,
    cursor: &mut FieldCursor<'_>,
    threads: usize,
) {
    let n = tri.vertex_count();
    let parts = if n >= RESPACE_PARALLEL_FROM {
        threads.clamp(1, 8)
    } else {
        1
    };
    if parts == 1 {
        for v in 0..n as u32 {
            if tri.kind(v) == VertexKind::Interior {
                let h = cursor.at(tri.point(v));
                tri.set_spacing(v, h);
            }
        }
        return;
    }
    // The vertices in runs of consecutive indices (compact patches: they
    // are in Hilbert order), each queried with a cursor of its own and
    // written in place, the runs taken in turn by `parts` threads (the
    // calling one among them; a thread that cannot be started leaves its
    // share to the others); the field's value at a point does not depend
    // on where its walk starts, so the spacings are those of one cursor.
    let run = n.div_ceil(4 * parts);
    let field = *cursor;
    let (points, kinds, spacings) = tri.spacings_to_set();
    let runs: Vec<Mutex<Option<&mut [f64]>>> = spacings
        .chunks_mut(run)
        .map(|part| Mutex::new(Some(part)))
        .collect();
    let taken = AtomicUsize::new(0);
    let (runs, taken) = (&runs, &taken);
    let work = move || {
        let mut cursor = field;
        loop {
            let k = taken.fetch_add(1, Ordering::Relaxed);
            let Some(slot) = runs.get(k) else { break };
            let part = slot.lock().ok().and_then(|mut part| part.take());
            for (j, h) in part.into_iter().flatten().enumerate() {
                let v = k * run + j;
                if kinds[v] == VertexKind::Interior {
                    *h = cursor.at(points[v]);
                }
            }
        }
    };
    std::thread::scope(|scope| {
        for _ in 1..parts {
            let _ = std::thread::Builder::new()
                .name("psmesh-respace".into())
                .spawn_scoped(scope, work);
        }
        work();
    });
}

/// [`respace_interior`] queries the field on several threads from this
/// many vertices on.
const RESPACE_PARALLEL_FROM: usize = 32_768;
