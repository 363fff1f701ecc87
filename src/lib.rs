//! # psmesh
//!
//! A spacing-controlled Delaunay triangular mesh generator for finite-element
//! codes, after Sun, Yeh, Lin & Zhao, "An Automatic Delaunay Triangular Mesh
//! Generation Method based On Point Spacing" (IJEIT 2013).
//!
//! The pipeline (see `ARCHITECTURE.md`):
//!
//! ```text
//! Geometry --validate--> ValidGeometry --boundary points--> triangle table
//!   --recovery (pseudo-points, exterior removal, removal modes)-->
//!   --interior points (direct method)--> --Laplacian smoothing + flips--> Mesh + Report
//! ```
//!
//! ```
//! use psmesh::{Geometry, Options};
//! let mut geometry = Geometry::new();
//! let first = geometry.add_point(0.0, 0.0, 0.25);
//! geometry.add_point(1.0, 0.0, 0.25);
//! geometry.add_point(1.0, 1.0, 0.25);
//! geometry.add_point(0.0, 1.0, 0.25);
//! geometry.add_domain(1).unwrap();
//! geometry.add_ring(1, &[first, first + 1, first + 2, first + 3], None).unwrap();
//! let mesh = psmesh::generate(&geometry, &Options::default()).unwrap();
//! assert!(mesh.triangles.len() > 10);
//! ```
#![deny(unsafe_code)]
#![warn(missing_docs)]

// The layers (ARCHITECTURE.md lists them from the bottom up with the rule of each;
// tests/layer_rules.rs checks every import against it).
mod boundary;
mod domains;
pub mod error;
pub mod export;
pub mod fe;
#[allow(unsafe_code)]
pub mod ffi;
pub mod geometry;
mod grading;
mod interior;
pub mod mesh;
pub mod mesher;
pub mod predicates;
pub mod quality;
mod recovery;
pub mod report;
mod shape;
mod smooth;
pub mod spacing;
mod triangulation;

pub use boundary::bspline;
pub use error::MeshError;
pub use fe::{Adjacency, PatternMeasures, Renumber};
pub use geometry::{
    BackgroundMesh, CallerFields, ClippedPiece, CrossingPlace, Geometry, GeometryError,
    GeometryErrorKind, LineCrossing, LineSplit, Meeting, RingSplit, SpacingFunction, SpacingRaster,
    ValidGeometry,
};
pub use mesh::{BoundaryEdge, DomainMesh, Mesh};
pub use mesher::{generate, generate_valid, BoundaryMethod, InteriorMethod, Options};
pub use report::{Report, StageTimes};
pub use triangulation::{NO_NEIGHBOR, NO_VERTEX};

/// The README's Rust example, compiled and run as a doc test.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
