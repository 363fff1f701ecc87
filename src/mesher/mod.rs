//! The order of the stages, and nothing else: [`Options`] -> [`generate`] ->
//! [`Mesh`] with its [`Report`]. Each stage lives in its own module and takes
//! and returns the triangle table; this module calls them in the paper's
//! order (Fig. 1) and fills the report.

mod options;
mod output;

pub use options::{InteriorMethod, Options};

use std::time::Instant;

use crate::boundary::{insert_boundary_points, BoundarySettings};
use crate::error::MeshError;
use crate::geometry::{Geometry, ValidGeometry};
use crate::interior::insert_direct;
use crate::mesh::Mesh;
use crate::recovery::{recover_lost_edges, remove_exterior, remove_pseudo_points, RecoveryCounts};
use crate::report::Report;
use crate::smooth::smooth;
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
        curved_segments: valid.segmentation.curved.len(),
        ..Report::default()
    };
    let mut clock = Instant::now();

    // III.B: the bounding rectangle, in the local frame.
    let frame = output::frame_of(valid);
    let lo = frame.to_local(valid.min[0], valid.min[1]);
    let hi = frame.to_local(valid.max[0], valid.max[1]);
    let mut tri = Triangulation::with_bounds(lo, hi);
    let max_nodes = options
        .max_nodes
        .saturating_add(RECTANGLE_VERTICES as usize);

    // The node budget, before any large allocation (`output::expected_*`).
    output::check_node_budget(
        output::expected_boundary_nodes(valid, &frame, options.spacing_factor),
        options.max_nodes,
        "boundary points",
    )?;

    // III.C-D: boundary points.
    let settings = BoundarySettings {
        // Spacings in local units: the frame's scale is a power of two, so
        // the product is exact.
        spacing_factor: options.spacing_factor * frame.scale,
        spline_degree: options.spline_degree as usize,
        min_points_per_turn: options.min_points_per_turn,
        max_vertices: max_nodes,
    };
    let mut boundary = insert_boundary_points(valid, &frame, &settings, &mut tri)?;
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
    let expected = output::expected_nodes(&tri);
    output::check_node_budget(expected, options.max_nodes, "interior points")?;
    let room = max_nodes.saturating_sub(tri.vertex_count());
    tri.reserve(
        (expected as usize)
            .saturating_sub(tri.vertex_count())
            .min(room),
    );
    match options.method {
        InteriorMethod::Direct => {
            let counts = insert_direct(&mut tri, options.alpha, max_nodes)?;
            report.interior_points = counts.inserted;
            report.interior_rejected_near_boundary = counts.rejected_near_boundary;
            report.interior_rejected_too_close = counts.rejected_too_close;
            report.budget_exhausted = counts.budget_exhausted;
        }
    }
    let new_of_old = tri.reorder_spatially();
    boundary.renumber(&new_of_old);
    report.times.interior = lap(&mut clock);

    // III.F.4: smoothing and flips.
    let smoothed = smooth(&mut tri, options.smoothing_iterations, options.relaxation)?;
    report.smoothing_moves = smoothed.moves;
    report.smoothing_refused = smoothed.refused;
    report.flips += smoothed.flips;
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
