//! `psmesh`: the command-line program.
//!
//! ```text
//! psmesh mesh GEOMETRY.json [-o OUT.{vtu,msh,node,disv,svg}]... [--format F]
//!             [--method quality] [--alpha A] [--smooth N] [--spacing-factor F]
//!             [--gradation G] [--renumber rcm] [--order 2] [--json] [--quiet] [writer options]
//! psmesh check GEOMETRY.json [--json]
//! psmesh info MESH.{vtu,msh,node} [--json]
//! psmesh --version
//! ```
//!
//! The library prints nothing; this program is where psmesh talks to people.
//! Exit status: 0 on success, 2 when the input is invalid (a geometry rule or
//! an option range is broken, the mesher refuses the input, or a mesh file
//! is malformed: the message on stderr names the rule and the place), 1 when
//! a file cannot be read or written, 130 / 143 when SIGINT / SIGTERM stopped
//! it. On any failure no partial output file is left behind: files are
//! written to a temporary file in the target's directory and renamed when
//! complete, and a signal during writing removes the temporary file. This
//! program installs the signal handlers; the library never does.

use std::fs;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use clap::{Parser, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use psmesh::export::{
    read_file, write_file_cancellable, DomainElevations, ExportError, Format, ShortFloat,
    SvgColoring, VtuEncoding, WriteOptions,
};
use psmesh::geometry::EdgeKind;
use psmesh::quality::{mesh_quality, quality_summaries, MeshQuality, QualitySummary};
use psmesh::{
    BoundaryMethod, Geometry, InteriorMethod, Mesh, MeshError, Options, Renumber, Report,
};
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
    /// Mesh a geometry (psmesh-geometry JSON, version 1), write it and print a summary.
    Mesh(Box<MeshArgs>),
    /// Validate a geometry and print what it holds, without meshing.
    Check(CheckArgs),
    /// Print the counts and the quality of a mesh file (.vtu, .msh, .node).
    Info(InfoArgs),
}

/// Options of `psmesh mesh`; each default is the library's [`Options::default`].
#[derive(Debug, clap::Args)]
struct MeshArgs {
    /// Geometry file in the psmesh-geometry JSON format, version 1.
    #[arg(value_name = "GEOMETRY.json")]
    geometry: PathBuf,

    /// Write the mesh to this file, in the format of its extension: .vtu (VTK),
    /// .msh (Gmsh 4.1), .node (Triangle: also .ele, .neigh, .poly), .disv
    /// (MODFLOW 6, one cell per triangle), .svg (picture). May be repeated.
    #[arg(short, long, value_name = "OUT")]
    output: Vec<PathBuf>,

    /// Write every output in this format, whatever its extension.
    #[arg(long, value_enum, value_name = "F")]
    format: Option<FormatArg>,

    /// Interior point method: psmesh's quality method, or the paper's (III.F).
    #[arg(long, value_enum, default_value_t = Method::Quality)]
    method: Method,

    /// Adjust parameter alpha of eq. (10), in [0.5, 2.0]; values in [0.5, 1.0] reproduce the paper.
    #[arg(long, value_name = "A", default_value_t = Options::default().alpha, allow_negative_numbers = true)]
    alpha: f64,

    /// Laplacian smoothing sweeps (eq. (14)), in [0, 1000]; 0 turns smoothing off.
    #[arg(long, value_name = "N", default_value_t = i64::from(Options::default().smoothing_iterations), allow_negative_numbers = true)]
    smooth: i64,

    /// Multiply every input spacing by F (> 0), as Gmsh's -clscale does.
    #[arg(long, value_name = "F", default_value_t = Options::default().spacing_factor, allow_negative_numbers = true)]
    spacing_factor: f64,

    /// Spacing gradation G: the spacing grows by at most G per unit length
    /// away from finer spacings (|grad h| <= G); 0 is off, otherwise in (0, 10].
    #[arg(long, value_name = "G", default_value_t = Options::default().gradation, allow_negative_numbers = true)]
    gradation: f64,

    /// Smallest angle, degrees, the quality method guarantees (its last
    /// refinement); 0 is off, otherwise in [20, 34].
    #[arg(long, value_name = "DEG", default_value_t = Options::default().min_angle, allow_negative_numbers = true)]
    min_angle: f64,

    /// A background mesh for the spacing field: a mesh file psmesh wrote
    /// (VTU, MSH or Triangle's .node/.ele) with the point array `spacing`;
    /// its spacing, linear in its triangles, joins the geometry's by the
    /// minimum (and replaces the geometry file's `spacing_fields`
    /// background mesh).
    #[arg(long, value_name = "MESH")]
    background: Option<PathBuf>,
    /// Print the spacing field at the point X,Y (user coordinates and
    /// units) after meshing; may be repeated.
    #[arg(long, value_name = "X,Y", value_parser = parse_point, allow_negative_numbers = true)]
    spacing_at: Vec<[f64; 2]>,

    /// Worker threads for the per-domain stages (0: one per core); the mesh
    /// is bitwise the same for any number.
    #[arg(
        long,
        value_name = "N",
        default_value_t = 0,
        allow_negative_numbers = true
    )]
    threads: i64,

    /// Mesh only these domains (comma-separated ids); the boundary is still
    /// the whole model's, so shared edges get the whole-model run's nodes.
    #[arg(
        long,
        value_name = "IDS",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    domains: Vec<i32>,

    /// How boundary points are placed along each edge.
    #[arg(long, value_enum, default_value_t = BoundaryArg::Equidistributed)]
    boundary: BoundaryArg,

    /// Degree of the interpolating B-splines of curved segments, in [1, 7].
    #[arg(long, value_name = "K", default_value_t = i64::from(Options::default().spline_degree), allow_negative_numbers = true)]
    spline_degree: i64,

    /// Curvature refinement: at least N boundary points per full turn of a
    /// curve (the spacing capped at 2 pi R / N); 0 turns it off.
    #[arg(long, value_name = "N", default_value_t = Options::default().min_points_per_turn, allow_negative_numbers = true)]
    min_points_per_turn: f64,

    /// Node numbering once the mesh is made: hilbert (the stages' order,
    /// the default), rcm (reverse Cuthill-McKee: small bandwidth for banded
    /// and skyline solvers) or none.
    #[arg(long, value_enum, default_value_t = RenumberArg::Hilbert)]
    renumber: RenumberArg,

    /// Element order: 1 (linear triangles) or 2 (6-node triangles, the
    /// mid-edge nodes of curved edges on their B-splines).
    #[arg(long, value_name = "K", default_value_t = i64::from(Options::default().element_order), allow_negative_numbers = true)]
    order: i64,

    /// Print one JSON object on stdout instead of the human summary.
    #[arg(long)]
    json: bool,

    /// No progress display on stderr (it only appears on a terminal, after about a second).
    #[arg(short, long)]
    quiet: bool,

    /// VTU data encoding: auto = ASCII up to 100,000 triangles, raw appended binary above.
    #[arg(long, value_enum, default_value_t = EncodingArg::Auto)]
    vtu_encoding: EncodingArg,

    /// Add per-triangle quality arrays to the VTU (min_angle, max_angle, radius_ratio, area).
    #[arg(long)]
    quality_arrays: bool,

    /// Leave the boundary edges (line cells) out of the VTU, e.g. for an OpenGeoSys bulk mesh.
    #[arg(long)]
    no_boundary_lines: bool,

    /// First index in Triangle files, 0 or 1.
    #[arg(
        long,
        value_name = "B",
        default_value_t = 1,
        allow_negative_numbers = true
    )]
    index_base: i64,

    /// Top elevation of the DISV grid: Z for every cell, or ID:Z for the cells of
    /// domain ID (repeat the option for each domain; default 1).
    #[arg(long, value_name = "Z|ID:Z", allow_hyphen_values = true)]
    top: Vec<String>,

    /// Bottom elevation of each DISV layer, top down (below --top, each below the one above):
    /// Z1,Z2,... for every cell, or ID:Z1,Z2,... for the cells of domain ID (one per layer;
    /// repeat the option for each domain; default 0). A Voronoi cell on an interface takes the
    /// elevations of the lowest domain id around its node.
    #[arg(long, value_name = "Z,...|ID:Z,...", allow_hyphen_values = true)]
    botm: Vec<String>,

    /// Number of DISV layers (as many --botm values; default: their count).
    #[arg(long, value_name = "N")]
    layers: Option<usize>,

    /// Domains whose DISV cells are active (IDOMAIN 1, the rest 0; default: every cell active).
    #[arg(long, value_name = "ID,...", value_delimiter = ',')]
    idomain: Vec<i32>,

    /// Write .disv outputs as the Voronoi dual (one cell per node) instead of one cell per triangle.
    #[arg(long)]
    voronoi: bool,

    /// What the SVG colours show.
    #[arg(long, value_enum, default_value_t = ColorArg::Domain)]
    svg_color: ColorArg,
}

/// Options of `psmesh check`.
#[derive(Debug, clap::Args)]
struct CheckArgs {
    /// Geometry file in the psmesh-geometry JSON format, version 1.
    #[arg(value_name = "GEOMETRY.json")]
    geometry: PathBuf,

    /// Multiply every input spacing by F for the expected triangle count.
    #[arg(
        long,
        value_name = "F",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    spacing_factor: f64,

    /// Print one JSON object on stdout instead of the human summary.
    #[arg(long)]
    json: bool,
}

/// Options of `psmesh info`.
#[derive(Debug, clap::Args)]
struct InfoArgs {
    /// A mesh file written by psmesh: .vtu, .msh (4.1 or 2.2) or .node (with .ele, .poly).
    #[arg(value_name = "MESH")]
    mesh: PathBuf,

    /// Print one JSON object on stdout instead of the human summary.
    #[arg(long)]
    json: bool,
}

/// Interior point methods selectable on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Method {
    /// The direct method (III.F.1, eq. (10) and eq. (11)).
    Direct,
    /// The pre-test method (III.F.2, eq. (12) and eq. (13)).
    Pretest,
    /// psmesh's quality method (the default): an equilateral lattice where the
    /// spacing is uniform, frontal-Delaunay placement elsewhere,
    /// worst-element smoothing and clean-up.
    Quality,
}

/// `--renumber` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum RenumberArg {
    /// The stages' numbering, along the Hilbert curve (the default).
    Hilbert,
    /// Reverse Cuthill-McKee.
    Rcm,
    /// No renumbering pass.
    None,
}

/// Boundary point methods selectable on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum BoundaryArg {
    /// Equidistributed in the spacing metric: pieces that match the spacing.
    Equidistributed,
    /// The paper's recursive midpoint insertion (eq. (5) and eq. (6)).
    Halving,
}

/// `--format` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum FormatArg {
    /// VTK XML unstructured grid.
    Vtu,
    /// Gmsh MSH 4.1 ASCII.
    Msh,
    /// Gmsh MSH 4.1 ASCII.
    Msh41,
    /// Gmsh MSH 2.2 ASCII.
    Msh22,
    /// Triangle .node/.ele/.neigh/.poly.
    Triangle,
    /// MODFLOW 6 DISV, one cell per triangle.
    Disv,
    /// MODFLOW 6 DISV, one cell per node (Voronoi dual).
    DisvVoronoi,
    /// SVG picture.
    Svg,
}

impl From<FormatArg> for Format {
    fn from(f: FormatArg) -> Self {
        match f {
            FormatArg::Vtu => Format::Vtu,
            FormatArg::Msh | FormatArg::Msh41 => Format::Msh41,
            FormatArg::Msh22 => Format::Msh22,
            FormatArg::Triangle => Format::Triangle,
            FormatArg::Disv => Format::Disv,
            FormatArg::DisvVoronoi => Format::DisvVoronoi,
            FormatArg::Svg => Format::Svg,
        }
    }
}

/// `--vtu-encoding` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum EncodingArg {
    /// ASCII up to 100,000 triangles, raw appended binary above.
    Auto,
    /// ASCII values.
    Ascii,
    /// Appended binary, base64 (well-formed XML).
    Base64,
    /// Appended binary, raw bytes (smallest, fastest).
    Raw,
}

/// `--svg-color` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ColorArg {
    /// One colour per domain.
    Domain,
    /// Radius ratio classes.
    Quality,
}

impl MeshArgs {
    /// The mesher options, range-checked here so the message names the flag
    /// and prints the value `%g`-style.
    fn options(&self) -> Result<Options, Failure> {
        let bad = |flag: &str, value: String, rule: &str| {
            Err(Failure::InvalidInput(format!(
                "invalid option {flag} {value}: {rule}"
            )))
        };
        if !(0..=1024).contains(&self.threads) {
            return bad(
                "--threads",
                self.threads.to_string(),
                "must be an integer in [0, 1024] (0: one per core)",
            );
        }
        if !(0..=1000).contains(&self.smooth) {
            return bad(
                "--smooth",
                self.smooth.to_string(),
                "must be an integer in [0, 1000]",
            );
        }
        let options = Options {
            method: match self.method {
                Method::Direct => InteriorMethod::Direct,
                Method::Pretest => InteriorMethod::PreTest,
                Method::Quality => InteriorMethod::Quality,
            },
            alpha: self.alpha,
            smoothing_iterations: self.smooth as u32,
            spacing_factor: self.spacing_factor,
            gradation: self.gradation,
            min_angle: self.min_angle,
            boundary_method: match self.boundary {
                BoundaryArg::Equidistributed => BoundaryMethod::Equidistributed,
                BoundaryArg::Halving => BoundaryMethod::Halving,
            },
            // Out of u32's range becomes 0, which validation refuses with the range.
            spline_degree: u32::try_from(self.spline_degree).unwrap_or(0),
            min_points_per_turn: self.min_points_per_turn,
            // Out of usize's range becomes a value validation refuses.
            threads: usize::try_from(self.threads).unwrap_or(usize::MAX),
            domains: self.domains.clone(),
            // Out of u32's range becomes 0, which validation refuses with the rule.
            element_order: u32::try_from(self.order).unwrap_or(0),
            renumber: match self.renumber {
                RenumberArg::Hilbert => Renumber::Hilbert,
                RenumberArg::Rcm => Renumber::Rcm,
                RenumberArg::None => Renumber::None,
            },
            ..Options::default()
        };
        if let Err(MeshError::InvalidOption { name, value, rule }) = options.validate() {
            let flag = match name {
                "spacing_factor" => "--spacing-factor".to_owned(),
                "smoothing_iterations" => "--smooth".to_owned(),
                "element_order" => "--order".to_owned(),
                other => format!("--{}", other.replace('_', "-")),
            };
            return bad(&flag, ShortFloat(value).to_string(), rule);
        }
        Ok(options)
    }

    fn write_options(&self) -> Result<WriteOptions, Failure> {
        if !(0..=1).contains(&self.index_base) {
            return Err(Failure::InvalidInput(format!(
                "invalid option --index-base {}: must be 0 or 1",
                self.index_base
            )));
        }
        let elevations = self.elevations()?;
        if let Some(layers) = self.layers {
            if layers != elevations.botm.len() {
                return Err(Failure::InvalidInput(format!(
                    "invalid option --layers {layers}: --botm gives {} bottom elevation(s), one per layer is needed",
                    elevations.botm.len()
                )));
            }
        }
        let options = WriteOptions {
            vtu_encoding: match self.vtu_encoding {
                EncodingArg::Auto => VtuEncoding::Auto,
                EncodingArg::Ascii => VtuEncoding::Ascii,
                EncodingArg::Base64 => VtuEncoding::Base64,
                EncodingArg::Raw => VtuEncoding::Raw,
            },
            quality: self.quality_arrays,
            boundary_lines: !self.no_boundary_lines,
            index_base: self.index_base as u32,
            top: elevations.top,
            botm: elevations.botm.first().copied().unwrap_or(0.0),
            layer_botm: if elevations.botm.len() > 1 {
                elevations.botm.clone()
            } else {
                Vec::new()
            },
            active_domains: self.idomain.clone(),
            svg_coloring: match self.svg_color {
                ColorArg::Domain => SvgColoring::Domain,
                ColorArg::Quality => SvgColoring::Quality,
            },
            domain_elevations: elevations.domains,
        };
        options
            .validate()
            .map_err(|e| Failure::InvalidInput(format!("invalid option: {e}")))?;
        Ok(options)
    }

    /// The DISV elevations of `--top` and `--botm`: the constants (top 1 and
    /// one bottom 0 when not given) and the domains' own. A domain given only
    /// a top or only bottoms takes the rest from the constants.
    fn elevations(&self) -> Result<Elevations, Failure> {
        let bad = |flag: &str, value: &str, rule: &str| {
            Failure::InvalidInput(format!("invalid option --{flag} {value}: {rule}"))
        };
        let number = |flag: &str, whole: &str, text: &str| -> Result<f64, Failure> {
            text.trim()
                .parse::<f64>()
                .map_err(|_| bad(flag, whole, &format!("`{}` is not a number", text.trim())))
        };
        // "ID:rest" -> (Some(ID), rest); a plain value -> (None, value).
        let split = |flag: &str, value: &str| -> Result<(Option<i32>, String), Failure> {
            match value.split_once(':') {
                Some((id, rest)) => id
                    .trim()
                    .parse::<i32>()
                    .map(|id| (Some(id), rest.to_owned()))
                    .map_err(|_| {
                        bad(
                            flag,
                            value,
                            &format!("domain id `{}` is not an integer", id.trim()),
                        )
                    }),
                None => Ok((None, value.to_owned())),
            }
        };
        let mut top = None;
        let mut botm = Vec::new();
        let mut domain_top: Vec<(i32, f64)> = Vec::new();
        let mut domain_botm: Vec<(i32, Vec<f64>)> = Vec::new();
        for value in &self.top {
            let (id, rest) = split("top", value)?;
            let z = number("top", value, &rest)?;
            match id {
                None if top.is_some() => {
                    return Err(bad("top", value, "the top of every cell is given twice"))
                }
                None => top = Some(z),
                Some(id) if domain_top.iter().any(|&(d, _)| d == id) => {
                    return Err(bad(
                        "top",
                        value,
                        &format!("the top of domain {id} is given twice"),
                    ))
                }
                Some(id) => domain_top.push((id, z)),
            }
        }
        for value in &self.botm {
            let (id, rest) = split("botm", value)?;
            let list = rest
                .split(',')
                .map(|z| number("botm", value, z))
                .collect::<Result<Vec<f64>, Failure>>()?;
            match id {
                None => botm.extend(list),
                Some(id) if domain_botm.iter().any(|(d, _)| *d == id) => {
                    return Err(bad(
                        "botm",
                        value,
                        &format!("the bottoms of domain {id} are given twice"),
                    ))
                }
                Some(id) => domain_botm.push((id, list)),
            }
        }
        let top = top.unwrap_or(WriteOptions::default().top);
        if botm.is_empty() {
            botm.push(WriteOptions::default().botm);
        }
        let mut ids: Vec<i32> = domain_top
            .iter()
            .map(|&(d, _)| d)
            .chain(domain_botm.iter().map(|(d, _)| *d))
            .collect();
        ids.sort_unstable();
        ids.dedup();
        let domains = ids
            .into_iter()
            .map(|domain| DomainElevations {
                domain,
                top: domain_top
                    .iter()
                    .find(|&&(d, _)| d == domain)
                    .map_or(top, |&(_, z)| z),
                botm: domain_botm
                    .iter()
                    .find(|(d, _)| *d == domain)
                    .map_or_else(|| botm.clone(), |(_, list)| list.clone()),
            })
            .collect();
        Ok(Elevations { top, botm, domains })
    }

    /// Each output with its format: `--format`, else the extension.
    fn outputs(&self) -> Result<Vec<(PathBuf, Format)>, Failure> {
        self.output
            .iter()
            .map(|path| {
                let format = match self.format {
                    Some(f) => Format::from(f),
                    None => Format::from_path(path).ok_or_else(|| {
                        Failure::InvalidInput(format!(
                            "cannot write {}: the output format follows the file extension \
                             (.vtu, .msh, .node, .disv, .svg) or --format",
                            path.display()
                        ))
                    })?,
                };
                let format = match format {
                    Format::Disv if self.voronoi => Format::DisvVoronoi,
                    other => other,
                };
                Ok((path.clone(), format))
            })
            .collect()
    }
}

/// The DISV elevations of the command line (`--top`, `--botm`).
struct Elevations {
    /// Top of every cell not in a listed domain.
    top: f64,
    /// Bottom of each layer of those cells, top down.
    botm: Vec<f64>,
    /// The listed domains' own elevations.
    domains: Vec<DomainElevations>,
}

/// Why the program stops; decides the exit status.
enum Failure {
    /// The input breaks a rule: exit status 2.
    InvalidInput(String),
    /// A file could not be read or written, or anything else: exit status 1.
    Io(String),
    /// A signal stopped a write: exit status 128 + the signal number.
    Signal(String, u8),
}

impl Failure {
    fn exit_code(&self) -> ExitCode {
        match self {
            Failure::InvalidInput(_) => ExitCode::from(2),
            Failure::Io(_) => ExitCode::from(1),
            Failure::Signal(_, code) => ExitCode::from(*code),
        }
    }

    fn message(&self) -> &str {
        match self {
            Failure::InvalidInput(message) | Failure::Io(message) | Failure::Signal(message, _) => {
                message
            }
        }
    }
}

/// What SIGINT and SIGTERM do: exit at once (130 / 143) while no file is
/// being written, else raise `cancel` so the writer stops and removes its
/// temporary file, and remember which signal came.
struct Signals {
    /// True while no temporary file exists.
    idle: Arc<AtomicBool>,
    /// Raised by either signal.
    cancel: Arc<AtomicBool>,
    /// The number of the last signal received (0: none).
    which: Arc<AtomicUsize>,
}

impl Signals {
    fn install() -> Signals {
        use signal_hook::consts::{SIGINT, SIGTERM};
        let signals = Signals {
            idle: Arc::new(AtomicBool::new(true)),
            cancel: Arc::new(AtomicBool::new(false)),
            which: Arc::new(AtomicUsize::new(0)),
        };
        for signal in [SIGINT, SIGTERM] {
            // Registration only fails for forbidden signals, which these are not;
            // without handlers the default action (terminate) still leaves no
            // partial file under the final name.
            let _ = signal_hook::flag::register_usize(
                signal,
                Arc::clone(&signals.which),
                signal as usize,
            );
            let _ = signal_hook::flag::register(signal, Arc::clone(&signals.cancel));
            let _ = signal_hook::flag::register_conditional_shutdown(
                signal,
                128 + signal,
                Arc::clone(&signals.idle),
            );
        }
        signals
    }
}

/// A spinner on stderr for work that takes more than about a second; never
/// shown when stderr is not a terminal or with --quiet.
struct Progress {
    bar: Option<ProgressBar>,
}

impl Progress {
    fn start(enabled: bool, message: String) -> Progress {
        if !enabled || !std::io::stderr().is_terminal() {
            return Progress { bar: None };
        }
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
        if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} ({elapsed})") {
            bar.set_style(style);
        }
        bar.set_message(message);
        let shown = bar.clone();
        std::thread::spawn(move || {
            std::thread::sleep(Duration::from_secs(1));
            if !shown.is_finished() {
                shown.set_draw_target(ProgressDrawTarget::stderr());
                shown.enable_steady_tick(Duration::from_millis(120));
            }
        });
        Progress { bar: Some(bar) }
    }

    fn message(&self, message: String) {
        if let Some(bar) = &self.bar {
            bar.set_message(message);
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Mesh(args) => run_mesh(args, &Signals::install()),
        Command::Check(args) => run_check(args),
        Command::Info(args) => run_info(args),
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

/// Reads and parses a geometry file: exit 1 when unreadable, 2 when invalid.
fn read_geometry(path: &Path) -> Result<Geometry, Failure> {
    let shown = path.display();
    let bytes = fs::read(path).map_err(|e| Failure::Io(format!("cannot read {shown}: {e}")))?;
    let text = String::from_utf8(bytes).map_err(|e| {
        Failure::InvalidInput(format!(
            "invalid geometry {shown}: not UTF-8 text (byte {} is invalid)",
            e.utf8_error().valid_up_to()
        ))
    })?;
    let mut geometry = Geometry::from_json_str(&text)
        .map_err(|e| Failure::InvalidInput(format!("invalid geometry {shown}: {e}")))?;
    // A background mesh file of `spacing_fields`, relative to the geometry.
    if let Some(file) = &mut geometry.caller_fields.background_mesh_file {
        if file.is_relative() {
            if let Some(dir) = path.parent() {
                *file = dir.join(&*file);
            }
        }
    }
    Ok(geometry)
}

/// Reads the background mesh of `--background` (or of the geometry's
/// `spacing_fields`) into `geometry`: exit 1 when unreadable, 2 when invalid.
fn read_background(geometry: &mut Geometry, flag: Option<&Path>) -> Result<(), Failure> {
    if let Some(path) = flag {
        geometry.caller_fields.background_mesh_file = Some(path.to_path_buf());
    }
    psmesh::export::read_background_mesh_file(geometry).map_err(|e| match e {
        psmesh::GeometryError::Io { path, message } => {
            Failure::Io(format!("cannot read background mesh {path}: {message}"))
        }
        other => Failure::InvalidInput(format!("invalid background mesh: {other}")),
    })
}

/// A point `X,Y` of `--spacing-at`.
fn parse_point(text: &str) -> Result<[f64; 2], String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    match parts.as_slice() {
        [x, y] => match (x.parse::<f64>(), y.parse::<f64>()) {
            (Ok(x), Ok(y)) if x.is_finite() && y.is_finite() => Ok([x, y]),
            _ => Err(format!("{text:?}: X and Y must be finite numbers")),
        },
        _ => Err(format!("{text:?}: expected X,Y")),
    }
}

fn run_mesh(args: &MeshArgs, signals: &Signals) -> Result<(), Failure> {
    let geometry_path = args.geometry.display();
    let options = args.options()?;
    let write_options = args.write_options()?;
    let outputs = args.outputs()?;
    let started = Instant::now();
    let mut geometry = read_geometry(&args.geometry)?;
    read_background(&mut geometry, args.background.as_deref())?;
    let seconds_reading = started.elapsed().as_secs_f64();

    // Fail before meshing, not after, when an output cannot be placed.
    for (output, _) in &outputs {
        check_output_directory(output)?;
    }

    let progress = Progress::start(!args.quiet, format!("meshing {geometry_path}"));
    let mesh = psmesh::generate(&geometry, &options).map_err(|e| mesh_failure(&geometry_path, e));
    let mesh = match mesh {
        Ok(mesh) => mesh,
        Err(failure) => {
            progress.finish();
            return Err(failure);
        }
    };
    if mesh.report.budget_exhausted {
        progress.finish();
        eprintln!(
            "psmesh: warning: the node budget ({} nodes) stopped point insertion; the mesh is coarser than the spacing asks",
            options.max_nodes
        );
    }

    let seconds_writing = if outputs.is_empty() {
        None
    } else {
        let started = Instant::now();
        for (output, format) in &outputs {
            progress.message(format!("writing {}", output.display()));
            signals.idle.store(false, Ordering::SeqCst);
            let result = write_file_cancellable(
                &mesh,
                output,
                *format,
                &write_options,
                Some(&signals.cancel),
            );
            signals.idle.store(true, Ordering::SeqCst);
            if let Err(error) = result {
                progress.finish();
                return Err(write_failure(output, *format, error, signals));
            }
            // A signal that came after the last check: the file is complete, stop now.
            if signals.cancel.load(Ordering::SeqCst) {
                progress.finish();
                return Err(signal_failure(signals, output));
            }
            if *format == Format::DisvVoronoi {
                let bent = psmesh::export::voronoi_dual(&mesh).map_or(0, |grid| grid.bent_faces);
                if bent > 0 {
                    eprintln!(
                        "psmesh: warning: {}: {bent} face(s) of the Voronoi dual stay bent at an edge midpoint (slivers); MODFLOW 6 counts the first of the two edges only",
                        output.display()
                    );
                }
            }
        }
        Some(started.elapsed().as_secs_f64())
    };
    progress.finish();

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
    let spacing_at: Vec<[f64; 3]> = match run.mesh.spacing_field.as_ref() {
        Some(field) => args
            .spacing_at
            .iter()
            .map(|&[x, y]| [x, y, field.at_user(x, y)])
            .collect(),
        None => Vec::new(),
    };
    if args.json {
        let summary = JsonSummary::new(&run);
        let mut value = serde_json::to_value(&summary)
            .map_err(|e| Failure::Io(format!("cannot format the JSON summary: {e}")))?;
        if let (Some(object), false) = (value.as_object_mut(), spacing_at.is_empty()) {
            object.insert("spacing_at".into(), serde_json::json!(spacing_at));
        }
        let text = serde_json::to_string_pretty(&value)
            .map_err(|e| Failure::Io(format!("cannot format the JSON summary: {e}")))?;
        println!("{text}");
    } else {
        print_human_summary(&run);
        for [x, y, h] in spacing_at {
            println!("  spacing at ({x}, {y}): {h}");
        }
    }
    Ok(())
}

fn signal_failure(signals: &Signals, output: &Path) -> Failure {
    let signal = signals.which.load(Ordering::SeqCst);
    let name = if signal == signal_hook::consts::SIGTERM as usize {
        "SIGTERM"
    } else {
        "SIGINT"
    };
    Failure::Signal(
        format!(
            "stopped by {name} while writing {}; its temporary file was removed",
            output.display()
        ),
        (128 + signal.clamp(1, 127)) as u8,
    )
}

fn write_failure(output: &Path, format: Format, error: ExportError, signals: &Signals) -> Failure {
    match error {
        ExportError::Cancelled(_) => signal_failure(signals, output),
        ExportError::Io { .. } | ExportError::Stream(_) => Failure::Io(error.to_string()),
        // A mesh psmesh made breaks an invariant a writer needs: a bug, not the user's input.
        ExportError::InconsistentMesh(_) => Failure::Io(format!(
            "cannot write {} as {format}: {error} (this is a bug in psmesh; please report it)",
            output.display()
        )),
        other => Failure::InvalidInput(format!("cannot write {}: {other}", output.display())),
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
        MeshError::InvalidOption { name, value, rule } => {
            format!("invalid option {name} {}: {rule}", ShortFloat(value))
        }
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
        "  options          method {}, boundary {:?}, alpha {}, smoothing sweeps {}, spacing factor {}",
        run.options.method.name(),
        run.options.boundary_method,
        ShortFloat(run.options.alpha),
        run.options.smoothing_iterations,
        ShortFloat(run.options.spacing_factor)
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
    if report.guarantee_left > 0 {
        println!(
            "  guarantee        {} triangles left below the angle bar: a feature below 1/1024 of the spacing, or an interface segment that could not be split on both sides",
            report.guarantee_left
        );
    }
    println!("  lost edges       {}", report.lost_edges);
    println!(
        "  pseudo-points    {} added, {} removed, {} left",
        report.pseudo_points_added, report.pseudo_points_removed, report.pseudo_points_left
    );
    println!(
        "  smoothing        {} moves, {} refused; {} flips",
        report.smoothing_moves, report.smoothing_refused, report.flips
    );
    println!(
        "  numbering        {}: bandwidth {} (was {}), profile {} (was {})",
        run.options.renumber.name(),
        report.bandwidth,
        report.bandwidth_before,
        report.profile,
        report.profile_before
    );
    if report.mid_edge_nodes > 0 {
        println!(
            "  order 2          {} mid-edge nodes, {} pulled towards their chord, min scaled Jacobian {:.4}",
            report.mid_edge_nodes,
            report.mid_edge_nodes_pulled,
            psmesh::fe::order2::min_scaled_jacobian(&run.mesh, 0).unwrap_or(f64::NAN)
        );
        for summary in run.summaries.iter().filter(|s| s.domain != 0) {
            if let Some(worst) = psmesh::fe::order2::min_scaled_jacobian(&run.mesh, summary.domain)
            {
                println!(
                    "  domain {:<9} min scaled Jacobian {worst:.4}",
                    summary.domain
                );
            }
        }
    }
    if report.curved_segments > 0 {
        println!(
            "  curves           {} curved segments on B-splines",
            report.curved_segments
        );
    }
    if report.line_splits + report.ring_splits + report.crossing_nodes + report.clipped_pieces > 0 {
        println!(
            "  topology         {} line splits, {} ring edge splits, {} crossing nodes, {} clipped pieces",
            report.line_splits, report.ring_splits, report.crossing_nodes, report.clipped_pieces
        );
    }
    print_quality(&run.quality);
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
    if report.budget_exhausted {
        println!(
            "  node budget      exhausted ({} nodes)",
            run.options.max_nodes
        );
    }
    println!(
        "  stage times      validation {}, boundary {}, recovery {}, field {}, interior {}, smoothing {}, output {}",
        duration(times.validation),
        duration(times.boundary),
        duration(times.recovery),
        duration(times.field),
        duration(times.interior),
        duration(times.smoothing),
        duration(times.output)
    );
    println!("  meshing time     {}", duration(times.total));
    println!("  reading time     {}", duration(run.seconds_reading));
    println!("  quality time     {}", duration(run.seconds_quality));
    if let Some(seconds) = run.seconds_writing {
        let names: Vec<String> = run
            .args
            .output
            .iter()
            .map(|p| p.display().to_string())
            .collect();
        println!(
            "  written          {} in {}",
            names.join(", "),
            duration(seconds)
        );
    }
}

fn print_quality(quality: &MeshQuality) {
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
    if quality.degenerate_triangles + quality.inverted_triangles > 0 {
        println!(
            "  bad triangles    {} degenerate, {} inverted",
            quality.degenerate_triangles, quality.inverted_triangles
        );
    }
}

/// What `psmesh check` found in a geometry.
#[derive(Serialize)]
struct CheckSummary {
    geometry: String,
    name: String,
    valid: bool,
    points: usize,
    referenced_points: usize,
    domains: Vec<CheckDomain>,
    total_area: f64,
    graph_edges: usize,
    boundary_edges: usize,
    shared_edges: usize,
    embedded_points: usize,
    embedded_lines: usize,
    embedded_segments: usize,
    curved_edges: usize,
    curved_segments: usize,
    closed_curves: usize,
    special_corner_points: Vec<u32>,
    line_splits: usize,
    ring_splits: usize,
    crossing_nodes: usize,
    clipped_pieces: usize,
    min_spacing: f64,
    max_spacing: f64,
    expected_triangles: u64,
    bounding_box: [f64; 4],
}

#[derive(Serialize)]
struct CheckDomain {
    id: i32,
    rings: Vec<usize>,
    reversed_rings: usize,
    area: f64,
    expected_triangles: u64,
}

fn run_check(args: &CheckArgs) -> Result<(), Failure> {
    let shown = args.geometry.display();
    if !(args.spacing_factor.is_finite() && args.spacing_factor > 0.0) {
        return Err(Failure::InvalidInput(format!(
            "invalid option --spacing-factor {}: must be finite and > 0",
            ShortFloat(args.spacing_factor)
        )));
    }
    let mut geometry = read_geometry(&args.geometry)?;
    read_background(&mut geometry, None)?;
    let valid = geometry
        .validate()
        .map_err(|e| Failure::InvalidInput(format!("invalid geometry {shown}: {e}")))?;

    // The segmentation of the boundary (III.C), as the mesher uses it.
    let segmentation = &valid.segmentation;
    let special = segmentation.special_points.clone();
    let curved_segments = segmentation.curved.len();
    let closed_curves = segmentation.curved.iter().filter(|c| c.closed).count();

    let point = |i: u32| valid.points[i as usize];
    let origin = valid.min;
    let factor = args.spacing_factor;
    let mut domains = Vec::new();
    let mut min_spacing = f64::INFINITY;
    let mut max_spacing: f64 = 0.0;
    let mut referenced = vec![false; valid.points.len()];
    for domain in &valid.domains {
        let mut area = 0.0;
        // Mean of 1/s^2 along the rings, weighted by edge length (eq. (5) and eq. (6)
        // interpolate the spacing linearly along edges).
        let (mut weighted, mut length) = (0.0, 0.0);
        for ring in &domain.rings {
            let k = ring.points.len();
            for j in 0..k {
                let (a, b) = (point(ring.points[j]), point(ring.points[(j + 1) % k]));
                referenced[ring.points[j] as usize] = true;
                let (ax, ay, bx, by) = (
                    a.x - origin[0],
                    a.y - origin[1],
                    b.x - origin[0],
                    b.y - origin[1],
                );
                area += 0.5 * (ax * by - bx * ay);
                let l = (bx - ax).hypot(by - ay);
                let (sa, sb) = (a.spacing * factor, b.spacing * factor);
                weighted += l / (sa * sb);
                length += l;
                min_spacing = min_spacing.min(a.spacing);
                max_spacing = max_spacing.max(a.spacing);
            }
        }
        let inverse_square = if length > 0.0 { weighted / length } else { 0.0 };
        // An equilateral triangle of edge s has area sqrt(3)/4 s^2.
        let expected = (area * inverse_square / (3f64.sqrt() / 4.0))
            .round()
            .max(0.0) as u64;
        domains.push(CheckDomain {
            id: domain.id,
            rings: domain.rings.iter().map(|r| r.points.len()).collect(),
            reversed_rings: domain.rings.iter().filter(|r| r.reversed).count(),
            area,
            expected_triangles: expected,
        });
    }
    for &p in &valid.embedded_points {
        referenced[p as usize] = true;
    }
    for e in &valid.edges {
        referenced[e.a as usize] = true;
        referenced[e.b as usize] = true;
        for p in [e.a, e.b] {
            min_spacing = min_spacing.min(point(p).spacing);
            max_spacing = max_spacing.max(point(p).spacing);
        }
    }
    let embedded_segments = valid
        .edges
        .iter()
        .filter(|e| matches!(e.kind, EdgeKind::Embedded { .. }))
        .count();
    let summary = CheckSummary {
        geometry: shown.to_string(),
        name: geometry.name.clone(),
        valid: true,
        points: geometry.points.len(),
        referenced_points: referenced.iter().filter(|&&r| r).count(),
        total_area: domains.iter().map(|d| d.area).sum(),
        expected_triangles: domains.iter().map(|d| d.expected_triangles).sum(),
        domains,
        graph_edges: valid.edges.len(),
        boundary_edges: valid.edges.iter().filter(|e| e.uses.len() == 1).count(),
        shared_edges: valid.edges.iter().filter(|e| e.uses.len() == 2).count(),
        embedded_points: valid.embedded_points.len(),
        embedded_lines: valid
            .repaired
            .as_ref()
            .unwrap_or(&geometry)
            .embedded
            .lines
            .len(),
        embedded_segments,
        curved_edges: valid.curved_edges,
        curved_segments,
        closed_curves,
        special_corner_points: special,
        line_splits: valid.line_splits.len(),
        ring_splits: valid.ring_splits.len(),
        crossing_nodes: valid.crossing_node_positions().len(),
        clipped_pieces: valid.clipped_pieces.len(),
        min_spacing: if min_spacing.is_finite() {
            min_spacing
        } else {
            0.0
        },
        max_spacing,
        bounding_box: [valid.min[0], valid.min[1], valid.max[0], valid.max[1]],
    };
    if args.json {
        let text = serde_json::to_string_pretty(&summary)
            .map_err(|e| Failure::Io(format!("cannot format the JSON summary: {e}")))?;
        println!("{text}");
        return Ok(());
    }
    let s = &summary;
    let title = if s.name.is_empty() {
        String::new()
    } else {
        format!(" ({})", s.name)
    };
    println!(
        "psmesh {}: {}{title} is valid",
        env!("CARGO_PKG_VERSION"),
        s.geometry
    );
    println!(
        "  points           {} ({} used by rings and embedded features)",
        s.points, s.referenced_points
    );
    println!(
        "  bounding box     x {} to {}, y {} to {}",
        ShortFloat(s.bounding_box[0]),
        ShortFloat(s.bounding_box[2]),
        ShortFloat(s.bounding_box[1]),
        ShortFloat(s.bounding_box[3])
    );
    println!("  domains          {}", s.domains.len());
    for d in &s.domains {
        let rings: Vec<String> = d.rings.iter().map(|n| n.to_string()).collect();
        println!(
            "    domain {:<8} {} ring(s) of {} points{}, area {}, about {} triangles",
            d.id,
            d.rings.len(),
            rings.join(" + "),
            if d.reversed_rings > 0 {
                format!(" ({} given the other way round)", d.reversed_rings)
            } else {
                String::new()
            },
            ShortFloat(d.area),
            d.expected_triangles
        );
    }
    println!(
        "  edges            {} in the edge graph: {} on the boundary, {} shared by two domains, {} embedded",
        s.graph_edges, s.boundary_edges, s.shared_edges, s.embedded_segments
    );
    println!(
        "  embedded         {} points, {} lines ({} segments)",
        s.embedded_points, s.embedded_lines, s.embedded_segments
    );
    println!(
        "  curved           {} edges in {} segments ({} closed curves); meshed as straight chords for now",
        s.curved_edges, s.curved_segments, s.closed_curves
    );
    if s.line_splits + s.ring_splits + s.crossing_nodes + s.clipped_pieces > 0 {
        println!(
            "  repaired         {} line splits, {} ring edge splits, {} crossing nodes, {} clipped pieces (places below count the points added)",
            s.line_splits, s.ring_splits, s.crossing_nodes, s.clipped_pieces
        );
    }
    let corners: Vec<String> = s
        .special_corner_points
        .iter()
        .map(|p| p.to_string())
        .collect();
    println!(
        "  corner points    {} where 3 or more edges meet{}{}",
        corners.len(),
        if corners.is_empty() { "" } else { ": points " },
        corners.join(", ")
    );
    println!(
        "  spacing          {} to {}",
        ShortFloat(s.min_spacing),
        ShortFloat(s.max_spacing)
    );
    println!(
        "  expected         about {} triangles (area / equilateral triangles of the ring spacing)",
        s.expected_triangles
    );
    Ok(())
}

/// What `psmesh info` found in a mesh file.
#[derive(Serialize)]
struct InfoSummary {
    file: String,
    nodes: usize,
    triangles: usize,
    boundary_edges: usize,
    domains: Vec<(i32, usize)>,
    has_spacing: bool,
    quality: MeshQuality,
}

fn run_info(args: &InfoArgs) -> Result<(), Failure> {
    let read = read_file(&args.mesh).map_err(|e| {
        if e.is_io() {
            Failure::Io(e.to_string())
        } else {
            Failure::InvalidInput(format!("cannot read {}: {e}", args.mesh.display()))
        }
    })?;
    let mut domains: Vec<(i32, usize)> = Vec::new();
    for &d in &read.triangle_domain {
        match domains.iter_mut().find(|(id, _)| *id == d) {
            Some(entry) => entry.1 += 1,
            None => domains.push((d, 1)),
        }
    }
    domains.sort_unstable();
    let has_spacing = read.node_spacing.len() == read.nodes.len() && !read.nodes.is_empty();
    let boundary_edges = read.boundary_edges.len();
    let mut mesh = Mesh::from(read);
    if !has_spacing {
        // The spacing measures need a spacing per node; without one they read 0.
        mesh.node_spacing = vec![0.0; mesh.nodes.len()];
    }
    let quality = mesh_quality(&mesh);
    let summary = InfoSummary {
        file: args.mesh.display().to_string(),
        nodes: mesh.nodes.len(),
        triangles: mesh.triangles.len(),
        boundary_edges,
        domains,
        has_spacing,
        quality,
    };
    if args.json {
        let text = serde_json::to_string_pretty(&summary)
            .map_err(|e| Failure::Io(format!("cannot format the JSON summary: {e}")))?;
        println!("{text}");
        return Ok(());
    }
    println!("psmesh {}: {}", env!("CARGO_PKG_VERSION"), summary.file);
    println!("  nodes            {}", summary.nodes);
    println!("  triangles        {}", summary.triangles);
    println!("  boundary edges   {}", summary.boundary_edges);
    let domains: Vec<String> = summary
        .domains
        .iter()
        .map(|(id, n)| format!("{id} ({n} triangles)"))
        .collect();
    println!("  domains          {}", domains.join(", "));
    println!(
        "  area             {}",
        ShortFloat(summary.quality.total_area)
    );
    print_quality(&summary.quality);
    if !has_spacing {
        println!("  (no spacing in the file: spacing measures are 0)");
    }
    Ok(())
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
    /// Every `-o` file, in order (`output` is the first).
    outputs: Vec<String>,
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
            output: run.args.output.first().map(|p| p.display().to_string()),
            outputs: run
                .args
                .output
                .iter()
                .map(|p| p.display().to_string())
                .collect(),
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
