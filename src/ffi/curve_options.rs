//! The options of the spacing field along curves and across the domain:
//! the degree of the interpolating B-splines, the curvature refinement and
//! the spacing gradation (their Rust counterparts are
//! `Options::spline_degree`, `Options::min_points_per_turn` and
//! `Options::gradation`).

use super::boundary::{ffi_boundary, psm_status};
use super::options::{psm_options, read, update};

/// Sets the degree of the interpolating B-splines of curved segments, in
/// [1, 7]; default 3 (cubic). A segment with too few data points for the
/// degree gets a lower one (3 points: a quadratic, 2: a straight line).
/// Out of range: `PSM_INVALID_ARGUMENT`.
///
/// # Safety
/// `options` must be a live handle not used by another thread during the call.
#[no_mangle]
pub unsafe extern "C" fn psm_options_set_spline_degree(
    options: *mut psm_options,
    degree: i32,
) -> psm_status {
    ffi_boundary!("psm_options_set_spline_degree", [options], {
        // A negative degree becomes 0, which validation refuses with the range.
        let degree = u32::try_from(degree).unwrap_or(0);
        // SAFETY: checked non-NULL by the boundary.
        unsafe { update(options, |o| o.spline_degree = degree) }
    })
}

/// Writes the B-spline degree to `*out_degree`.
///
/// # Safety
/// `options` must be a live handle; `out_degree` must point to one `int32_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_options_get_spline_degree(
    options: *const psm_options,
    out_degree: *mut i32,
) -> psm_status {
    ffi_boundary!("psm_options_get_spline_degree", [options, out_degree], {
        // SAFETY: both checked non-NULL; the caller guarantees the rest.
        unsafe {
            read(options, out_degree, |o| {
                // Options::validate keeps it at most 7.
                i32::try_from(o.inner.spline_degree).unwrap_or(i32::MAX)
            })
        }
    })
}

/// Sets the curvature refinement N (as Gmsh's MeshSizeFromCurvature): when
/// N > 0 the spacing on a curved segment is capped at 2 pi R / N, R the
/// local radius of curvature, so a full turn gets at least N boundary
/// points. 0 turns it off (the default); otherwise N is in [1, 10000]. Out of
/// range: `PSM_INVALID_ARGUMENT`.
///
/// # Safety
/// `options` must be a live handle not used by another thread during the call.
#[no_mangle]
pub unsafe extern "C" fn psm_options_set_min_points_per_turn(
    options: *mut psm_options,
    points_per_turn: f64,
) -> psm_status {
    ffi_boundary!("psm_options_set_min_points_per_turn", [options], {
        // SAFETY: checked non-NULL by the boundary.
        unsafe { update(options, |o| o.min_points_per_turn = points_per_turn) }
    })
}

/// Writes the curvature refinement N (0: off) to `*out_points_per_turn`.
///
/// # Safety
/// `options` must be a live handle; `out_points_per_turn` must point to one `double`.
#[no_mangle]
pub unsafe extern "C" fn psm_options_get_min_points_per_turn(
    options: *const psm_options,
    out_points_per_turn: *mut f64,
) -> psm_status {
    ffi_boundary!(
        "psm_options_get_min_points_per_turn",
        [options, out_points_per_turn],
        {
            // SAFETY: both checked non-NULL; the caller guarantees the rest.
            unsafe {
                read(options, out_points_per_turn, |o| {
                    o.inner.min_points_per_turn
                })
            }
        }
    )
}

/// Sets the spacing gradation g: the spacing may grow by at most g per unit
/// of distance between neighbouring nodes (|grad h| <= g). 0 turns it off;
/// otherwise g is in (0, 10]; the default is 0.2. Out of range:
/// `PSM_INVALID_ARGUMENT`.
///
/// # Safety
/// `options` must be a live handle not used by another thread during the call.
#[no_mangle]
pub unsafe extern "C" fn psm_options_set_gradation(
    options: *mut psm_options,
    gradation: f64,
) -> psm_status {
    ffi_boundary!("psm_options_set_gradation", [options], {
        // SAFETY: checked non-NULL by the boundary.
        unsafe { update(options, |o| o.gradation = gradation) }
    })
}

/// Writes the spacing gradation g (0: off) to `*out_gradation`.
///
/// # Safety
/// `options` must be a live handle; `out_gradation` must point to one `double`.
#[no_mangle]
pub unsafe extern "C" fn psm_options_get_gradation(
    options: *const psm_options,
    out_gradation: *mut f64,
) -> psm_status {
    ffi_boundary!("psm_options_get_gradation", [options, out_gradation], {
        // SAFETY: both checked non-NULL; the caller guarantees the rest.
        unsafe { read(options, out_gradation, |o| o.inner.gradation) }
    })
}

/// Sets the smallest angle, degrees, the quality method guarantees (its
/// last refinement, see `Options::min_angle`): 0 turns the guarantee off;
/// otherwise in [20, 34]; the default is 30. Out of range:
/// `PSM_INVALID_ARGUMENT`.
///
/// # Safety
/// `options` must be a live handle not used by another thread during the call.
#[no_mangle]
pub unsafe extern "C" fn psm_options_set_min_angle(
    options: *mut psm_options,
    degrees: f64,
) -> psm_status {
    ffi_boundary!("psm_options_set_min_angle", [options], {
        // SAFETY: checked non-NULL by the boundary.
        unsafe { update(options, |o| o.min_angle = degrees) }
    })
}

/// Writes the guaranteed smallest angle, degrees (0: off), to `*out_degrees`.
///
/// # Safety
/// `options` must be a live handle; `out_degrees` must point to one `double`.
#[no_mangle]
pub unsafe extern "C" fn psm_options_get_min_angle(
    options: *const psm_options,
    out_degrees: *mut f64,
) -> psm_status {
    ffi_boundary!("psm_options_get_min_angle", [options, out_degrees], {
        // SAFETY: both checked non-NULL; the caller guarantees the rest.
        unsafe { read(options, out_degrees, |o| o.inner.min_angle) }
    })
}
