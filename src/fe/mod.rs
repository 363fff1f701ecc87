//! Finite-element post-processing of a finished [`Mesh`](crate::mesh::Mesh):
//! what the codes that assemble matrices on psmesh's meshes would otherwise
//! rebuild by hand after every call.
//!
//! - [`adjacency`]: the node-to-node sparsity pattern in CSR form, and the
//!   bandwidth and profile a numbering gives it;
//! - [`order2`]: quadratic (6-node) triangles with their mid-edge nodes on
//!   the boundary's curves, and the Jacobian bounds that keep them valid;
//! - [`renumber`]: the node numbering for banded and skyline solvers
//!   (reverse Cuthill-McKee) beside the Hilbert order the stages give.
//!
//! Nothing here moves a corner or changes a triangle's corners: renumbering
//! gives the same mesh other node numbers, order 2 adds nodes on its edges.

pub mod adjacency;
pub mod order2;
pub mod renumber;

pub use adjacency::{Adjacency, PatternMeasures};
pub use renumber::Renumber;
