//! The stages every domain's own table goes through (see `crate::domains`):
//! interior points by the chosen method, with the gradation rounds, and
//! smoothing, with the quality method's clean-up.

use crate::domains::DomainTable;
use crate::error::MeshError;
use crate::grading::grade_interior_spacing;
use crate::interior::{
    clean_up, insert_direct, insert_frontal, insert_lattice, insert_pretest, InteriorCounts,
};
use crate::mesher::{InteriorMethod, Options};
use crate::smooth::{smooth, smooth_worst, SmoothCounts};
use crate::triangulation::Triangulation;

use super::output;

/// The smallest angle, degrees, the quality method's clean-up aims at.
const QUALITY_ANGLE_BAR_DEG: f64 = 30.0;

/// Rounds of interior grading and refinement after the first insertion
/// (`Options::gradation`).
const GRADATION_ROUNDS: usize = 8;

/// III.F.1-3: interior points by `options.method` within the table's
/// budget, the table reserved once for its expected node count; with a
/// gradation, the interior spacings are graded and the table refined again,
/// a bounded number of rounds; then the Hilbert renumbering.
pub(super) fn interior_points(
    d: &mut DomainTable,
    options: &Options,
) -> Result<InteriorCounts, MeshError> {
    let budget = d.budget;
    let expected = output::expected_nodes(&d.tri) as usize;
    let room = budget.saturating_sub(d.tri.vertex_count());
    d.tri
        .reserve(expected.saturating_sub(d.tri.vertex_count()).min(room));
    let insert = |tri: &mut Triangulation| match options.method {
        InteriorMethod::Direct => insert_direct(tri, options.alpha, budget),
        InteriorMethod::PreTest => insert_pretest(tri, budget),
        InteriorMethod::Quality => {
            let mut counts = insert_lattice(tri, budget)?;
            counts.absorb(insert_frontal(tri, budget)?);
            Ok(counts)
        }
    };
    let mut counts = insert(&mut d.tri)?;
    // The new points got interpolated spacings, which may grow faster than
    // the gradation along the new edges: grade the interior spacings and
    // refine again.
    for _ in 0..GRADATION_ROUNDS {
        if options.gradation == 0.0
            || counts.budget_exhausted
            || grade_interior_spacing(&mut d.tri, options.gradation) == 0
        {
            break;
        }
        counts.absorb(insert(&mut d.tri)?);
    }
    let new_of_old = d.tri.reorder_spatially();
    d.renumber(&new_of_old);
    Ok(counts)
}

/// III.F.4: the paper's Laplacian smoothing (eq. (14)) and flips, or for
/// the quality method smoothing that never worsens a star's worst triangle,
/// the clean-up of triangles below the bar, and a second such smoothing.
/// Returns the smoothing counts and the clean-up's insertions.
pub(super) fn smoothing(
    d: &mut DomainTable,
    options: &Options,
) -> Result<(SmoothCounts, InteriorCounts), MeshError> {
    if options.method != InteriorMethod::Quality {
        let s = smooth(&mut d.tri, options.smoothing_iterations, options.relaxation)?;
        return Ok((s, InteriorCounts::default()));
    }
    let first = smooth_worst(&mut d.tri, options.smoothing_iterations, None)?;
    let max_new = d.tri.vertex_count() / 4 + 64;
    let before = d.tri.vertex_count() as u32;
    let cleaned = clean_up(&mut d.tri, QUALITY_ANGLE_BAR_DEG, max_new, d.budget)?;
    // The second smoothing starts at the clean-up's points: elsewhere the
    // first one has already settled.
    let added: Vec<u32> = (before..d.tri.vertex_count() as u32).collect();
    let polished = smooth_worst(&mut d.tri, options.smoothing_iterations, Some(&added))?;
    d.renumber_appended();
    let smoothed = SmoothCounts {
        moves: first.moves + polished.moves,
        refused: first.refused + polished.refused,
        flips: first.flips + polished.flips,
    };
    let exhausted = cleaned.budget_exhausted && d.tri.vertex_count() >= d.budget;
    Ok((
        smoothed,
        InteriorCounts {
            inserted: cleaned.inserted,
            budget_exhausted: exhausted,
            ..InteriorCounts::default()
        },
    ))
}
