//! Writing meshes to files, one module per format, and reading psmesh's own
//! files back.
//!
//! | module | format | extension | readers checked |
//! | --- | --- | --- | --- |
//! | [`vtu`] | VTK XML unstructured grid, ASCII or appended binary (raw, base64) | `.vtu` | VTK/ParaView, meshio, [`read_vtu`] |
//! | [`gmsh`] | Gmsh MSH 4.1 and 2.2, ASCII | `.msh` | gmsh, meshio, [`read_msh`] |
//! | [`triangle`] | Shewchuk's Triangle `.node`/`.ele`/`.neigh`/`.poly` | `.node` | [`read_triangle`] |
//! | [`modflow`] | MODFLOW 6 DISV, one cell per triangle or the Voronoi dual | `.disv` | FloPy |
//! | [`svg`] | SVG picture coloured by domain or element quality | `.svg` | any XML parser, browsers |
//!
//! Every writer carries the domain id of each element and the boundary
//! edges ([`Mesh::boundary_edges`]), streams through a [`BufWriter`] (a mesh
//! of millions of triangles is never held twice in memory), checks the mesh
//! first and writes nothing when a check fails. [`write_file`] writes to a
//! temporary file in the target's directory and renames it onto the target
//! only when everything was written, so a failed or cancelled write never
//! leaves a partial file. Readers report a malformed file as an error value,
//! never a panic. Nothing here prints.

use std::collections::HashMap;
use std::fmt;
use std::fs;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use crate::mesh::Mesh;

mod background;
pub mod gmsh;
pub mod modflow;
pub mod svg;
pub mod triangle;
pub mod vtu;

pub use background::{read_background_mesh, read_background_mesh_file};
pub use gmsh::{read_msh, read_msh_file, write_msh, MshVersion};
pub use modflow::{point_source_shares, voronoi_dual, write_disv, DualGrid, PointSource};
pub use svg::{write_svg, SvgColoring};
pub use triangle::{read_triangle, write_triangle_files, TriangleFiles};
pub use vtu::{read_vtu, read_vtu_file, write_vtu, write_vtu_file, write_vtu_with, VtuEncoding};

/// A file format psmesh writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Format {
    /// VTK XML unstructured grid (`.vtu`).
    Vtu,
    /// Gmsh MSH 4.1, ASCII (`.msh`, the default for that extension).
    Msh41,
    /// Gmsh MSH 2.2, ASCII (legacy readers).
    Msh22,
    /// Triangle's `.node`, `.ele`, `.neigh` and `.poly` files (named after `.node`).
    Triangle,
    /// MODFLOW 6 DISV, one cell per triangle (`.disv`).
    Disv,
    /// MODFLOW 6 DISV, one cell per node: the Voronoi dual of the mesh.
    DisvVoronoi,
    /// SVG picture (`.svg`).
    Svg,
}

impl Format {
    /// Every format, in the order of the C ABI's `PSM_FORMAT_*` numbers (1, 2, ...).
    pub const ALL: [Format; 7] = [
        Format::Vtu,
        Format::Msh41,
        Format::Msh22,
        Format::Triangle,
        Format::Disv,
        Format::DisvVoronoi,
        Format::Svg,
    ];

    /// The format a file name asks for by its extension (case-insensitive):
    /// `.vtu`, `.msh` (MSH 4.1), `.node` (Triangle), `.disv` (one cell per
    /// triangle), `.svg`. `None` for any other name.
    pub fn from_path(path: &Path) -> Option<Format> {
        let extension = path.extension()?.to_str()?.to_ascii_lowercase();
        match extension.as_str() {
            "vtu" => Some(Format::Vtu),
            "msh" => Some(Format::Msh41),
            "node" => Some(Format::Triangle),
            "disv" => Some(Format::Disv),
            "svg" => Some(Format::Svg),
            _ => None,
        }
    }

    /// The short name used by the CLI's `--format` and in messages.
    pub fn name(self) -> &'static str {
        match self {
            Format::Vtu => "vtu",
            Format::Msh41 => "msh41",
            Format::Msh22 => "msh22",
            Format::Triangle => "triangle",
            Format::Disv => "disv",
            Format::DisvVoronoi => "disv-voronoi",
            Format::Svg => "svg",
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Choices of the writers; [`WriteOptions::default`] documents each default.
#[derive(Debug, Clone, PartialEq)]
pub struct WriteOptions {
    /// VTU data encoding. Default: [`VtuEncoding::Auto`] (ASCII up to
    /// 100,000 triangles, raw appended binary above).
    pub vtu_encoding: VtuEncoding,
    /// Add per-triangle quality cell arrays to the VTU (`min_angle`,
    /// `max_angle`, `radius_ratio`, `area`). Default: false.
    pub quality: bool,
    /// Write the boundary edges as line cells after the triangles in the VTU
    /// (an OpenGeoSys bulk mesh wants them left out). Default: true.
    pub boundary_lines: bool,
    /// First index in Triangle files (0 or 1). Default: 1, as Triangle writes.
    pub index_base: u32,
    /// Elevation of the top of the single DISV layer. Default: 1.0.
    pub top: f64,
    /// Elevation of the bottom of the single DISV layer (< `top`). Default: 0.0.
    pub botm: f64,
    /// Bottom elevations of the DISV layers, top down, each below the one
    /// above and the first below `top` (NLAY is their count; `botm` is then
    /// unused). Empty: one layer from `top` to `botm`. Default: empty.
    pub layer_botm: Vec<f64>,
    /// Domain ids whose cells are active in every DISV layer (IDOMAIN 1);
    /// every other cell gets IDOMAIN 0. A Voronoi cell is active when one of
    /// its node's triangles is. Empty: no IDOMAIN array, every cell active.
    /// Default: empty.
    pub active_domains: Vec<i32>,
    /// What the SVG picture's colours show. Default: [`SvgColoring::Domain`].
    pub svg_coloring: SvgColoring,
    /// DISV elevations of single domains, overriding `top` and
    /// `botm`/`layer_botm` for the cells of each listed domain (at most one
    /// entry per domain, each with one bottom per layer). A cell belongs to
    /// one domain: a triangle to its own, a Voronoi cell to the lowest id of
    /// its node's triangles (a node on an interface takes the lower domain's
    /// elevations). With an entry, TOP and BOTM are written per cell
    /// (INTERNAL) instead of CONSTANT. Default: empty.
    pub domain_elevations: Vec<DomainElevations>,
}

/// The DISV elevations of one domain's cells ([`WriteOptions::domain_elevations`]).
#[derive(Debug, Clone, PartialEq)]
pub struct DomainElevations {
    /// The domain id.
    pub domain: i32,
    /// Elevation of the top of layer 1.
    pub top: f64,
    /// Bottom elevation of each layer, top down: as many as the grid's
    /// layers, each below the one above, the first below `top`.
    pub botm: Vec<f64>,
}

impl Default for WriteOptions {
    fn default() -> Self {
        Self {
            vtu_encoding: VtuEncoding::Auto,
            quality: false,
            boundary_lines: true,
            index_base: 1,
            top: 1.0,
            botm: 0.0,
            layer_botm: Vec::new(),
            active_domains: Vec::new(),
            svg_coloring: SvgColoring::Domain,
            domain_elevations: Vec::new(),
        }
    }
}

impl WriteOptions {
    /// Checks every option against its range.
    pub fn validate(&self) -> Result<(), ExportError> {
        if self.index_base > 1 {
            return Err(ExportError::InvalidOption(format!(
                "index base is {}, must be 0 or 1",
                self.index_base
            )));
        }
        let single_bottom = self.layer_botm.is_empty().then_some(self.botm);
        if !(self.top.is_finite() && single_bottom.is_none_or(|b| b.is_finite() && b < self.top)) {
            return Err(ExportError::InvalidOption(format!(
                "DISV top {} and bottom {} must be finite with bottom < top",
                ShortFloat(self.top),
                ShortFloat(self.botm)
            )));
        }
        let mut above = self.top;
        for (k, &bottom) in self.layer_botm.iter().enumerate() {
            if !(bottom.is_finite() && bottom < above) {
                return Err(ExportError::InvalidOption(format!(
                    "DISV layer {} bottom {} must be finite and below {} (the {} above it)",
                    k + 1,
                    ShortFloat(bottom),
                    ShortFloat(above),
                    if k == 0 { "top" } else { "bottom of the layer" }
                )));
            }
            above = bottom;
        }
        self.validate_domain_elevations()
    }

    /// The number of DISV layers: `layer_botm`'s count, or 1.
    pub fn layer_count(&self) -> usize {
        self.layer_botm.len().max(1)
    }

    fn validate_domain_elevations(&self) -> Result<(), ExportError> {
        let layers = self.layer_count();
        for (k, entry) in self.domain_elevations.iter().enumerate() {
            let domain = entry.domain;
            if self.domain_elevations[..k]
                .iter()
                .any(|e| e.domain == domain)
            {
                return Err(ExportError::InvalidOption(format!(
                    "DISV elevations of domain {domain} are given twice"
                )));
            }
            if entry.botm.len() != layers {
                return Err(ExportError::InvalidOption(format!(
                    "DISV elevations of domain {domain} give {} layer bottom(s), the grid has {layers} layer(s)",
                    entry.botm.len()
                )));
            }
            if !entry.top.is_finite() {
                return Err(ExportError::InvalidOption(format!(
                    "DISV top {} of domain {domain} must be finite",
                    ShortFloat(entry.top)
                )));
            }
            let mut above = entry.top;
            for (layer, &bottom) in entry.botm.iter().enumerate() {
                if !(bottom.is_finite() && bottom < above) {
                    return Err(ExportError::InvalidOption(format!(
                        "DISV layer {} bottom {} of domain {domain} must be finite and below {} (the {} above it)",
                        layer + 1,
                        ShortFloat(bottom),
                        ShortFloat(above),
                        if layer == 0 { "domain's top" } else { "domain's bottom of the layer" }
                    )));
                }
                above = bottom;
            }
        }
        Ok(())
    }
}

/// Why a mesh file could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The operating system refused to create, write, rename or read a file.
    #[error("cannot {action} {}: {source}", path.display())]
    Io {
        /// What was being done: "write", "read", "create a temporary file for".
        action: &'static str,
        /// The file concerned.
        path: PathBuf,
        /// The operating system's reason.
        source: io::Error,
    },
    /// An I/O error on a stream that has no file name (a writer given by the caller).
    #[error("I/O error: {0}")]
    Stream(#[from] io::Error),
    /// The mesh given to a writer breaks one of the [`Mesh`] invariants.
    #[error("mesh cannot be written: {0}")]
    InconsistentMesh(String),
    /// A write option is out of range.
    #[error("invalid write option: {0}")]
    InvalidOption(String),
    /// The format cannot hold the mesh's element order.
    #[error("{format} cannot hold a mesh of element order 2: {reason}")]
    ElementOrder {
        /// The format.
        format: &'static str,
        /// Why not.
        reason: &'static str,
    },
    /// The file is not well formed as its format requires.
    #[error("malformed {format} file: {detail}")]
    Malformed {
        /// The format expected ("vtu", "msh", "triangle").
        format: &'static str,
        /// What is wrong and where.
        detail: String,
    },
    /// The file is well formed but holds something psmesh does not read back.
    #[error("unsupported {format} content: {detail}")]
    Unsupported {
        /// The format expected.
        format: &'static str,
        /// What is not supported and where.
        detail: String,
    },
    /// No format is known for this file name.
    #[error("no mesh format for {}: the extension must be one of .vtu, .msh, .node, .disv, .svg", .0.display())]
    UnknownFormat(PathBuf),
    /// The caller's cancel flag was raised while writing; nothing was left behind.
    #[error("writing {} was cancelled", .0.display())]
    Cancelled(PathBuf),
}

impl ExportError {
    /// True for failures of the operating system or cancellation, false for
    /// bad input (mesh, options, file content, file name).
    pub fn is_io(&self) -> bool {
        matches!(
            self,
            ExportError::Io { .. } | ExportError::Stream(_) | ExportError::Cancelled(_)
        )
    }
}

/// A triangle mesh as read back from a file: the arrays the writers wrote,
/// with the same meaning as in [`Mesh`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ReadMesh {
    /// Node coordinates (x, y).
    pub nodes: Vec<[f64; 2]>,
    /// Point spacing of each node (point array `spacing`, MSH node data
    /// `spacing`, Triangle's first vertex attribute); empty when the file has none.
    pub node_spacing: Vec<f64>,
    /// Triangles: three 0-based node indices each, in file order.
    pub triangles: Vec<[u32; 3]>,
    /// Domain id of each triangle.
    pub triangle_domain: Vec<i32>,
    /// Boundary edges as far as the format keeps them (see each reader).
    pub boundary_edges: Vec<ReadBoundaryEdge>,
}

/// One boundary edge read back from a file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ReadBoundaryEdge {
    /// The two nodes (0-based), in file order.
    pub nodes: [u32; 2],
    /// Domain id of the ring (0 for an embedded line), when the format keeps it.
    pub domain: i32,
    /// Ring position in the domain (embedded line index when `domain == 0`).
    pub ring: u32,
    /// Edge position in the ring, when the format keeps it (VTU); else 0.
    pub edge: u32,
}

/// The VTU reader's result (the same arrays as every reader's).
pub type VtuMesh = ReadMesh;

/// Builds a [`Mesh`] from what a reader found, for the quality measures:
/// neighbours are left empty, boundary edges carry what the file kept.
impl From<ReadMesh> for Mesh {
    fn from(read: ReadMesh) -> Self {
        let boundary_edges = read
            .boundary_edges
            .iter()
            .map(|e| crate::mesh::BoundaryEdge {
                nodes: e.nodes,
                domain: e.domain,
                ring: e.ring,
                edge: e.edge,
            })
            .collect();
        let mut mesh = Mesh {
            nodes: read.nodes,
            node_spacing: read.node_spacing,
            triangles: read.triangles,
            triangle_domain: read.triangle_domain,
            boundary_edges,
            ..Mesh::default()
        };
        mesh.report.nodes = mesh.nodes.len();
        mesh.report.triangles = mesh.triangles.len();
        mesh
    }
}

/// Writes `mesh` in `format` to `path` atomically (see the module docs).
/// [`Format::Triangle`] writes four files next to each other, named after
/// `path` with the extensions `.node`, `.ele`, `.neigh` and `.poly`.
pub fn write_file(
    mesh: &Mesh,
    path: &Path,
    format: Format,
    options: &WriteOptions,
) -> Result<(), ExportError> {
    write_file_cancellable(mesh, path, format, options, None)
}

/// [`write_file`], checking `cancel` between blocks of output: when it is
/// raised the write stops with [`ExportError::Cancelled`] and the temporary
/// files are removed. This is how a program that handles signals (the
/// `psmesh` CLI) stops a long write cleanly; the library installs no
/// handlers itself.
pub fn write_file_cancellable(
    mesh: &Mesh,
    path: &Path,
    format: Format,
    options: &WriteOptions,
    cancel: Option<&AtomicBool>,
) -> Result<(), ExportError> {
    options.validate()?;
    check_mesh(mesh)?;
    check_element_order(mesh, format)?;
    match format {
        Format::Triangle => triangle::write_files_atomic(mesh, path, options, cancel),
        _ => write_atomic(path, cancel, |w| write_to(mesh, w, format, options)),
    }
}

/// Writes `mesh` in `format` to a stream (every format but
/// [`Format::Triangle`], which is several files: see [`triangle`]).
pub fn write_to<W: Write>(
    mesh: &Mesh,
    out: W,
    format: Format,
    options: &WriteOptions,
) -> Result<(), ExportError> {
    options.validate()?;
    check_mesh(mesh)?;
    check_element_order(mesh, format)?;
    let mut w = BufWriter::with_capacity(1 << 16, out);
    match format {
        Format::Vtu => vtu::write_checked(mesh, &mut w, options)?,
        Format::Msh41 => gmsh::write_checked(mesh, &mut w, MshVersion::V41)?,
        Format::Msh22 => gmsh::write_checked(mesh, &mut w, MshVersion::V22)?,
        Format::Disv => modflow::write_triangle_cells(mesh, &mut w, options)?,
        Format::DisvVoronoi => modflow::write_voronoi_cells(mesh, &mut w, options)?,
        Format::Svg => svg::write_checked(mesh, &mut w, options.svg_coloring)?,
        Format::Triangle => return Err(ExportError::InvalidOption(
            "the Triangle format is four files: use write_file or triangle::write_triangle_files"
                .to_owned(),
        )),
    }
    w.flush()?;
    Ok(())
}

/// Reads a mesh file written by psmesh, the format chosen by the extension
/// (`.vtu`, `.msh` of version 4.1 or 2.2, `.node` with its `.ele`).
pub fn read_file(path: &Path) -> Result<ReadMesh, ExportError> {
    match Format::from_path(path) {
        Some(Format::Vtu) => read_vtu_file(path),
        Some(Format::Msh41 | Format::Msh22) => read_msh_file(path),
        Some(Format::Triangle) => triangle::read_triangle_files(path),
        _ => Err(ExportError::Unsupported {
            format: "mesh",
            detail: format!(
                "{}: psmesh reads back .vtu, .msh and .node files",
                path.display()
            ),
        }),
    }
}

/// The directory a temporary file for `path` goes into: the same as the
/// target's, so the final rename never crosses file systems.
fn directory_of(path: &Path) -> &Path {
    match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    }
}

/// A temporary file next to `path`, named `.NAME.XXXXXX.tmp` (hidden).
pub(crate) fn temporary_for(path: &Path) -> Result<tempfile::NamedTempFile, ExportError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "mesh".to_owned());
    let prefix = format!(".{name}.");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    // A mesh file is an ordinary file: rw for everyone the umask allows
    // (tempfile's default, 0600, is meant for secrets).
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(fs::Permissions::from_mode(0o666));
    }
    builder
        .tempfile_in(directory_of(path))
        .map_err(|source| ExportError::Io {
            action: "write",
            path: path.to_path_buf(),
            source,
        })
}

/// Writes through `body` into a temporary file and renames it onto `path`
/// on success; on any error (or cancellation) the temporary file is removed.
pub(crate) fn write_atomic(
    path: &Path,
    cancel: Option<&AtomicBool>,
    body: impl FnOnce(&mut CancelWriter<&fs::File>) -> Result<(), ExportError>,
) -> Result<(), ExportError> {
    let temporary = temporary_for(path)?;
    fill_temporary(&temporary, path, cancel, body)?;
    persist(temporary, path)
}

/// Runs `body` on a temporary file and syncs it to disk.
pub(crate) fn fill_temporary(
    temporary: &tempfile::NamedTempFile,
    path: &Path,
    cancel: Option<&AtomicBool>,
    body: impl FnOnce(&mut CancelWriter<&fs::File>) -> Result<(), ExportError>,
) -> Result<(), ExportError> {
    let mut writer = CancelWriter {
        inner: temporary.as_file(),
        cancel,
    };
    let io_error = |source: io::Error| ExportError::Io {
        action: "write",
        path: path.to_path_buf(),
        source,
    };
    match body(&mut writer) {
        Ok(()) => {}
        Err(ExportError::Stream(e)) if is_cancel(&e) => {
            return Err(ExportError::Cancelled(path.to_path_buf()))
        }
        Err(ExportError::Stream(e)) => return Err(io_error(e)),
        Err(other) => return Err(other),
    }
    if cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
        return Err(ExportError::Cancelled(path.to_path_buf()));
    }
    temporary.as_file().sync_all().map_err(io_error)
}

/// Renames a finished temporary file onto `path`.
pub(crate) fn persist(temporary: tempfile::NamedTempFile, path: &Path) -> Result<(), ExportError> {
    temporary
        .persist(path)
        .map(drop)
        .map_err(|e| ExportError::Io {
            action: "write",
            path: path.to_path_buf(),
            source: e.error,
        })
}

const CANCELLED: &str = "psmesh: write cancelled";

fn is_cancel(error: &io::Error) -> bool {
    error.kind() == io::ErrorKind::Other && error.to_string() == CANCELLED
}

/// A writer that fails every write once the cancel flag is raised. It sits
/// under the writers' [`BufWriter`], so the flag is looked at once per 64 KiB.
pub struct CancelWriter<'a, W: Write> {
    inner: W,
    cancel: Option<&'a AtomicBool>,
}

impl<W: Write> Write for CancelWriter<'_, W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if self.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            // Not ErrorKind::Interrupted: write_all would retry that.
            return Err(io::Error::other(CANCELLED));
        }
        self.inner.write(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush()
    }
}

/// Checks the arrays every writer relies on; nothing is written when one fails.
/// For an order-2 mesh, the mid-edge node of every boundary edge (in
/// [`Mesh::boundary_edges`] order; `u32::MAX` for an edge no triangle has);
/// `None` at order 1.
pub(crate) fn boundary_mid_nodes(mesh: &Mesh) -> Option<Vec<u32>> {
    if mesh.triangles6.is_empty() {
        return None;
    }
    let mut mid: HashMap<(u32, u32), u32> = HashMap::with_capacity(mesh.boundary_edges.len());
    let wanted: std::collections::HashSet<(u32, u32)> = mesh
        .boundary_edges
        .iter()
        .map(|e| (e.nodes[0].min(e.nodes[1]), e.nodes[0].max(e.nodes[1])))
        .collect();
    for t in &mesh.triangles6 {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let key = (a.min(b), a.max(b));
            if wanted.contains(&key) {
                mid.insert(key, t[3 + k]);
            }
        }
    }
    Some(
        mesh.boundary_edges
            .iter()
            .map(|e| {
                let key = (e.nodes[0].min(e.nodes[1]), e.nodes[0].max(e.nodes[1]));
                mid.get(&key).copied().unwrap_or(u32::MAX)
            })
            .collect(),
    )
}

/// Refuses an order-2 mesh for a format that cannot hold 6-node triangles.
fn check_element_order(mesh: &Mesh, format: Format) -> Result<(), ExportError> {
    if mesh.triangles6.is_empty() {
        return Ok(());
    }
    match format {
        Format::Disv | Format::DisvVoronoi => Err(ExportError::ElementOrder {
            format: "MODFLOW 6 DISV",
            reason: "DISV cells are straight-sided polygons through their vertices and MODFLOW's \
                     control-volume flow has no quadratic elements; write the mesh of element order 1",
        }),
        _ => Ok(()),
    }
}

pub(crate) fn check_mesh(mesh: &Mesh) -> Result<(), ExportError> {
    let inconsistent = |s: String| Err(ExportError::InconsistentMesh(s));
    let node_count = mesh.nodes.len();
    if node_count > u32::MAX as usize {
        return inconsistent(format!("{node_count} nodes do not fit 32-bit indices"));
    }
    if mesh.node_spacing.len() != node_count {
        return inconsistent(format!(
            "{} nodes but {} node spacings",
            node_count,
            mesh.node_spacing.len()
        ));
    }
    if mesh.triangle_domain.len() != mesh.triangles.len() {
        return inconsistent(format!(
            "{} triangles but {} triangle domains",
            mesh.triangles.len(),
            mesh.triangle_domain.len()
        ));
    }
    for (i, (node, spacing)) in mesh.nodes.iter().zip(&mesh.node_spacing).enumerate() {
        if !(node[0].is_finite() && node[1].is_finite() && spacing.is_finite()) {
            return inconsistent(format!(
                "node {i} is ({}, {}) with spacing {spacing}: not finite",
                node[0], node[1]
            ));
        }
    }
    for (t, triangle) in mesh.triangles.iter().enumerate() {
        if let Some(&v) = triangle.iter().find(|&&v| v as usize >= node_count) {
            return inconsistent(format!(
                "triangle {t} refers to node {v}, but there are {node_count} nodes"
            ));
        }
    }
    for (e, edge) in mesh.boundary_edges.iter().enumerate() {
        if let Some(&v) = edge.nodes.iter().find(|&&v| v as usize >= node_count) {
            return inconsistent(format!(
                "boundary edge {e} refers to node {v}, but there are {node_count} nodes"
            ));
        }
    }
    if !mesh.triangles6.is_empty() {
        if mesh.triangles6.len() != mesh.triangles.len() {
            return inconsistent(format!(
                "{} triangles but {} 6-node triangles",
                mesh.triangles.len(),
                mesh.triangles6.len()
            ));
        }
        for (t, (six, three)) in mesh.triangles6.iter().zip(&mesh.triangles).enumerate() {
            if six[..3] != three[..] || six.iter().any(|&v| v as usize >= node_count) {
                return inconsistent(format!(
                    "6-node triangle {t} {six:?} does not start with triangle {t}'s corners {three:?} or refers to a node past {node_count}"
                ));
            }
        }
    }
    Ok(())
}

/// A float in shortest round-trip form. Rust's `Display` never uses an
/// exponent, which would spell 1e-300 with 300 zeros; outside a moderate
/// range the exponent form (also shortest round-trip) is used instead.
/// Every reader of the formats here (VTK, Gmsh, Triangle, MODFLOW's Fortran
/// list-directed input, SVG) parses both forms.
pub(crate) struct Float(pub(crate) f64);

impl fmt::Display for Float {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let magnitude = self.0.abs();
        if magnitude == 0.0 || (1e-5..1e16).contains(&magnitude) {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

/// A float for messages, like C's `%g`: six significant digits, an exponent
/// outside [1e-4, 1e6).
pub struct ShortFloat(pub f64);

impl fmt::Display for ShortFloat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if !x.is_finite() || x == 0.0 {
            return write!(f, "{x}");
        }
        let exponent = x.abs().log10().floor() as i32;
        if (-4..6).contains(&exponent) {
            let decimals = (5 - exponent).max(0) as usize;
            let text = format!("{x:.decimals$}");
            let text = if text.contains('.') {
                text.trim_end_matches('0').trim_end_matches('.')
            } else {
                &text
            };
            f.write_str(text)
        } else {
            let text = format!("{x:.5e}");
            let (mantissa, power) = text.split_once('e').unwrap_or((&text, "0"));
            let mantissa = if mantissa.contains('.') {
                mantissa.trim_end_matches('0').trim_end_matches('.')
            } else {
                mantissa
            };
            let power: i32 = power.parse().unwrap_or(0);
            write!(
                f,
                "{mantissa}e{}{:02}",
                if power < 0 { '-' } else { '+' },
                power.abs()
            )
        }
    }
}

/// The ring tags used by the Gmsh, Triangle and VTU writers: 1, 2, ... for
/// each distinct (domain, ring) of [`Mesh::boundary_edges`] in order of first
/// appearance (embedded lines, domain 0, included).
pub(crate) fn ring_tags(mesh: &Mesh) -> (Vec<(i32, u32)>, Vec<u32>) {
    let mut rings: Vec<(i32, u32)> = Vec::new();
    let mut index = std::collections::HashMap::new();
    let tags = mesh
        .boundary_edges
        .iter()
        .map(|e| {
            *index.entry((e.domain, e.ring)).or_insert_with(|| {
                rings.push((e.domain, e.ring));
                rings.len() as u32
            })
        })
        .collect();
    (rings, tags)
}

/// The name of a ring's physical group: `domain_<id>_ring_<r>`, or
/// `embedded_line_<k>` for an embedded line.
pub(crate) fn ring_name(domain: i32, ring: u32) -> String {
    if domain == 0 {
        format!("embedded_line_{ring}")
    } else {
        format!("domain_{domain}_ring_{ring}")
    }
}

/// Parses a ring name back (see [`ring_name`]).
pub(crate) fn parse_ring_name(name: &str) -> Option<(i32, u32)> {
    if let Some(k) = name.strip_prefix("embedded_line_") {
        return Some((0, k.parse().ok()?));
    }
    let rest = name.strip_prefix("domain_")?;
    let (domain, ring) = rest.split_once("_ring_")?;
    Some((domain.parse().ok()?, ring.parse().ok()?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_float_is_like_percent_g() {
        let cases = [
            (1.3, "1.3"),
            (1e308, "1e+308"),
            (-1.0, "-1"),
            (0.04, "0.04"),
            (123456.0, "123456"),
            (1234567.0, "1.23457e+06"),
            (1.0 / 3.0, "0.333333"),
            (2.5e-7, "2.5e-07"),
            (0.0, "0"),
            (f64::INFINITY, "inf"),
        ];
        for (value, expected) in cases {
            assert_eq!(ShortFloat(value).to_string(), expected, "{value}");
        }
    }

    #[test]
    fn formats_follow_the_extension() {
        assert_eq!(Format::from_path(Path::new("a/b.VTU")), Some(Format::Vtu));
        assert_eq!(Format::from_path(Path::new("b.msh")), Some(Format::Msh41));
        assert_eq!(
            Format::from_path(Path::new("b.node")),
            Some(Format::Triangle)
        );
        assert_eq!(Format::from_path(Path::new("b.disv")), Some(Format::Disv));
        assert_eq!(Format::from_path(Path::new("b.svg")), Some(Format::Svg));
        assert_eq!(Format::from_path(Path::new("b.txt")), None);
        assert_eq!(Format::from_path(Path::new("vtu")), None);
    }

    #[test]
    fn ring_names_parse_back() {
        for (domain, ring) in [(1, 0), (42, 3), (0, 7)] {
            assert_eq!(
                parse_ring_name(&ring_name(domain, ring)),
                Some((domain, ring))
            );
        }
        assert_eq!(parse_ring_name("domain_x_ring_1"), None);
    }

    #[test]
    fn cancelled_write_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("cancelled.vtu");
        let mesh = Mesh {
            nodes: vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
            node_spacing: vec![1.0; 3],
            triangles: vec![[0, 1, 2]; 200_000],
            triangle_domain: vec![1; 200_000],
            ..Mesh::default()
        };
        let cancel = AtomicBool::new(true);
        let error = write_file_cancellable(
            &mesh,
            &path,
            Format::Vtu,
            &WriteOptions::default(),
            Some(&cancel),
        )
        .unwrap_err();
        assert!(matches!(error, ExportError::Cancelled(_)), "{error}");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn missing_directory_names_the_path_and_the_reason() {
        let mesh = Mesh::default();
        let path = Path::new("/nonexistent-psmesh-dir/x.msh");
        let error = write_file(&mesh, path, Format::Msh41, &WriteOptions::default()).unwrap_err();
        let text = error.to_string();
        assert!(text.contains("/nonexistent-psmesh-dir/x.msh"), "{text}");
        assert!(text.contains("No such file"), "{text}");
        assert!(error.is_io());
    }
}
