//! [`Report`]: what each stage did and how long it took. One shape for every
//! consumer: the C struct `psm_report`, the Fortran type `psm_report_t` and
//! the CLI's `--json` (through the `serde` feature) all mirror it, and
//! `tests/report_shape.rs` checks that they do.

/// Wall-clock time of each stage, in seconds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct StageTimes {
    /// Geometry validation.
    pub validation: f64,
    /// Boundary points by spacing and their insertion.
    pub boundary: f64,
    /// Lost edges, pseudo-points, exterior removal, pseudo-point removal.
    pub recovery: f64,
    /// Building the spacing field (the feature size, the gradation and the
    /// background's refinement), every time the boundary is placed.
    pub field: f64,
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
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Report {
    /// Data points referenced by rings or embedded features.
    pub input_points: usize,
    /// Points added on boundary edges by recursive midpoint insertion (eq. (5) and eq. (6)).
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
    /// Curved segments of the boundary, each meshed on its interpolating
    /// B-spline (III.C).
    pub curved_segments: usize,
    /// Embedded lines split at a point lying on them (a well on a river).
    pub line_splits: usize,
    /// Ring edges split at a point lying on them (a ring point of another
    /// ring, an embedded point, a point of an embedded line), counted once
    /// per edge and point however many rings hold the edge.
    pub ring_splits: usize,
    /// Nodes where an embedded line crosses another embedded line or a ring
    /// edge, each counted once: new nodes, or points already there within
    /// 2^-40 of the model's size that the crossing snapped to (nearly
    /// concurrent lines share one node).
    pub crossing_nodes: usize,
    /// Where those nodes are, `[x, y]` in the user's frame (Rust only: the
    /// C struct and the Fortran type carry the count).
    #[cfg_attr(feature = "serde", serde(skip))]
    pub crossing_positions: Vec<[f64; 2]>,
    /// Pieces of embedded lines outside every domain, dropped.
    pub clipped_pieces: usize,
    /// True when [`crate::Options::max_nodes`] stopped interior point insertion.
    pub budget_exhausted: bool,
    /// Triangles the quality guarantee left below
    /// [`crate::Options::min_angle`], away from sharp corners: every point
    /// it tried there was refused, because the geometry has a feature
    /// below its refinement floor (1/1024 of the spacing field; a well a
    /// rounding error from an edge), or the triangle rests on an interface
    /// segment that the interface passes could not split on both sides
    /// (its pieces would be below the floor, or a side's triangles would
    /// turn), or would have to split twice (each is split once at most),
    /// or that only a third pass would split (two run), or the last flips
    /// in the user's frame tipped a tie of four cocircular nodes. Counted
    /// in the user's frame, on the mesh as returned.
    pub guarantee_left: usize,
    /// Nodes in the mesh.
    pub nodes: usize,
    /// Triangles in the mesh.
    pub triangles: usize,
    /// Bandwidth of the mesh's matrix pattern (max |i - j| over adjacent
    /// nodes i, j; quadratic pattern at order 2) in the stages' numbering,
    /// before [`crate::Options::renumber`].
    pub bandwidth_before: usize,
    /// Profile of that pattern (the sum over rows i of i - the smallest
    /// adjacent j), before [`crate::Options::renumber`].
    pub profile_before: usize,
    /// Bandwidth in the mesh's final numbering.
    pub bandwidth: usize,
    /// Profile in the mesh's final numbering.
    pub profile: usize,
    /// Mid-edge nodes of an order-2 mesh (0 at order 1).
    pub mid_edge_nodes: usize,
    /// Curved mid-edge nodes pulled towards their chord so that no
    /// triangle's scaled Jacobian falls below 0.2.
    pub mid_edge_nodes_pulled: usize,
    /// Time of each stage (serialised as `seconds_stages`).
    #[cfg_attr(feature = "serde", serde(rename = "seconds_stages"))]
    pub times: StageTimes,
}
