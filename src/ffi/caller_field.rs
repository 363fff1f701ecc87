//! The caller's spacing fields on a geometry handle: a background mesh, a
//! spacing function (a C function pointer with a user pointer) and a
//! raster. Each is combined with the data points' spacings by the minimum
//! and limited by the gradation (ARCHITECTURE.md, "The spacing field").

use std::ffi::c_void;

use super::boundary::{ffi_boundary, index_from_c, psm_status, Failure};
use super::geometry::psm_geometry;
use crate::geometry::{BackgroundMesh, CallerFields, SpacingFunction, SpacingRaster};

/// A spacing function: the wanted spacing at (`x`, `y`), `user` the pointer
/// given to `psm_geometry_set_spacing_function`. It must return a positive
/// finite value.
#[allow(non_camel_case_types)]
pub type psm_spacing_function = Option<unsafe extern "C" fn(f64, f64, *mut c_void) -> f64>;

/// The C function and its user pointer. psmesh calls it only from the
/// thread that calls `psm_generate`, during the call: the spacing field is
/// built on that thread before any worker thread starts, so the pointers
/// never go to another thread in use.
struct CFunction {
    function: unsafe extern "C" fn(f64, f64, *mut c_void) -> f64,
    user: *mut c_void,
}

// SAFETY: the pair is only called on the thread that runs the mesher (see
// above); the geometry handle that holds it may be moved between threads as
// any handle, which the caller's contract (one thread at a time) covers.
unsafe impl Send for CFunction {}
// SAFETY: as above: never called from two threads at once by psmesh.
unsafe impl Sync for CFunction {}

impl CFunction {
    fn call(&self, x: f64, y: f64) -> f64 {
        // SAFETY: the caller of psm_geometry_set_spacing_function guarantees
        // the function and its user pointer stay valid while the geometry
        // is meshed.
        unsafe { (self.function)(x, y, self.user) }
    }
}

/// Checks the fields a setter is about to install, so that a bad one is
/// refused at once (and again by `psm_generate`).
fn check(fields: CallerFields) -> Result<CallerFields, Failure> {
    fields.check()?;
    Ok(fields)
}

/// Sets the geometry's background mesh (replacing an earlier one): the
/// wanted spacing `spacing[k]` at node k (`xy[2k]`, `xy[2k+1]`), linear
/// inside each of the `triangle_count` triangles (`triangles[3t..3t+3]`,
/// 0-based node indices, counter-clockwise). Points outside it keep the
/// geometry's own spacing. The arrays stay owned by the caller and are
/// copied during the call.
///
/// A negative node index gives `PSM_INVALID_INDEX`; a node index out of
/// range, an inverted or flat triangle, a node whose spacing is not
/// positive and finite or whose coordinates are not finite give
/// `PSM_INVALID_GEOMETRY`, each naming the triangle or node. On failure the
/// geometry is left unchanged.
///
/// # Safety
/// `geometry` must be a live handle; `xy` must point to `2 * node_count`
/// doubles, `spacing` to `node_count` doubles and `triangles` to
/// `3 * triangle_count` `int32_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_geometry_set_background_mesh(
    geometry: *mut psm_geometry,
    xy: *const f64,
    spacing: *const f64,
    node_count: usize,
    triangles: *const i32,
    triangle_count: usize,
) -> psm_status {
    ffi_boundary!(
        "psm_geometry_set_background_mesh",
        [geometry, xy, spacing, triangles],
        {
            // SAFETY: checked non-NULL; the caller guarantees a live, unshared handle.
            let geometry = unsafe { &mut (*geometry).inner };
            // SAFETY: checked non-NULL; the caller guarantees the lengths.
            let (xy, spacing, corners) = unsafe {
                (
                    std::slice::from_raw_parts(xy, 2 * node_count),
                    std::slice::from_raw_parts(spacing, node_count),
                    std::slice::from_raw_parts(triangles, 3 * triangle_count),
                )
            };
            let mut mesh_triangles = Vec::with_capacity(triangle_count);
            for (t, c) in corners.chunks_exact(3).enumerate() {
                let mut tri = [0u32; 3];
                for k in 0..3 {
                    tri[k] =
                        index_from_c(c[k], &format!("background mesh triangle {t}: corner {k}"))?;
                }
                mesh_triangles.push(tri);
            }
            let mesh = BackgroundMesh {
                nodes: xy.chunks_exact(2).map(|p| [p[0], p[1]]).collect(),
                triangles: mesh_triangles,
                spacing: spacing.to_vec(),
            };
            let fields = check(CallerFields {
                background_mesh: Some(std::sync::Arc::new(mesh)),
                ..CallerFields::default()
            })?;
            geometry.caller_fields.background_mesh = fields.background_mesh;
            Ok(())
        }
    )
}

/// Sets the geometry's spacing function (replacing an earlier one): the
/// wanted spacing at (x, y) is `function(x, y, user)`. psmesh calls it only
/// from the thread that calls `psm_generate`, during that call, a bounded
/// number of times, at the nodes of its background triangulation; never from a worker thread, never after the
/// call returns. A value that is not positive and finite stops that call
/// with `PSM_INVALID_GEOMETRY` and a message naming x, y and the value (no
/// mesh is made). `user` may be NULL; it and the function must stay valid
/// while the geometry is meshed.
///
/// # Safety
/// `geometry` must be a live handle; `function` must be NULL (refused with
/// `PSM_NULL_ARGUMENT`) or a function safe to call with `user`.
#[no_mangle]
pub unsafe extern "C" fn psm_geometry_set_spacing_function(
    geometry: *mut psm_geometry,
    function: psm_spacing_function,
    user: *mut c_void,
) -> psm_status {
    ffi_boundary!("psm_geometry_set_spacing_function", [geometry], {
        let Some(function) = function else {
            return Err(Failure::new(
                psm_status::PSM_NULL_ARGUMENT,
                "argument `function` is NULL".to_string(),
            ));
        };
        // SAFETY: checked non-NULL; the caller guarantees a live, unshared handle.
        let geometry = unsafe { &mut (*geometry).inner };
        let c = CFunction { function, user };
        geometry.caller_fields.function = Some(SpacingFunction::new(move |x, y| c.call(x, y)));
        Ok(())
    })
}

/// Sets the geometry's spacing raster (replacing an earlier one): `nx` x
/// `ny` square cells of side `cell_size` from the lower-left corner
/// (`x0`, `y0`); `values[j * nx + i]` is the wanted spacing at the centre
/// of cell (i, j), row j = 0 the lowest (south) row; NaN is "no
/// constraint". Bilinear between the centres, constant beyond the outer
/// centres, no constraint outside the grid. The array stays owned by the
/// caller and is copied during the call.
///
/// A cell size that is not positive and finite, a zero `nx` or `ny`, a
/// value that is neither NaN nor positive and finite (naming its column
/// and row) or a raster with no valid cell give `PSM_INVALID_GEOMETRY`; on
/// failure the geometry is left unchanged.
///
/// # Safety
/// `geometry` must be a live handle; `values` must point to `nx * ny`
/// doubles.
#[no_mangle]
pub unsafe extern "C" fn psm_geometry_set_spacing_raster(
    geometry: *mut psm_geometry,
    x0: f64,
    y0: f64,
    cell_size: f64,
    nx: usize,
    ny: usize,
    values: *const f64,
) -> psm_status {
    ffi_boundary!("psm_geometry_set_spacing_raster", [geometry, values], {
        // SAFETY: checked non-NULL; the caller guarantees a live, unshared handle.
        let geometry = unsafe { &mut (*geometry).inner };
        let count = nx.checked_mul(ny).ok_or_else(|| {
            Failure::new(
                psm_status::PSM_INVALID_GEOMETRY,
                format!("spacing raster: {nx} x {ny} cells"),
            )
        })?;
        // SAFETY: checked non-NULL; the caller guarantees the length.
        let values = unsafe { std::slice::from_raw_parts(values, count) };
        let raster = SpacingRaster {
            origin: [x0, y0],
            cell_size,
            nx,
            ny,
            values: values.to_vec(),
        };
        let fields = check(CallerFields {
            raster: Some(std::sync::Arc::new(raster)),
            ..CallerFields::default()
        })?;
        geometry.caller_fields.raster = fields.raster;
        Ok(())
    })
}
