//! Finite-element post-processing of a finished [`Mesh`](crate::mesh::Mesh):
//! what the codes that assemble matrices on psmesh's meshes would otherwise
//! rebuild by hand after every call.
//!
//! - [`adjacency`]: the node-to-node sparsity pattern in CSR form, and the
//!   bandwidth and profile a numbering gives it;
//! - [`renumber`]: the node numbering for banded and skyline solvers
//!   (reverse Cuthill-McKee) beside the Hilbert order the stages give.
//!
//! Nothing here changes a triangle: the same mesh comes out with other node
//! numbers.

pub mod adjacency;
pub mod renumber;

pub use adjacency::{Adjacency, PatternMeasures};
pub use renumber::Renumber;
