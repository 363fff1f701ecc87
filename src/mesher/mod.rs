//! The order of the stages, and nothing else: [`Options`] -> [`generate`] ->
//! [`Mesh`] with its [`Report`]. Each stage lives in its own module and takes
//! and returns the triangle table; this module calls them in the paper's
//! order (Fig. 1) and fills the report.

mod options;
mod output;

pub use options::{InteriorMethod, Options};

use std::time::Instant;

use crate::boundary::insert_boundary_points;
use crate::error::MeshError;
use crate::geometry::{Geometry, ValidGeometry};
use crate::interior::{clean_up, insert_direct, insert_frontal, insert_pretest};
use crate::mesh::Mesh;
use crate::predicates::LocalFrame;
use crate::recovery::{recover_lost_edges, remove_exterior, remove_pseudo_points, RecoveryCounts};
use crate::report::Report;
use crate::smooth::{smooth, smooth_worst};
use crate::triangulation::{Triangulation, VertexKind, RECTANGLE_VERTICES};

/// Meshes `geometry` with `options`: validation, boundary points (III.C-D),
/// boundary integrity (III.E), interior points (III.F.1-3), smoothing
/// (III.F.4), output.
pub fn generate(geometry: &Geometry, options: &Options) -> Result<Mesh, MeshError> {
    let started = Instant::now();
    options.validate()?;
    let valid = geometry.validate()?;
    let mut mesh = run_stages(&valid, options)?;
    mesh.report.times.validation = started.elapsed().as_secs_f64() - mesh.report.times.total;
    mesh.report.times.total = started.elapsed().as_secs_f64();
    Ok(mesh)
}

/// Meshes a geometry that already passed validation.
pub fn generate_valid(valid: &ValidGeometry, options: &Options) -> Result<Mesh, MeshError> {
    options.validate()?;
    run_stages(valid, options)
}

/// The smallest angle, degrees, the quality method's clean-up aims at.
const QUALITY_ANGLE_BAR_DEG: f64 = 30.0;

/// Time since the last lap, in seconds; restarts the clock.
fn lap(clock: &mut Instant) -> f64 {
    let now = Instant::now();
    let seconds = now.duration_since(*clock).as_secs_f64();
    *clock = now;
    seconds
}

/// The stages in the paper's order, on options already checked.
fn run_stages(valid: &ValidGeometry, options: &Options) -> Result<Mesh, MeshError> {
    let started = Instant::now();
    let mut report = Report {
        curved_edges_as_straight: valid.curved_edges,
        ..Report::default()
    };
    let mut clock = Instant::now();

    // III.B: the bounding rectangle, in the local frame.
    let frame = LocalFrame::centred(valid.min, valid.max);
    let lo = frame.to_local(valid.min[0], valid.min[1]);
    let hi = frame.to_local(valid.max[0], valid.max[1]);
    let mut tri = Triangulation::with_bounds(lo, hi);
    let max_nodes = options
        .max_nodes
        .saturating_add(RECTANGLE_VERTICES as usize);

    // III.C-D: boundary points.
    let mut boundary =
        insert_boundary_points(valid, &frame, options.spacing_factor, max_nodes, &mut tri)?;
    report.input_points = tri.count_kind(VertexKind::Input);
    report.boundary_points = boundary.boundary_points;
    report.times.boundary = lap(&mut clock);

    // III.E: boundary integrity.
    let mut recovery = RecoveryCounts::default();
    recover_lost_edges(&mut tri, &mut boundary, max_nodes, &mut recovery)?;
    remove_exterior(&mut tri, &boundary, valid)?;
    remove_pseudo_points(&mut tri, &mut boundary, &mut recovery)?;
    report.flips += tri.legalize("boundary recovery")?;
    tri.compact();
    report.lost_edges = recovery.lost_edges;
    report.pseudo_points_added = recovery.pseudo_points_added;
    report.pseudo_points_removed = recovery.pseudo_points_removed;
    report.pseudo_points_left = recovery.pseudo_points_left;
    report.times.recovery = lap(&mut clock);

    // III.F.1-3: interior points, with the tables reserved once for the
    // expected node count.
    let room = max_nodes.saturating_sub(tri.vertex_count());
    tri.reserve(output::expected_interior_nodes(&tri).min(room));
    let counts = match options.method {
        InteriorMethod::Direct => insert_direct(&mut tri, options.alpha, max_nodes)?,
        InteriorMethod::PreTest => insert_pretest(&mut tri, max_nodes)?,
        InteriorMethod::Quality => insert_frontal(&mut tri, max_nodes)?,
    };
    report.interior_points = counts.inserted;
    report.interior_rejected_near_boundary = counts.rejected_near_boundary;
    report.interior_rejected_too_close = counts.rejected_too_close;
    report.budget_exhausted = counts.budget_exhausted;
    let new_of_old = tri.reorder_spatially();
    boundary.renumber(&new_of_old);
    report.times.interior = lap(&mut clock);

    // III.F.4: smoothing and flips; the quality method's smoothing never
    // worsens a star's worst triangle, and its clean-up follows.
    if options.method == InteriorMethod::Quality {
        let smoothed = smooth_worst(&mut tri, options.smoothing_iterations)?;
        let max_new = tri.vertex_count() / 4 + 64;
        let cleaned = clean_up(&mut tri, QUALITY_ANGLE_BAR_DEG, max_new, max_nodes)?;
        let polished = smooth_worst(&mut tri, options.smoothing_iterations)?;
        report.interior_points += cleaned.inserted;
        report.budget_exhausted |= cleaned.budget_exhausted && tri.vertex_count() >= max_nodes;
        report.smoothing_moves = smoothed.moves + polished.moves;
        report.smoothing_refused = smoothed.refused + polished.refused;
        report.flips += smoothed.flips + polished.flips;
    } else {
        let smoothed = smooth(&mut tri, options.smoothing_iterations, options.relaxation)?;
        report.smoothing_moves = smoothed.moves;
        report.smoothing_refused = smoothed.refused;
        report.flips += smoothed.flips;
    }
    report.times.smoothing = lap(&mut clock);

    // Into the user's frame (see `output::to_user_frame`), flips once more
    // there, and the flat arrays.
    output::to_user_frame(&mut tri, &boundary, valid, &frame)?;
    report.flips += tri.legalize("output")?;
    if cfg!(any(test, debug_assertions)) {
        // Every invariant of ARCHITECTURE.md, checked in the unit tests and
        // debug builds (a full pass over the table, too slow for release).
        tri.verify_mesh().map_err(|detail| MeshError::Internal {
            stage: "output",
            detail,
        })?;
    }
    tri.release_scratch();
    let mut mesh = output::build_output(tri, &boundary, valid)?;
    report.nodes = mesh.nodes.len();
    report.triangles = mesh.triangles.len();
    report.times.output = lap(&mut clock);
    report.times.total = started.elapsed().as_secs_f64();
    mesh.report = report;
    Ok(mesh)
}

#[cfg(test)]
mod tests;
