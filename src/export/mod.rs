//! Writing meshes to files, one module per format.
//!
//! Every writer streams through a [`std::io::BufWriter`] so a mesh of millions
//! of triangles is never held twice in memory, and every reader reports a
//! malformed file as an error value, never a panic.
//!
//! - [`vtu`]: VTK XML unstructured grid (`.vtu`), readable by ParaView and VisIt.

pub mod vtu;

pub use vtu::{read_vtu, read_vtu_file, write_vtu, write_vtu_file, VtuError, VtuMesh};
