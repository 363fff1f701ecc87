//! The triangle table (the paper's Voronoi-vertex table): three forming points
//! and three neighbours per triangle.

/// No triangle across this edge (the mesh boundary).
pub const NO_NEIGHBOR: u32 = u32::MAX;
/// No vertex (marks a deleted triangle slot).
pub const NO_VERTEX: u32 = u32::MAX;
