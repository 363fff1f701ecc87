//! [`Mesh`]: the generated mesh as flat arrays, each with its invariant
//! written beside it. Everything downstream (quality, export, the C ABI)
//! reads a `Mesh` and never changes it.

use crate::report::Report;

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
