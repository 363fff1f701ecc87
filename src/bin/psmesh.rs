//! `psmesh`: the command-line program.
//!
//! ```text
//! psmesh mesh GEOMETRY.json [-o MESH.vtu] [--method direct] [--alpha A]
//!             [--smooth N] [--spacing-factor F] [--json]
//! psmesh --version
//! ```
//!
//! The library prints nothing; this program is where psmesh talks to people.
//! Exit status: 0 on success, 2 when the input is invalid (a geometry rule or
//! an option range is broken, or the mesher refuses the input: the message on
//! stderr names the rule and the place), 1 when a file cannot be read or
//! written. On any failure no output file is left behind.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand, ValueEnum};
use psmesh::export::{write_vtu_file, VtuError};
use psmesh::quality::{quality_summaries, MeshQuality, QualitySummary};
use psmesh::{Geometry, InteriorMethod, Mesh, MeshError, Options, Report};
use serde::Serialize;

/// Spacing-controlled Delaunay triangular mesh generator (Sun, Yeh, Lin & Zhao 2013).
#[derive(Debug, Parser)]
#[command(name = "psmesh", version, about, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Mesh a geometry (psmesh-geometry JSON, version 1) and print a summary.
    Mesh(MeshArgs),
}

/// Options of `psmesh mesh`; each default is the library's [`Options::default`].
#[derive(Debug, clap::Args)]
struct MeshArgs {
    /// Geometry file in the psmesh-geometry JSON format, version 1.
    #[arg(value_name = "GEOMETRY.json")]
    geometry: PathBuf,

    /// Write the mesh as a VTK XML unstructured grid (.vtu).
    #[arg(short, long, value_name = "MESH.vtu")]
    output: Option<PathBuf>,

    /// Interior point method (paper III.F).
    #[arg(long, value_enum, default_value_t = Method::Quality)]
    method: Method,

    /// Adjust parameter alpha of eq. (10), in [0.5, 2.0]; values in [0.5, 1.0] reproduce the paper.
    #[arg(long, value_name = "A", default_value_t = Options::default().alpha)]
    alpha: f64,

    /// Laplacian smoothing sweeps (eq. 14); 0 turns smoothing off.
    #[arg(long, value_name = "N", default_value_t = Options::default().smoothing_iterations)]
    smooth: u32,

    /// Multiply every input spacing by F (> 0), as Gmsh's -clscale does.
    #[arg(long, value_name = "F", default_value_t = Options::default().spacing_factor)]
    spacing_factor: f64,

    /// Print one JSON object on stdout instead of the human summary.
    #[arg(long)]
    json: bool,
}

/// Interior point methods selectable on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Method {
    /// The direct method (III.F.1, eq. 10-11).
    Direct,
    /// The pre-test method (III.F.2, eq. 12-13).
    Pretest,
    /// Frontal-Delaunay placement, worst-element smoothing and clean-up (the default).
    Quality,
}

impl MeshArgs {
    fn options(&self) -> Options {
        Options {
            method: match self.method {
                Method::Direct => InteriorMethod::Direct,
                Method::Pretest => InteriorMethod::PreTest,
                Method::Quality => InteriorMethod::Quality,
            },
            alpha: self.alpha,
            smoothing_iterations: self.smooth,
            spacing_factor: self.spacing_factor,
            ..Options::default()
        }
    }
}

/// Why the program stops without a mesh; decides the exit status.
enum Failure {
    /// The input breaks a rule: exit status 2.
    InvalidInput(String),
    /// A file could not be read or written: exit status 1.
    Io(String),
}

impl Failure {
    fn exit_code(&self) -> ExitCode {
        match self {
            Failure::InvalidInput(_) => ExitCode::from(2),
            Failure::Io(_) => ExitCode::from(1),
        }
    }

    fn message(&self) -> &str {
        match self {
            Failure::InvalidInput(message) | Failure::Io(message) => message,
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Mesh(args) => run_mesh(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => {
            eprintln!("psmesh: {}", failure.message());
            failure.exit_code()
        }
    }
}

/// What one `psmesh mesh` run did, for both kinds of summary.
struct Run<'a> {
    args: &'a MeshArgs,
    options: Options,
    name: String,
    mesh: Mesh,
    quality: MeshQuality,
    /// The whole mesh first, then one per domain.
    summaries: Vec<QualitySummary>,
    seconds_quality: f64,
    seconds_reading: f64,
    seconds_writing: Option<f64>,
}

fn run_mesh(args: &MeshArgs) -> Result<(), Failure> {
    let geometry_path = args.geometry.display();
    let started = Instant::now();
    let bytes = fs::read(&args.geometry)
        .map_err(|e| Failure::Io(format!("cannot read {geometry_path}: {e}")))?;
    let text = String::from_utf8(bytes).map_err(|e| {
        Failure::InvalidInput(format!(
            "invalid geometry {geometry_path}: not UTF-8 text (byte {} is invalid)",
            e.utf8_error().valid_up_to()
        ))
    })?;
    let geometry = Geometry::from_json_str(&text)
        .map_err(|e| Failure::InvalidInput(format!("invalid geometry {geometry_path}: {e}")))?;
    let seconds_reading = started.elapsed().as_secs_f64();

    // Fail before meshing, not after, when the output cannot be placed.
    if let Some(output) = &args.output {
        check_output_format(output)?;
        check_output_directory(output)?;
    }

    let options = args.options();
    let mesh =
        psmesh::generate(&geometry, &options).map_err(|e| mesh_failure(&geometry_path, e))?;
    if mesh.report.budget_exhausted {
        eprintln!(
            "psmesh: warning: the node budget ({} nodes) stopped point insertion; the mesh is coarser than the spacing asks",
            options.max_nodes
        );
    }

    let seconds_writing = match &args.output {
        None => None,
        Some(output) => {
            let started = Instant::now();
            write_vtu_file(&mesh, output).map_err(|e| match e {
                VtuError::Io(e) => Failure::Io(format!("cannot write {}: {e}", output.display())),
                other => Failure::Io(format!("cannot write {}: {other}", output.display())),
            })?;
            Some(started.elapsed().as_secs_f64())
        }
    };

    // Measured after meshing, so `seconds_meshing` stays the mesher's time alone.
    let started = Instant::now();
    let summaries = quality_summaries(&mesh);
    let quality = summaries[0].mesh.clone();
    let seconds_quality = started.elapsed().as_secs_f64();

    let run = Run {
        args,
        options,
        name: geometry.name.clone(),
        mesh,
        quality,
        summaries,
        seconds_quality,
        seconds_reading,
        seconds_writing,
    };
    if args.json {
        let summary = JsonSummary::new(&run);
        let text = serde_json::to_string_pretty(&summary)
            .map_err(|e| Failure::Io(format!("cannot format the JSON summary: {e}")))?;
        println!("{text}");
    } else {
        print_human_summary(&run);
    }
    Ok(())
}

/// The format follows the file extension, so that more formats can be added
/// without a new flag; a name that asks for another format is refused rather
/// than silently given VTU content.
fn check_output_format(output: &Path) -> Result<(), Failure> {
    let extension = output.extension().and_then(|e| e.to_str()).unwrap_or("");
    if extension.eq_ignore_ascii_case("vtu") {
        Ok(())
    } else {
        Err(Failure::InvalidInput(format!(
            "cannot write {}: the output format follows the file extension, and the only one supported is .vtu",
            output.display()
        )))
    }
}

fn check_output_directory(output: &Path) -> Result<(), Failure> {
    let directory = match output.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    };
    if directory.is_dir() {
        Ok(())
    } else {
        Err(Failure::Io(format!(
            "cannot write {}: directory {} does not exist",
            output.display(),
            directory.display()
        )))
    }
}

/// Every [`MeshError`] means the input cannot be meshed as given: exit status 2.
fn mesh_failure(geometry_path: &impl std::fmt::Display, error: MeshError) -> Failure {
    Failure::InvalidInput(match error {
        MeshError::Geometry(e) => format!("invalid geometry {geometry_path}: {e}"),
        MeshError::InvalidOption { .. } => format!("invalid option: {error}"),
        MeshError::Internal { .. } => format!(
            "cannot mesh {geometry_path}: {error} (this is a bug in psmesh; please report it with the geometry file)"
        ),
        // Coincident nodes, exhausted limits and any later refusal.
        _ => format!("cannot mesh {geometry_path}: {error}"),
    })
}

fn print_human_summary(run: &Run<'_>) {
    let report = &run.mesh.report;
    let times = &report.times;
    let title = if run.name.is_empty() {
        String::new()
    } else {
        format!(" ({})", run.name)
    };
    println!(
        "psmesh {}: {}{title}",
        env!("CARGO_PKG_VERSION"),
        run.args.geometry.display()
    );
    println!(
        "  options          method {}, alpha {}, smoothing sweeps {}, spacing factor {}",
        run.options.method.name(),
        run.options.alpha,
        run.options.smoothing_iterations,
        run.options.spacing_factor
    );
    println!("  nodes            {}", report.nodes);
    println!("  triangles        {}", report.triangles);
    println!(
        "  points           {} input, {} boundary, {} interior",
        report.input_points, report.boundary_points, report.interior_points
    );
    println!(
        "  interior         {} candidates rejected near the boundary, {} too close to a node",
        report.interior_rejected_near_boundary, report.interior_rejected_too_close
    );
    println!("  lost edges       {}", report.lost_edges);
    println!(
        "  pseudo-points    {} added, {} removed, {} left",
        report.pseudo_points_added, report.pseudo_points_removed, report.pseudo_points_left
    );
    println!(
        "  smoothing        {} moves, {} refused; {} flips",
        report.smoothing_moves, report.smoothing_refused, report.flips
    );
    if report.curved_edges_as_straight > 0 {
        println!(
            "  curved edges     {} meshed as straight edges",
            report.curved_edges_as_straight
        );
    }
    let quality = &run.quality;
    println!(
        "  quality          angles {:.1} to {:.1} deg (mean smallest {:.1}), radius ratio min {:.3} mean {:.3}",
        quality.min_angle_deg,
        quality.max_angle_deg,
        quality.mean_min_angle_deg,
        quality.min_radius_ratio,
        quality.mean_radius_ratio
    );
    println!(
        "  spacing          efficiency {:.3}, edge length / spacing {:.2} to {:.2}",
        quality.spacing_efficiency, quality.min_length_ratio, quality.max_length_ratio
    );
    for summary in &run.summaries {
        let whom = match summary.domain {
            0 => "whole mesh".to_owned(),
            d => format!("domain {d}"),
        };
        println!(
            "  {whom:<16} min angle {:.2} deg ({:.2} away from sharp corners), p1/p5 {:.1}/{:.1}, \
             radius ratio mean {:.3}, tau {:.3}, edges in [0.7, 1.4] s {:.1} %, \
             {} below 30 deg ({} away from sharp corners)",
            summary.mesh.min_angle_deg,
            summary.min_angle_away_from_sharp_corners_deg,
            summary.min_angle_percentiles_deg[0],
            summary.min_angle_percentiles_deg[1],
            summary.mesh.mean_radius_ratio,
            summary.mesh.spacing_efficiency,
            100.0 * summary.edges_within_band,
            summary.triangles_below_bar,
            summary.triangles_below_bar_away_from_sharp_corners,
        );
        if summary.domain == 0 {
            println!(
                "  min angle bins   {:?} (5 degrees each)",
                summary.min_angle_histogram
            );
        }
    }
    if quality.degenerate_triangles + quality.inverted_triangles > 0 {
        println!(
            "  bad triangles    {} degenerate, {} inverted",
            quality.degenerate_triangles, quality.inverted_triangles
        );
    }
    if report.budget_exhausted {
        println!(
            "  node budget      exhausted ({} nodes)",
            run.options.max_nodes
        );
    }
    println!(
        "  stage times      validation {}, boundary {}, recovery {}, interior {}, smoothing {}, output {}",
        duration(times.validation),
        duration(times.boundary),
        duration(times.recovery),
        duration(times.interior),
        duration(times.smoothing),
        duration(times.output)
    );
    println!("  meshing time     {}", duration(times.total));
    println!("  reading time     {}", duration(run.seconds_reading));
    println!("  quality time     {}", duration(run.seconds_quality));
    if let (Some(output), Some(seconds)) = (&run.args.output, run.seconds_writing) {
        println!(
            "  written          {} in {}",
            output.display(),
            duration(seconds)
        );
    }
}

/// Seconds as "12.345 ms" below a tenth of a second, "1.234 s" above.
fn duration(seconds: f64) -> String {
    if seconds < 0.1 {
        format!("{:.3} ms", seconds * 1e3)
    } else {
        format!("{seconds:.3} s")
    }
}

/// The `--json` summary: one object, meshing time without file I/O. The
/// library's own types serialise themselves (the `serde` feature), so the
/// keys are the field names of [`Report`], [`Options`] and [`MeshQuality`].
#[derive(Serialize)]
struct JsonSummary<'a> {
    psmesh_version: &'static str,
    geometry: String,
    name: &'a str,
    output: Option<String>,
    /// Report.times.total: meshing alone, without reading or writing files.
    seconds_meshing: f64,
    #[serde(flatten)]
    report: &'a Report,
    seconds_reading: f64,
    seconds_quality: f64,
    seconds_writing: Option<f64>,
    options: &'a Options,
    quality: &'a MeshQuality,
    /// The whole mesh (domain 0) first, then one per domain.
    quality_summaries: &'a [QualitySummary],
}

impl<'a> JsonSummary<'a> {
    fn new(run: &'a Run<'a>) -> Self {
        Self {
            psmesh_version: env!("CARGO_PKG_VERSION"),
            geometry: run.args.geometry.display().to_string(),
            name: &run.name,
            output: run.args.output.as_ref().map(|p| p.display().to_string()),
            seconds_meshing: run.mesh.report.times.total,
            report: &run.mesh.report,
            seconds_reading: run.seconds_reading,
            seconds_quality: run.seconds_quality,
            seconds_writing: run.seconds_writing,
            options: &run.options,
            quality: &run.quality,
            quality_summaries: &run.summaries,
        }
    }
}
