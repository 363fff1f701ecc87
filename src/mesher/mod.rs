//! The order of the stages, and nothing else: [`Options`] -> [`generate`] ->
//! [`Mesh`] with its [`Report`]. Each stage lives in its own module and takes
//! and returns the triangle table; this module calls them in the paper's
//! order (Fig. 1) and fills the report.

mod field;
mod interfaces;
mod options;
mod output;
mod per_domain;

pub use options::{BoundaryMethod, InteriorMethod, Options, Renumber};

use std::time::Instant;

use crate::boundary::{
    check_recovered_curves, insert_boundary_points, Boundary, BoundarySettings, FieldCaps,
};
use crate::domains;
use crate::error::MeshError;
use crate::fe::order2::{make_quadratic, Curves};
use crate::fe::{renumber::renumber_mesh, PatternMeasures};
use crate::geometry::{Geometry, ValidGeometry};
use crate::mesh::Mesh;
use crate::recovery::{recover_lost_edges, remove_exterior, remove_pseudo_points, RecoveryCounts};
use crate::report::Report;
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
    let crossing_positions = valid.crossing_node_positions();
    let mut report = Report {
        curved_segments: valid.segmentation.curved.len(),
        line_splits: valid.line_splits.len(),
        ring_splits: valid.ring_splits.len(),
        crossing_nodes: crossing_positions.len(),
        crossing_positions,
        clipped_pieces: valid.clipped_pieces.len(),
        ..Report::default()
    };
    // III.B: the bounding rectangle, in the local frame.
    let frame = output::frame_of(valid);
    let max_nodes = options
        .max_nodes
        .saturating_add(RECTANGLE_VERTICES as usize);

    // The node budget, before any large allocation (`output::expected_*`).
    output::check_node_budget(
        output::expected_boundary_nodes(valid, &frame, options.spacing_factor),
        options.max_nodes,
        "boundary points",
    )?;

    // III.C-E: boundary points and boundary integrity, then the spacing
    // field on the recovered table (`crate::spacing`); where the field is
    // finer than the spacing the boundary points were placed with, the
    // boundary stage runs again with the field as a cap on every edge.
    let settings = boundary_settings(options, max_nodes);
    // The placed boundary shows features the first one was too coarse to
    // see (two rings closer than its spacing): the field is built again on
    // it, and the boundary placed again, a bounded number of times. Lost
    // edges and pseudo-points of every run are counted; the ones left are
    // those of the run that stays.
    let mut stage = boundary_stage(valid, &frame, &settings, max_nodes, None, &mut report)?;
    // The field's time: every build, the check of the boundary against it
    // and the spacings it limits (not the boundary stages run again).
    let mut field_clock = Instant::now();
    // The node budget, before the field is built (it only lowers spacings).
    output::check_node_budget(
        output::expected_nodes_of_table(&stage.tri),
        options.max_nodes,
        "interior points",
    )?;
    let mut caller = field::CallerSampler::new(&valid.caller_fields, &frame, options);
    let (mut field, mut known) = field::build(
        &stage.tri,
        &stage.boundary,
        valid,
        &frame,
        options,
        caller.as_mut(),
    )?;
    let mut earlier = RecoveryCounts::default();
    for _ in 1..field::BOUNDARY_PASSES {
        if !field::caps_boundary(&stage.tri, &field, &known, &settings) {
            break;
        }
        earlier.lost_edges += stage.recovery.lost_edges;
        earlier.pseudo_points_added += stage.recovery.pseudo_points_added;
        earlier.pseudo_points_removed += stage.recovery.pseudo_points_removed;
        // A caller's field may put background nodes on the chains'
        // segments off their sides: then every edge queries the field.
        let caps = FieldCaps::new(
            &field,
            &stage.boundary,
            &stage.tri,
            &known,
            valid.caller_fields.is_empty(),
        );
        drop(stage);
        report.times.field += lap(&mut field_clock);
        stage = boundary_stage(
            valid,
            &frame,
            &settings,
            max_nodes,
            Some(&caps),
            &mut report,
        )?;
        drop(caps);
        field_clock = Instant::now();
        (field, known) = field::build(
            &stage.tri,
            &stage.boundary,
            valid,
            &frame,
            options,
            caller.as_mut(),
        )?;
    }
    let BoundaryStage {
        mut tri,
        boundary,
        mut recovery,
    } = stage;
    recovery.lost_edges += earlier.lost_edges;
    recovery.pseudo_points_added += earlier.pseudo_points_added;
    recovery.pseudo_points_removed += earlier.pseudo_points_removed;
    field::limit_spacings(&mut tri, &field, &known);
    drop(known);
    report.times.field += lap(&mut field_clock);
    report.input_points = tri.count_kind(VertexKind::Input);
    report.boundary_points = boundary.boundary_points;
    report.lost_edges = recovery.lost_edges;
    report.pseudo_points_added = recovery.pseudo_points_added;
    report.pseudo_points_removed = recovery.pseudo_points_removed;
    report.pseudo_points_left = recovery.pseudo_points_left;
    let mut clock = Instant::now();

    // III.G: from here on every domain has a table of its own, refined,
    // smoothed and flipped independently on the worker threads.
    // The node budget, before any large allocation (`output::expected_*`).
    output::check_node_budget(
        output::expected_nodes(&tri, &field),
        options.max_nodes,
        "interior points",
    )?;
    let ids = options.domain_ids(valid)?;
    let budgets = output::interior_budgets(&tri, &field, valid, max_nodes);
    let chain_domains = domains::embedded_chain_domains(&tri, &boundary, valid)?;
    let own = domains::own_segments(&boundary, valid, &chain_domains);
    // The quality guarantee's interface passes (`interfaces`) decide the
    // splits of an interface from the meshes of both its domains: a subset
    // run meshes the domains around it too, as far as those need.
    let guaranteed = options.method == InteriorMethod::Quality && options.min_angle > 0.0;
    let interface_segments = if guaranteed {
        domains::interfaces(&boundary, valid)
    } else {
        domains::Interfaces::new()
    };
    let around = domains::neighbourhood(&interface_segments, &ids, interfaces::PASSES);
    let mut meshed = ids.clone();
    meshed.extend(around.iter().map(|&(id, _)| id));
    let mut distance = vec![0; ids.len()];
    distance.extend(around.iter().map(|&(_, d)| d));
    let mut tables = domains::split(&tri, &meshed, &budgets, own);
    let selected = ids.len();
    // The threads the domains in parallel leave over go to each domain's
    // smoothing (one domain on two cores: both search its stars).
    let threads = (domains::worker_count(options.threads) / tables.len().max(1)).max(1);
    for d in &mut tables {
        d.threads = threads;
    }

    // III.F.1-3: interior points.
    let counts = domains::for_each(options.threads, &mut tables, |d| {
        per_domain::interior_points(d, options, &field)
    })?;
    for c in &counts[..selected] {
        report.interior_points += c.inserted;
        report.interior_rejected_near_boundary += c.rejected_near_boundary;
        report.interior_rejected_too_close += c.rejected_too_close;
        report.budget_exhausted |= c.budget_exhausted;
    }
    report.times.interior = lap(&mut clock);

    // III.F.4: smoothing and flips (and the quality method's clean-up).
    let mut smoothed = domains::for_each(options.threads, &mut tables, |d| {
        per_domain::smoothing(d, options, &field, &boundary.curves)
    })?;
    // The interface passes and the guarantee's later rounds; the
    // neighbours' tables served their purpose.
    let boundary_vertices = tri.vertex_count();
    if guaranteed {
        let again = interfaces::interface_passes(
            &mut tables,
            &distance,
            &interface_segments,
            boundary_vertices,
            options,
            &field,
            &boundary.curves,
        )?;
        for ((_, cleaned), again) in smoothed.iter_mut().zip(again) {
            if let Some(again) = again {
                cleaned.inserted += again.inserted;
                cleaned.budget_exhausted |= again.budget_exhausted;
                cleaned.left_below_bar = again.left;
            }
        }
    }
    tables.truncate(selected);
    smoothed.truncate(selected);
    for (s, cleaned) in &smoothed {
        report.smoothing_moves += s.moves;
        report.smoothing_refused += s.refused;
        report.flips += s.flips;
        report.interior_points += cleaned.inserted + s.inserted;
        report.budget_exhausted |= cleaned.budget_exhausted;
    }
    report.times.smoothing = lap(&mut clock);

    // Into the user's frame (see `output::to_user_frame`), flips once more
    // there, and the flat arrays.
    let flips = domains::for_each(options.threads, &mut tables, |d| {
        let local = d.local_of_global(boundary_vertices);
        output::to_user_frame(&mut d.tri, &local, &boundary, valid, &frame, &field)?;
        let flips = d.tri.legalize("output")?;
        // The report counts what is left below the bar here, in the user's
        // frame: its rounding moved the nodes (the guarantee's margin
        // covers that) and these flips may tip a tie the other way (see
        // `interior::guarantee::left_below_bar`).
        let recount = (options.method == InteriorMethod::Quality)
            .then(|| crate::interior::guarantee::left_below_bar(&d.tri, options.min_angle));
        if cfg!(any(test, debug_assertions)) {
            // Every invariant of ARCHITECTURE.md, checked in the unit tests
            // and debug builds (a full pass over the table, too slow for
            // release).
            d.tri.verify_mesh().map_err(|detail| MeshError::Internal {
                stage: "output",
                detail,
            })?;
        }
        d.tri.release_scratch();
        Ok((flips, recount))
    })?;
    report.flips += flips.iter().map(|f| f.0).sum::<usize>();
    report.guarantee_left = flips
        .iter()
        .zip(&smoothed)
        .map(|((_, recount), (_, cleaned))| recount.unwrap_or(cleaned.left_below_bar))
        .sum();
    drop(tri);
    let (mut mesh, node_of_vertex, curve_splits) = domains::join(
        tables,
        boundary_vertices,
        frame.user_scale,
        &boundary,
        valid,
        &chain_domains,
    )?;
    if options.element_order == 2 {
        let curved = output::curved_edges(&boundary, &node_of_vertex, &curve_splits);
        let curves = Curves {
            splines: &boundary.curves,
            frame: &frame,
        };
        let counts = make_quadratic(&mut mesh, &curved, &curves);
        report.mid_edge_nodes = counts.mid_nodes;
        report.mid_edge_nodes_pulled = counts.pulled;
    }
    // The solver's numbering, with the pattern's measures before and after.
    let before = PatternMeasures::of_mesh(&mesh);
    renumber_mesh(&mut mesh, options.renumber);
    let after = PatternMeasures::of_mesh(&mesh);
    report.bandwidth_before = before.bandwidth as usize;
    report.profile_before = before.profile as usize;
    report.bandwidth = after.bandwidth as usize;
    report.profile = after.profile as usize;
    report.nodes = mesh.nodes.len();
    report.triangles = mesh.triangles.len();
    report.times.output = lap(&mut clock);
    report.times.total = started.elapsed().as_secs_f64();
    mesh.report = report;
    mesh.spacing_field = Some(std::sync::Arc::new(field));
    Ok(mesh)
}

/// What the boundary stage leaves.
struct BoundaryStage {
    tri: Triangulation,
    boundary: Boundary,
    recovery: RecoveryCounts,
}

/// What the boundary stage takes of `options`, with its vertex budget.
fn boundary_settings(options: &Options, max_vertices: usize) -> BoundarySettings {
    BoundarySettings {
        method: options.boundary_method,
        spacing_factor: options.spacing_factor,
        spline_degree: options.spline_degree as usize,
        min_points_per_turn: options.min_points_per_turn,
        max_vertices,
    }
}

/// III.C-E on a new table: boundary points (capped by `field` when given:
/// the field of the run before, see `FieldCaps`), lost edges, the curve
/// check, exterior removal, pseudo-point removal and the flips; their
/// times and flips are added to `report` (a second run adds its own).
fn boundary_stage(
    valid: &ValidGeometry,
    frame: &crate::predicates::LocalFrame,
    settings: &BoundarySettings,
    max_nodes: usize,
    field: Option<&FieldCaps<'_>>,
    report: &mut Report,
) -> Result<BoundaryStage, MeshError> {
    let mut clock = Instant::now();
    let lo = frame.to_local(valid.min[0], valid.min[1]);
    let hi = frame.to_local(valid.max[0], valid.max[1]);
    let mut tri = Triangulation::with_bounds(lo, hi);
    let mut boundary = insert_boundary_points(valid, frame, settings, &mut tri, field)?;
    report.times.boundary += lap(&mut clock);
    let mut recovery = RecoveryCounts::default();
    recover_lost_edges(&mut tri, &mut boundary, valid, max_nodes, &mut recovery)?;
    check_recovered_curves(valid, frame, &boundary, &tri)?;
    remove_exterior(&mut tri, &boundary, valid)?;
    remove_pseudo_points(&mut tri, &mut boundary, &mut recovery)?;
    report.flips += tri.legalize("boundary recovery")?;
    tri.compact();
    report.times.recovery += lap(&mut clock);
    Ok(BoundaryStage {
        tri,
        boundary,
        recovery,
    })
}

#[cfg(test)]
mod tests;
