//! The C ABI: opaque handles, status codes and the panic boundary.
//!
//! This is the only module of psmesh allowed `unsafe` code. It is a thin layer
//! over the safe Rust API ([`crate::Geometry`], [`crate::Options`],
//! [`crate::generate`], [`crate::Mesh`]); `build.rs` runs cbindgen over this
//! directory to write the C header `psmesh.h`.
//!
//! Rules every `extern "C"` function here follows (the style of rustls-ffi and
//! hyper's C API):
//!
//! - its body runs inside `ffi_boundary!`, which catches panics (the caller
//!   gets [`psm_status::PSM_INTERNAL`] and a message, never an abort or an
//!   unwind into C), checks every pointer argument it is given for NULL, and
//!   records the failure's text for [`psm_last_error_message`];
//! - outputs (out-parameters, caller arrays) are written only on success, as
//!   the last step, so a failing call leaves the caller's memory untouched;
//! - every `_new` pairs with a `_free`, and `_free(NULL)` does nothing;
//! - there is no global mutable state apart from the thread-local last error
//!   (and the panic hook installed once, which only reads a thread-local flag),
//!   so separate handles can be used from different threads at the same time.
//!   One handle must not be changed by one thread while another uses it.
//!
//! Indices: the geometry functions take 0-based point indices; the mesh
//! queries write indices with the index base chosen in the options (0 or 1).

mod boundary;
pub mod caller_field;
pub mod curve_options;
pub mod domains;
pub mod fe;
pub mod geometry;
pub mod info;
pub mod mesh;
pub mod options;
pub mod quality;
pub mod write;

pub use boundary::psm_status;
pub use geometry::psm_geometry;
pub use info::{
    psm_abi_version, psm_last_error_message, psm_set_last_error_message, psm_status_message,
    psm_version,
};
pub use mesh::{psm_mesh, psm_report, PSM_NO_NEIGHBOR};
pub use options::psm_options;
pub use quality::{psm_quality_summary, PSM_QUALITY_HISTOGRAM_BINS};
pub use write::psm_write_options;

// The panic boundary relies on unwinding: with `panic = "abort"` a panic in the
// core would take the host program down, which the C contract forbids.
#[cfg(panic = "abort")]
compile_error!("psmesh's C ABI needs panic = \"unwind\" (see Cargo.toml profiles)");

#[cfg(test)]
mod tests;
