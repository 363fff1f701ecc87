//! The options handle: every field of [`crate::Options`] behind a setter, so
//! that C and Fortran callers need no struct layout, plus the index base of
//! the mesh queries.

use super::boundary::{ffi_boundary, psm_status, Failure};
use crate::mesher::{InteriorMethod, Options};

/// Opaque handle to meshing options. Created with every default in place by
/// `psm_options_new`, changed by the `psm_options_set_*` functions, freed
/// with `psm_options_free`.
#[allow(non_camel_case_types)]
pub struct psm_options {
    pub(crate) inner: Options,
    /// 0 or 1: added to every index a mesh query writes.
    pub(crate) index_base: u32,
    /// Build every domain's own mesh at `psm_generate` (ffi/domains.rs).
    pub(crate) domain_meshes_eager: bool,
}

/// `psm_options_set_method` value for the direct interior-point method
/// (paper III.F.1, eq. (10) and eq. (11)), the default.
pub const PSM_METHOD_DIRECT: i32 = 0;

/// `psm_options_set_method` value for the pre-test interior-point method
/// (paper III.F.2, eq. (12) and eq. (13)).
pub const PSM_METHOD_PRETEST: i32 = 1;

/// `psm_options_set_method` value for psmesh's quality method
/// (frontal-Delaunay placement, worst-element smoothing, clean-up).
pub const PSM_METHOD_QUALITY: i32 = 2;

/// Creates options with the documented defaults: method `PSM_METHOD_QUALITY`,
/// alpha 1.3, smoothing iterations 4, relaxation 0.8, spacing factor 1.0,
/// max nodes 50,000,000, index base 0. Every setter has a matching
/// `psm_options_get_*` that reads the value back.
///
/// On success writes a new handle to `*out_options`; the caller frees it with
/// `psm_options_free`. On failure `*out_options` is untouched.
///
/// # Safety
/// `out_options` must be NULL or point to writable storage for one pointer.
#[no_mangle]
pub unsafe extern "C" fn psm_options_new(out_options: *mut *mut psm_options) -> psm_status {
    ffi_boundary!("psm_options_new", [out_options], {
        let handle = Box::new(psm_options {
            inner: Options::default(),
            index_base: 0,
            domain_meshes_eager: false,
        });
        // SAFETY: checked non-NULL; the caller guarantees it is writable.
        unsafe { *out_options = Box::into_raw(handle) };
        Ok(())
    })
}

/// Frees options made by `psm_options_new`. `psm_options_free(NULL)` does
/// nothing. Meshes made with the options stay valid.
///
/// # Safety
/// `options` must be NULL or a handle from psmesh not freed before.
#[no_mangle]
pub unsafe extern "C" fn psm_options_free(options: *mut psm_options) {
    ffi_boundary!("psm_options_free", value = (), {
        if !options.is_null() {
            // SAFETY: a handle made by Box::into_raw in this module, freed once.
            drop(unsafe { Box::from_raw(options) });
        }
    })
}

/// Applies `change` to a copy of the options, checks the copy with
/// [`Options::validate`] (the one place the ranges live) and keeps it only
/// when it passes, so a refused value leaves the options as they were.
///
/// # Safety
/// `options` must be a live handle not used by another thread during the call.
pub(super) unsafe fn update(
    options: *mut psm_options,
    change: impl FnOnce(&mut Options),
) -> Result<(), Failure> {
    // SAFETY: the boundary checked non-NULL; the caller guarantees the rest.
    let handle = unsafe { &mut *options };
    let mut candidate = handle.inner.clone();
    change(&mut candidate);
    candidate.validate()?;
    handle.inner = candidate;
    Ok(())
}

/// An argument refused before it reaches [`Options`] (a C value with no Rust counterpart).
fn out_of_range(name: &str, value: f64, rule: &str) -> Failure {
    Failure::new(
        psm_status::PSM_INVALID_ARGUMENT,
        format!("option {name} = {value} is invalid: {rule}"),
    )
}

/// Sets the interior-point method: `PSM_METHOD_DIRECT` (0),
/// `PSM_METHOD_PRETEST` (1) or `PSM_METHOD_QUALITY` (2); default `PSM_METHOD_QUALITY`; any
/// other value gives `PSM_INVALID_ARGUMENT`.
///
/// # Safety
/// `options` must be a live handle not used by another thread during the call.
#[no_mangle]
pub unsafe extern "C" fn psm_options_set_method(
    options: *mut psm_options,
    method: i32,
) -> psm_status {
    ffi_boundary!("psm_options_set_method", [options], {
        let method = match method {
            PSM_METHOD_DIRECT => InteriorMethod::Direct,
            PSM_METHOD_PRETEST => InteriorMethod::PreTest,
            PSM_METHOD_QUALITY => InteriorMethod::Quality,
            _ => return Err(out_of_range(
                "method",
                f64::from(method),
                "must be PSM_METHOD_DIRECT (0), PSM_METHOD_PRETEST (1) or PSM_METHOD_QUALITY (2)",
            )),
        };
        // SAFETY: checked non-NULL by the boundary.
        unsafe { update(options, |o| o.method = method) }
    })
}

/// Sets alpha, the adjust parameter of eq. (10) (dimensionless), in
/// [0.5, 2.0]; default 1.3 (the paper's range [0.5, 1.0] reproduces the
/// paper; larger values refine more). Out of range: `PSM_INVALID_ARGUMENT`.
///
/// # Safety
/// `options` must be a live handle not used by another thread during the call.
#[no_mangle]
pub unsafe extern "C" fn psm_options_set_alpha(
    options: *mut psm_options,
    alpha: f64,
) -> psm_status {
    ffi_boundary!("psm_options_set_alpha", [options], {
        // SAFETY: checked non-NULL by the boundary.
        unsafe { update(options, |o| o.alpha = alpha) }
    })
}

/// Sets the number of Laplacian smoothing sweeps (eq. (14)), in [0, 1000]; 0
/// turns smoothing off; default 4. Out of range (negative or above 1000):
/// `PSM_INVALID_ARGUMENT`.
///
/// # Safety
/// `options` must be a live handle not used by another thread during the call.
#[no_mangle]
pub unsafe extern "C" fn psm_options_set_smoothing_iterations(
    options: *mut psm_options,
    iterations: i32,
) -> psm_status {
    ffi_boundary!("psm_options_set_smoothing_iterations", [options], {
        let iterations = u32::try_from(iterations).map_err(|_| {
            out_of_range(
                "smoothing_iterations",
                f64::from(iterations),
                "must be >= 0",
            )
        })?;
        // SAFETY: checked non-NULL by the boundary.
        unsafe { update(options, |o| o.smoothing_iterations = iterations) }
    })
}

/// Sets the smoothing relaxation factor beta of eq. (14) (dimensionless), in
/// (0, 1]; default 0.8. Out of range: `PSM_INVALID_ARGUMENT`.
///
/// # Safety
/// `options` must be a live handle not used by another thread during the call.
#[no_mangle]
pub unsafe extern "C" fn psm_options_set_relaxation(
    options: *mut psm_options,
    relaxation: f64,
) -> psm_status {
    ffi_boundary!("psm_options_set_relaxation", [options], {
        // SAFETY: checked non-NULL by the boundary.
        unsafe { update(options, |o| o.relaxation = relaxation) }
    })
}

/// Sets the factor that multiplies every input spacing (dimensionless, as
/// Gmsh's -clscale), finite and > 0; default 1.0. Values below 1 refine.
/// Out of range: `PSM_INVALID_ARGUMENT`.
///
/// # Safety
/// `options` must be a live handle not used by another thread during the call.
#[no_mangle]
pub unsafe extern "C" fn psm_options_set_spacing_factor(
    options: *mut psm_options,
    factor: f64,
) -> psm_status {
    ffi_boundary!("psm_options_set_spacing_factor", [options], {
        // SAFETY: checked non-NULL by the boundary.
        unsafe { update(options, |o| o.spacing_factor = factor) }
    })
}

/// Sets the node budget, the upper bound on mesh nodes, in [3, 1073741823]
/// (2^30 - 1); default 50,000,000. Out of range: `PSM_INVALID_ARGUMENT`.
///
/// The budget does not always end in a mesh: when the expected node count
/// (predicted from the spacing before any large allocation) or the boundary
/// alone needs more nodes, `psm_generate` FAILS at once with
/// `PSM_LIMIT_REACHED` and makes no mesh.
/// When the budget runs out while interior points are inserted, that stage
/// stops, the mesh is made and valid (coarser than asked inside), and its
/// report has `budget_exhausted` = 1.
///
/// # Safety
/// `options` must be a live handle not used by another thread during the call.
#[no_mangle]
pub unsafe extern "C" fn psm_options_set_max_nodes(
    options: *mut psm_options,
    max_nodes: i64,
) -> psm_status {
    ffi_boundary!("psm_options_set_max_nodes", [options], {
        let max_nodes = usize::try_from(max_nodes)
            .map_err(|_| out_of_range("max_nodes", max_nodes as f64, "must be >= 3"))?;
        // SAFETY: checked non-NULL by the boundary.
        unsafe { update(options, |o| o.max_nodes = max_nodes) }
    })
}

/// Sets the index base, 0 (C, the default) or 1 (Fortran), that meshes made
/// with these options add to every index they write: node indices of
/// triangles and boundary edges, triangle indices of neighbours, and the ring
/// and edge positions of boundary edges. Domain ids are never shifted, and
/// `PSM_NO_NEIGHBOR` stays -1. Other values: `PSM_INVALID_ARGUMENT`.
///
/// # Safety
/// `options` must be a live handle not used by another thread during the call.
#[no_mangle]
pub unsafe extern "C" fn psm_options_set_index_base(
    options: *mut psm_options,
    index_base: i32,
) -> psm_status {
    ffi_boundary!("psm_options_set_index_base", [options], {
        let index_base = match index_base {
            0 | 1 => index_base as u32,
            _ => {
                return Err(out_of_range(
                    "index_base",
                    f64::from(index_base),
                    "must be 0 or 1",
                ))
            }
        };
        // SAFETY: checked non-NULL; the caller guarantees a live, unshared handle.
        unsafe { (*options).index_base = index_base };
        Ok(())
    })
}

/// Reads one value out of the options and writes it to `*out` (the boundary
/// has checked both pointers).
///
/// # Safety
/// `options` must be a live handle; `out` must point to one writable `T`.
pub(super) unsafe fn read<T>(
    options: *const psm_options,
    out: *mut T,
    value: impl FnOnce(&psm_options) -> T,
) -> Result<(), Failure> {
    // SAFETY: checked non-NULL by the boundary; the caller guarantees a live handle.
    let value = value(unsafe { &*options });
    // SAFETY: checked non-NULL by the boundary; the caller guarantees it is writable.
    unsafe { *out = value };
    Ok(())
}

/// Writes the interior-point method (`PSM_METHOD_DIRECT`, `PSM_METHOD_PRETEST`
/// or `PSM_METHOD_QUALITY`) to `*out_method`.
///
/// # Safety
/// `options` must be a live handle; `out_method` must point to one `int32_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_options_get_method(
    options: *const psm_options,
    out_method: *mut i32,
) -> psm_status {
    ffi_boundary!("psm_options_get_method", [options, out_method], {
        // SAFETY: both checked non-NULL; the caller guarantees the rest.
        unsafe {
            read(options, out_method, |o| match o.inner.method {
                InteriorMethod::Direct => PSM_METHOD_DIRECT,
                InteriorMethod::PreTest => PSM_METHOD_PRETEST,
                InteriorMethod::Quality => PSM_METHOD_QUALITY,
            })
        }
    })
}

/// Writes alpha, the adjust parameter of eq. (10), to `*out_alpha`.
///
/// # Safety
/// `options` must be a live handle; `out_alpha` must point to one `double`.
#[no_mangle]
pub unsafe extern "C" fn psm_options_get_alpha(
    options: *const psm_options,
    out_alpha: *mut f64,
) -> psm_status {
    ffi_boundary!("psm_options_get_alpha", [options, out_alpha], {
        // SAFETY: both checked non-NULL; the caller guarantees the rest.
        unsafe { read(options, out_alpha, |o| o.inner.alpha) }
    })
}

/// Writes the number of smoothing sweeps (0 to 1000) to `*out_iterations`.
///
/// # Safety
/// `options` must be a live handle; `out_iterations` must point to one `int32_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_options_get_smoothing_iterations(
    options: *const psm_options,
    out_iterations: *mut i32,
) -> psm_status {
    ffi_boundary!(
        "psm_options_get_smoothing_iterations",
        [options, out_iterations],
        {
            // SAFETY: both checked non-NULL; the caller guarantees the rest.
            unsafe {
                read(options, out_iterations, |o| {
                    // Options::validate keeps it at most 1000.
                    i32::try_from(o.inner.smoothing_iterations).unwrap_or(i32::MAX)
                })
            }
        }
    )
}

/// Writes the smoothing relaxation factor beta of eq. (14) to `*out_relaxation`.
///
/// # Safety
/// `options` must be a live handle; `out_relaxation` must point to one `double`.
#[no_mangle]
pub unsafe extern "C" fn psm_options_get_relaxation(
    options: *const psm_options,
    out_relaxation: *mut f64,
) -> psm_status {
    ffi_boundary!("psm_options_get_relaxation", [options, out_relaxation], {
        // SAFETY: both checked non-NULL; the caller guarantees the rest.
        unsafe { read(options, out_relaxation, |o| o.inner.relaxation) }
    })
}

/// Writes the factor on every input spacing to `*out_factor`.
///
/// # Safety
/// `options` must be a live handle; `out_factor` must point to one `double`.
#[no_mangle]
pub unsafe extern "C" fn psm_options_get_spacing_factor(
    options: *const psm_options,
    out_factor: *mut f64,
) -> psm_status {
    ffi_boundary!("psm_options_get_spacing_factor", [options, out_factor], {
        // SAFETY: both checked non-NULL; the caller guarantees the rest.
        unsafe { read(options, out_factor, |o| o.inner.spacing_factor) }
    })
}

/// Writes the node budget (3 to 1073741823) to `*out_max_nodes`.
///
/// # Safety
/// `options` must be a live handle; `out_max_nodes` must point to one `int64_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_options_get_max_nodes(
    options: *const psm_options,
    out_max_nodes: *mut i64,
) -> psm_status {
    ffi_boundary!("psm_options_get_max_nodes", [options, out_max_nodes], {
        // SAFETY: both checked non-NULL; the caller guarantees the rest.
        unsafe {
            read(options, out_max_nodes, |o| {
                // Options::validate keeps it at most 2^30 - 1.
                i64::try_from(o.inner.max_nodes).unwrap_or(i64::MAX)
            })
        }
    })
}

/// Writes the index base (0 or 1) that meshes made with these options use
/// to `*out_index_base`.
///
/// # Safety
/// `options` must be a live handle; `out_index_base` must point to one `int32_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_options_get_index_base(
    options: *const psm_options,
    out_index_base: *mut i32,
) -> psm_status {
    ffi_boundary!("psm_options_get_index_base", [options, out_index_base], {
        // SAFETY: both checked non-NULL; the caller guarantees the rest.
        unsafe { read(options, out_index_base, |o| o.index_base as i32) }
    })
}
