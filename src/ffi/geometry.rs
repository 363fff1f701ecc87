//! The geometry handle: points with spacing, domains and their rings.

use std::ffi::{c_char, CStr};

use super::boundary::{ffi_boundary, index_from_c, psm_status, Failure};
use crate::geometry::{Geometry, GeometryError};

/// Opaque handle to a geometry being built: data points (x, y, spacing),
/// sub-domains and their rings. Create with `psm_geometry_new` or
/// `psm_geometry_read_json`, free with `psm_geometry_free`.
#[allow(non_camel_case_types)]
pub struct psm_geometry {
    pub(crate) inner: Geometry,
}

/// Creates an empty geometry.
///
/// On success writes a new handle to `*out_geometry`; the caller owns it and
/// frees it with `psm_geometry_free`. On failure `*out_geometry` is untouched.
///
/// # Safety
/// `out_geometry` must be NULL or point to writable storage for one pointer.
#[no_mangle]
pub unsafe extern "C" fn psm_geometry_new(out_geometry: *mut *mut psm_geometry) -> psm_status {
    ffi_boundary!("psm_geometry_new", [out_geometry], {
        let handle = Box::new(psm_geometry {
            inner: Geometry::new(),
        });
        // SAFETY: checked non-NULL by the boundary; the caller guarantees it is writable.
        unsafe { *out_geometry = Box::into_raw(handle) };
        Ok(())
    })
}

/// Frees a geometry made by `psm_geometry_new` or `psm_geometry_read_json`.
/// `psm_geometry_free(NULL)` does nothing. Meshes made from the geometry stay
/// valid: they own their data.
///
/// # Safety
/// `geometry` must be NULL or a handle from psmesh not freed before.
#[no_mangle]
pub unsafe extern "C" fn psm_geometry_free(geometry: *mut psm_geometry) {
    ffi_boundary!("psm_geometry_free", value = (), {
        if !geometry.is_null() {
            // SAFETY: a handle made by Box::into_raw in this module, freed once.
            drop(unsafe { Box::from_raw(geometry) });
        }
    })
}

/// Appends one data point at (`x`, `y`) with the wanted point `spacing` (the
/// distance to neighbouring nodes, > 0, in the unit of x and y) and writes its
/// 0-based index to `*out_index`.
///
/// A coordinate that is not finite or a spacing that is not positive and
/// finite gives `PSM_INVALID_GEOMETRY` naming the point (the index it would
/// have had); the geometry is left unchanged.
///
/// # Safety
/// `geometry` must be a live handle; `out_index` must point to one `int32_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_geometry_add_point(
    geometry: *mut psm_geometry,
    x: f64,
    y: f64,
    spacing: f64,
    out_index: *mut i32,
) -> psm_status {
    ffi_boundary!("psm_geometry_add_point", [geometry, out_index], {
        // SAFETY: checked non-NULL; the caller guarantees a live, unshared handle.
        let geometry = unsafe { &mut (*geometry).inner };
        check_room(geometry, 1)?;
        check_point_values(geometry.points.len(), &[x, y], &[spacing])?;
        let index = geometry.add_point(x, y, spacing);
        // SAFETY: checked non-NULL; the caller guarantees it is writable.
        unsafe { *out_index = index as i32 };
        Ok(())
    })
}

/// Appends `count` data points and writes the 0-based index of the first to
/// `*out_first` (the others follow in order).
///
/// `xy` holds `2 * count` interleaved coordinates (x0, y0, x1, y1, ...);
/// `spacing` holds `count` wanted point spacings (> 0, unit of x and y). The
/// arrays stay owned by the caller and are only read during the call.
///
/// Every point is checked before any is added: a coordinate that is not
/// finite or a spacing that is not positive and finite gives
/// `PSM_INVALID_GEOMETRY` naming the first such point (by the index it would
/// have had), and the geometry is left unchanged.
///
/// # Safety
/// `geometry` must be a live handle; `xy` must point to `2 * count` doubles,
/// `spacing` to `count` doubles and `out_first` to one `int32_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_geometry_add_points(
    geometry: *mut psm_geometry,
    xy: *const f64,
    spacing: *const f64,
    count: usize,
    out_first: *mut i32,
) -> psm_status {
    ffi_boundary!(
        "psm_geometry_add_points",
        [geometry, xy, spacing, out_first],
        {
            // SAFETY: checked non-NULL; the caller guarantees a live, unshared handle.
            let geometry = unsafe { &mut (*geometry).inner };
            check_room(geometry, count)?;
            // SAFETY: checked non-NULL; the caller guarantees the lengths.
            let (xy, spacing) = unsafe {
                (
                    std::slice::from_raw_parts(xy, 2 * count),
                    std::slice::from_raw_parts(spacing, count),
                )
            };
            check_point_values(geometry.points.len(), xy, spacing)?;
            let first = geometry.add_points(xy, spacing)?;
            // SAFETY: checked non-NULL; the caller guarantees it is writable.
            unsafe { *out_first = first as i32 };
            Ok(())
        }
    )
}

/// Adds an empty sub-domain with the integer `id` (> 0, unique in the
/// geometry); every triangle meshed in it reports this id. Add its rings with
/// `psm_geometry_add_ring`, the outer one first.
///
/// # Safety
/// `geometry` must be a live handle.
#[no_mangle]
pub unsafe extern "C" fn psm_geometry_add_domain(
    geometry: *mut psm_geometry,
    id: i32,
) -> psm_status {
    ffi_boundary!("psm_geometry_add_domain", [geometry], {
        // SAFETY: checked non-NULL; the caller guarantees a live, unshared handle.
        let geometry = unsafe { &mut (*geometry).inner };
        geometry.add_domain(id)?;
        Ok(())
    })
}

/// Adds a closed ring to the domain with id `domain_id`: the first ring of a
/// domain is its outer boundary (counter-clockwise), the others are inner
/// boundaries (clockwise); a ring given the other way round is reversed.
///
/// `points` holds `count` (>= 3) 0-based point indices, each point at most
/// once; edge k runs from `points[k]` to `points[(k + 1) % count]`. `curved`
/// is NULL (every edge straight) or holds `count` flags, non-zero for a
/// curved edge k. Both arrays stay owned by the caller and are only read
/// during the call.
///
/// Checked here, in this order, each failure naming the domain, the ring
/// (its position in the domain, 0 = outer) and the point: an unknown
/// `domain_id` (`PSM_INVALID_INDEX`), fewer than 3 points
/// (`PSM_INVALID_GEOMETRY`), a negative or out-of-range index
/// (`PSM_INVALID_INDEX`), a point listed twice (`PSM_INVALID_GEOMETRY`). On
/// any failure the geometry is left unchanged. The rules between rings
/// (crossings, orientation, nesting) are checked by `psm_geometry_validate`
/// and `psm_generate`.
///
/// # Safety
/// `geometry` must be a live handle; `points` must point to `count` `int32_t`;
/// `curved` must be NULL or point to `count` `int32_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_geometry_add_ring(
    geometry: *mut psm_geometry,
    domain_id: i32,
    points: *const i32,
    count: usize,
    curved: *const i32,
) -> psm_status {
    ffi_boundary!("psm_geometry_add_ring", [geometry, points], {
        // SAFETY: checked non-NULL; the caller guarantees a live, unshared handle.
        let geometry = unsafe { &mut (*geometry).inner };
        // SAFETY: checked non-NULL; the caller guarantees the length.
        let given = unsafe { std::slice::from_raw_parts(points, count) };
        let ring_position = geometry
            .domains
            .iter()
            .find(|domain| domain.id == domain_id)
            .map(|domain| domain.rings.len())
            .ok_or(GeometryError::UnknownDomain { id: domain_id })?;
        if count < 3 {
            return Err(GeometryError::RingTooShort {
                domain: domain_id,
                ring: ring_position,
                points: count,
            }
            .into());
        }
        let indices = given
            .iter()
            .enumerate()
            .map(|(position, &index)| {
                index_from_c(
                    index,
                    &format!(
                        "domain {domain_id}, ring {ring_position}: point at position {position}"
                    ),
                )
            })
            .collect::<Result<Vec<u32>, Failure>>()?;
        check_range(geometry, &indices, |position, index, point_count| {
            GeometryError::RingPointOutOfRange {
                domain: domain_id,
                ring: ring_position,
                position,
                index,
                point_count,
            }
        })?;
        if let Some((index, first, second)) = first_repeat(&indices) {
            return Err(GeometryError::RepeatedRingPoint {
                domain: domain_id,
                ring: ring_position,
                index,
                first,
                second,
            }
            .into());
        }
        let flags = if curved.is_null() {
            None
        } else {
            // SAFETY: non-NULL here; the caller guarantees `count` flags.
            let raw = unsafe { std::slice::from_raw_parts(curved, count) };
            Some(raw.iter().map(|&flag| flag != 0).collect::<Vec<bool>>())
        };
        geometry.add_ring(domain_id, &indices, flags.as_deref())?;
        Ok(())
    })
}

/// Adds an embedded point: the data point with 0-based index `point` (added
/// before) must become a mesh node, e.g. a well. It must lie inside a domain
/// (checked by `psm_geometry_validate` / `psm_generate`). A negative or
/// out-of-range index gives `PSM_INVALID_INDEX` naming the embedded point,
/// and the geometry is left unchanged.
///
/// # Safety
/// `geometry` must be a live handle.
#[no_mangle]
pub unsafe extern "C" fn psm_geometry_add_embedded_point(
    geometry: *mut psm_geometry,
    point: i32,
) -> psm_status {
    ffi_boundary!("psm_geometry_add_embedded_point", [geometry], {
        // SAFETY: checked non-NULL; the caller guarantees a live, unshared handle.
        let geometry = unsafe { &mut (*geometry).inner };
        let position = geometry.embedded.points.len();
        let point = index_from_c(point, &format!("embedded point {position}"))?;
        geometry.add_embedded_point(point)?;
        Ok(())
    })
}

/// Adds an embedded line: the open chain through the `count` (>= 2) 0-based
/// point indices in `points` must become a chain of mesh edges, e.g. a river
/// or a fault. Its segments come back from `psm_mesh_boundary_edges` with
/// domain 0, the line's position (in the order lines were added) as the ring
/// and the segment position as the edge. The array stays owned by the caller
/// and is only read during the call.
///
/// Checked here, each failure naming the line (its position) and the point:
/// fewer than 2 points (`PSM_INVALID_GEOMETRY`), a negative or out-of-range
/// index (`PSM_INVALID_INDEX`), a point listed twice
/// (`PSM_INVALID_GEOMETRY`). On any failure the geometry is left unchanged.
/// Whether the line lies inside a domain is checked by
/// `psm_geometry_validate` and `psm_generate`, which also repair it: a line
/// crossing another line or a ring edge gets a node at the crossing in both,
/// a line point on a ring edge splits the edge, and the pieces outside every
/// domain are dropped (a line that leaves and comes back keeps its first
/// piece; each further piece is appended after the lines added). The
/// counts are in `psm_report`; segment positions in the mesh's boundary
/// edges count the points the repairs added.
///
/// # Safety
/// `geometry` must be a live handle; `points` must point to `count` `int32_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_geometry_add_embedded_line(
    geometry: *mut psm_geometry,
    points: *const i32,
    count: usize,
) -> psm_status {
    ffi_boundary!("psm_geometry_add_embedded_line", [geometry, points], {
        // SAFETY: checked non-NULL; the caller guarantees a live, unshared handle.
        let geometry = unsafe { &mut (*geometry).inner };
        // SAFETY: checked non-NULL; the caller guarantees the length.
        let given = unsafe { std::slice::from_raw_parts(points, count) };
        let line = geometry.embedded.lines.len();
        if count < 2 {
            return Err(GeometryError::EmbeddedLineTooShort {
                line,
                points: count,
            }
            .into());
        }
        let indices = given
            .iter()
            .enumerate()
            .map(|(position, &index)| {
                index_from_c(
                    index,
                    &format!("embedded line {line}: point at position {position}"),
                )
            })
            .collect::<Result<Vec<u32>, Failure>>()?;
        check_range(geometry, &indices, |position, index, point_count| {
            GeometryError::EmbeddedLinePointOutOfRange {
                line,
                position,
                index,
                point_count,
            }
        })?;
        if let Some((index, first, second)) = first_repeat(&indices) {
            return Err(GeometryError::RepeatedLinePoint {
                line,
                index,
                first,
                second,
            }
            .into());
        }
        geometry.add_embedded_line(&indices)?;
        Ok(())
    })
}

/// Checks every rule of the geometry format without meshing, after the
/// repairs of drawn topology that `psm_generate` makes too (points on edges
/// split them, crossing lines get a node, lines are clipped to the
/// domains). Returns `PSM_OK`, or the status of the first broken rule with
/// `psm_last_error_message` naming it and its place (domain, ring, point,
/// edge) and saying whether edges cross, touch or overlap.
///
/// # Safety
/// `geometry` must be a live handle.
#[no_mangle]
pub unsafe extern "C" fn psm_geometry_validate(geometry: *const psm_geometry) -> psm_status {
    ffi_boundary!("psm_geometry_validate", [geometry], {
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        let geometry = unsafe { &(*geometry).inner };
        geometry.validate()?;
        Ok(())
    })
}

/// Reads a geometry from the file at `path` (a NUL-terminated file name) in
/// the `psmesh-geometry` JSON format, version 1, and writes a new handle to
/// `*out_geometry`; the caller frees it with `psm_geometry_free`.
///
/// A file that cannot be read gives `PSM_IO`, text that is not the format
/// gives `PSM_PARSE`. Point indices in the file are 0-based. A background
/// mesh file named by the geometry's `spacing_fields` (relative to the
/// geometry file) is read too: unreadable, `PSM_IO`; without its point
/// array `spacing`, `PSM_INVALID_GEOMETRY`.
///
/// # Safety
/// `path` must be a NUL-terminated string; `out_geometry` must point to
/// writable storage for one pointer.
#[no_mangle]
pub unsafe extern "C" fn psm_geometry_read_json(
    path: *const c_char,
    out_geometry: *mut *mut psm_geometry,
) -> psm_status {
    ffi_boundary!("psm_geometry_read_json", [path, out_geometry], {
        // SAFETY: checked non-NULL; the caller guarantees NUL termination.
        let bytes = unsafe { CStr::from_ptr(path) }.to_bytes();
        let path = path_from_bytes(bytes)?;
        let mut geometry = Geometry::from_json_file(&path)?;
        // The background mesh file its `spacing_fields` name, if any.
        crate::export::read_background_mesh_file(&mut geometry)?;
        let handle = Box::new(psm_geometry { inner: geometry });
        // SAFETY: checked non-NULL; the caller guarantees it is writable.
        unsafe { *out_geometry = Box::into_raw(handle) };
        Ok(())
    })
}

#[cfg(unix)]
fn path_from_bytes(bytes: &[u8]) -> Result<std::path::PathBuf, Failure> {
    use std::os::unix::ffi::OsStrExt;
    Ok(std::path::PathBuf::from(std::ffi::OsStr::from_bytes(bytes)))
}

#[cfg(not(unix))]
fn path_from_bytes(bytes: &[u8]) -> Result<std::path::PathBuf, Failure> {
    std::str::from_utf8(bytes)
        .map(std::path::PathBuf::from)
        .map_err(|_| Failure::new(psm_status::PSM_INVALID_ARGUMENT, "path is not UTF-8"))
}

/// Point indices go out to C as `int32_t`: refuse points past `i32::MAX`.
fn check_room(geometry: &Geometry, more: usize) -> Result<(), Failure> {
    let total = geometry.points.len().saturating_add(more);
    if total > i32::MAX as usize {
        return Err(Failure::new(
            psm_status::PSM_LIMIT_REACHED,
            format!(
                "{total} points would exceed the limit of {} points",
                i32::MAX
            ),
        ));
    }
    Ok(())
}

/// The add-time form of the point rule of validation: finite coordinates and
/// a positive finite spacing. `first` is the index the first point would get.
/// `xy` has two values per spacing (the caller's slices).
fn check_point_values(first: usize, xy: &[f64], spacing: &[f64]) -> Result<(), Failure> {
    for (offset, (p, &spacing)) in xy.chunks_exact(2).zip(spacing).enumerate() {
        let point = u32::try_from(first + offset).unwrap_or(u32::MAX);
        let (x, y) = (p[0], p[1]);
        if !x.is_finite() || !y.is_finite() {
            return Err(GeometryError::NonFiniteCoordinate { point, x, y }.into());
        }
        if !(spacing > 0.0 && spacing.is_finite()) {
            return Err(GeometryError::InvalidSpacing { point, spacing }.into());
        }
    }
    Ok(())
}

/// The first index that is not a point of `geometry`, as the error `error`
/// builds from (position, index, point count).
fn check_range(
    geometry: &Geometry,
    indices: &[u32],
    error: impl FnOnce(usize, u32, usize) -> GeometryError,
) -> Result<(), Failure> {
    let point_count = geometry.points.len();
    match indices
        .iter()
        .enumerate()
        .find(|(_, &index)| index as usize >= point_count)
    {
        Some((position, &index)) => Err(error(position, index, point_count).into()),
        None => Ok(()),
    }
}

/// The first point listed twice: (point, first position, second position).
fn first_repeat(indices: &[u32]) -> Option<(u32, usize, usize)> {
    let mut seen = std::collections::HashMap::with_capacity(indices.len());
    indices.iter().enumerate().find_map(|(position, &index)| {
        seen.insert(index, position)
            .map(|first| (index, first, position))
    })
}
