//! Options (with documented defaults) -> [`generate`] -> [`Mesh`] with its [`Report`].
//!
//! CONTRACT (shared by the FFI layer, the CLI and the tests; keep names stable).

use crate::geometry::{Geometry, GeometryError};

/// How interior points are generated (paper III.F).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InteriorMethod {
    /// The direct method (III.F.1, eq. 10-11): the centroid of a triangle is
    /// accepted when its practical spacing exceeds the smallest corner spacing.
    #[default]
    Direct,
}

/// Every knob of the mesher, each with a documented default.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Interior point method. Default: [`InteriorMethod::Direct`].
    pub method: InteriorMethod,
    /// The adjust parameter alpha of eq. (10), in [0.5, 1.0]. Default: 1.0.
    pub alpha: f64,
    /// Laplacian smoothing sweeps (eq. 14); 0 turns smoothing off. Default: 4.
    pub smoothing_iterations: u32,
    /// Relaxation factor beta of eq. (14), in (0, 1]. Default: 0.8.
    pub relaxation: f64,
    /// Multiplies every input spacing (as Gmsh's -clscale), > 0. Default: 1.0.
    pub spacing_factor: f64,
    /// Upper bound on the number of mesh nodes; reaching it stops point
    /// insertion and sets [`Report::budget_exhausted`]. Default: 50,000,000.
    pub max_nodes: usize,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            method: InteriorMethod::Direct,
            alpha: 1.0,
            smoothing_iterations: 4,
            relaxation: 0.8,
            spacing_factor: 1.0,
            max_nodes: 50_000_000,
        }
    }
}

/// Wall-clock time of each stage, in seconds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StageTimes {
    /// Geometry validation.
    pub validation: f64,
    /// Boundary points by spacing and their insertion.
    pub boundary: f64,
    /// Lost edges, pseudo-points, exterior removal, pseudo-point removal.
    pub recovery: f64,
    /// Interior points.
    pub interior: f64,
    /// Laplacian smoothing and Delaunay flips.
    pub smoothing: f64,
    /// Building the output arrays.
    pub output: f64,
    /// Sum of all stages (the meshing time alone).
    pub total: f64,
}

/// Counts per stage.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Report {
    /// Data points referenced by rings or embedded features.
    pub input_points: usize,
    /// Points added on boundary edges by recursive midpoint insertion (eq. 5-6).
    pub boundary_points: usize,
    /// Boundary segments found missing after boundary-point insertion (counted each time one is found missing).
    pub lost_edges: usize,
    /// Pseudo-points inserted to recover lost edges.
    pub pseudo_points_added: usize,
    /// Pseudo-points removed again by a removal mode.
    pub pseudo_points_removed: usize,
    /// Pseudo-points kept because no removal mode was valid.
    pub pseudo_points_left: usize,
    /// Interior points inserted.
    pub interior_points: usize,
    /// Interior candidates rejected by the termination rule (III.F.3 as psmesh reads it).
    pub interior_rejected_near_boundary: usize,
    /// Interior candidates rejected because an existing node was too close.
    pub interior_rejected_too_close: usize,
    /// Node moves made by smoothing (summed over sweeps).
    pub smoothing_moves: usize,
    /// Node moves refused because they would invert or flatten a triangle.
    pub smoothing_refused: usize,
    /// Edge flips made to restore the Delaunay property.
    pub flips: usize,
    /// Input edges marked curved that were meshed as straight edges.
    pub curved_edges_as_straight: usize,
    /// True when [`Options::max_nodes`] stopped point insertion.
    pub budget_exhausted: bool,
    /// Nodes in the mesh.
    pub nodes: usize,
    /// Triangles in the mesh.
    pub triangles: usize,
    /// Time of each stage.
    pub times: StageTimes,
}

/// One boundary edge of the mesh and where it comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BoundaryEdge {
    /// The two nodes, ordered so that `domain` lies on the left.
    pub nodes: [u32; 2],
    /// Domain id of the ring (0 for a segment of an embedded line).
    pub domain: i32,
    /// Ring position in the domain as given by the user (embedded line index when `domain == 0`).
    pub ring: u32,
    /// Edge position in the ring as given by the user (segment index for an embedded line).
    pub edge: u32,
}

/// The generated mesh: flat arrays, each with its invariant.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    /// Node coordinates (x, y), in the input frame.
    pub nodes: Vec<[f64; 2]>,
    /// Point spacing assigned to each node (`nodes.len()` values, all > 0).
    pub node_spacing: Vec<f64>,
    /// Triangles: three 0-based node indices, counter-clockwise, positive area.
    pub triangles: Vec<[u32; 3]>,
    /// Domain id of each triangle (`triangles.len()` values).
    pub triangle_domain: Vec<i32>,
    /// `neighbors[t][i]` is the triangle across the edge opposite `triangles[t][i]`,
    /// or [`crate::NO_NEIGHBOR`] on the mesh boundary. Links are symmetric.
    pub neighbors: Vec<[u32; 3]>,
    /// Boundary edges, one per ring use (an edge shared by two domains appears
    /// once for each, in opposite directions), then the embedded line segments.
    pub boundary_edges: Vec<BoundaryEdge>,
    /// What each stage did and how long it took.
    pub report: Report,
}

/// Why no mesh was made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// The geometry breaks a rule of the format.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// An option is out of its range.
    #[error("option {name} = {value} is invalid: {rule}")]
    InvalidOption {
        /// Option name, as in [`Options`].
        name: &'static str,
        /// The value given.
        value: f64,
        /// The rule it breaks.
        rule: &'static str,
    },
    /// A bounded loop ran out of work budget before the stage could finish.
    #[error("{stage}: limit reached: {detail}")]
    LimitReached {
        /// Stage name.
        stage: &'static str,
        /// What ran out.
        detail: String,
    },
    /// A mesh invariant was found broken: a bug in psmesh, reported rather than panicking.
    #[error("internal error in {stage}: {detail}")]
    Internal {
        /// Stage name.
        stage: &'static str,
        /// What broke.
        detail: String,
    },
}

/// Meshes `geometry` with `options`.
pub fn generate(geometry: &Geometry, options: &Options) -> Result<Mesh, MeshError> {
    let _ = (geometry, options);
    todo!("core")
}
