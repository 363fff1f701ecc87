//! The finite-element outputs: the node numbering for the solver
//! (`Options::renumber`) and the matrix pattern in CSR form
//! (`Mesh::node_adjacency`).

use super::boundary::{ffi_boundary, psm_status, Failure};
use super::mesh::{copy_out, psm_mesh};
use super::options::{psm_options, read, update};
use crate::fe::Renumber;

/// `psm_options_set_renumber` value for the stages' own numbering, along
/// the Hilbert curve (the default).
pub const PSM_RENUMBER_HILBERT: i32 = 0;

/// `psm_options_set_renumber` value for reverse Cuthill-McKee (small
/// bandwidth and profile, for banded and skyline solvers).
pub const PSM_RENUMBER_RCM: i32 = 1;

/// `psm_options_set_renumber` value for no renumbering pass.
pub const PSM_RENUMBER_NONE: i32 = 2;

/// Sets how the nodes are numbered once the mesh is made:
/// `PSM_RENUMBER_HILBERT` (0, the default: the stages' order along the
/// Hilbert curve, good for cache), `PSM_RENUMBER_RCM` (1: reverse
/// Cuthill-McKee, triangles sorted by their lowest node) or
/// `PSM_RENUMBER_NONE` (2). The mesh is the same in every case; the report
/// gives the bandwidth and profile before and after. Any other value gives
/// `PSM_INVALID_ARGUMENT`.
///
/// # Safety
/// `options` must be a live handle not used by another thread during the call.
#[no_mangle]
pub unsafe extern "C" fn psm_options_set_renumber(
    options: *mut psm_options,
    renumber: i32,
) -> psm_status {
    ffi_boundary!("psm_options_set_renumber", [options], {
        let renumber = match renumber {
            PSM_RENUMBER_HILBERT => Renumber::Hilbert,
            PSM_RENUMBER_RCM => Renumber::Rcm,
            PSM_RENUMBER_NONE => Renumber::None,
            _ => {
                return Err(Failure::new(
                    psm_status::PSM_INVALID_ARGUMENT,
                    format!(
                        "option renumber = {renumber} is invalid: must be PSM_RENUMBER_HILBERT (0), PSM_RENUMBER_RCM (1) or PSM_RENUMBER_NONE (2)"
                    ),
                ))
            }
        };
        // SAFETY: checked non-NULL by the boundary.
        unsafe { update(options, |o| o.renumber = renumber) }
    })
}

/// Writes the numbering (`PSM_RENUMBER_HILBERT`, `PSM_RENUMBER_RCM` or
/// `PSM_RENUMBER_NONE`) to `*out_renumber`.
///
/// # Safety
/// `options` must be a live handle; `out_renumber` must point to one `int32_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_options_get_renumber(
    options: *const psm_options,
    out_renumber: *mut i32,
) -> psm_status {
    ffi_boundary!("psm_options_get_renumber", [options, out_renumber], {
        // SAFETY: both checked non-NULL; the caller guarantees the rest.
        unsafe {
            read(options, out_renumber, |o| match o.inner.renumber {
                Renumber::Hilbert => PSM_RENUMBER_HILBERT,
                Renumber::Rcm => PSM_RENUMBER_RCM,
                Renumber::None => PSM_RENUMBER_NONE,
            })
        }
    })
}

/// Writes the number of entries of the mesh's matrix pattern (the length
/// of the column array `psm_mesh_node_adjacency_csr` fills) to
/// `*out_nonzeros`; the row array has node count + 1 entries.
///
/// # Safety
/// `mesh` must be a live handle; `out_nonzeros` must point to one `size_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_node_adjacency_count(
    mesh: *const psm_mesh,
    out_nonzeros: *mut usize,
) -> psm_status {
    ffi_boundary!("psm_mesh_node_adjacency_count", [mesh, out_nonzeros], {
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        let pattern = unsafe { (*mesh).inner.node_adjacency() };
        // SAFETY: checked non-NULL; the caller guarantees writable storage.
        unsafe { *out_nonzeros = pattern.columns.len() };
        Ok(())
    })
}

/// Copies the mesh's matrix pattern in compressed sparse row form: two
/// nodes are adjacent when a triangle holds both (its six nodes at order 2),
/// and every node is adjacent to itself. Row i (node i + base) holds the
/// columns `out_columns[out_row_start[i] - base .. out_row_start[i + 1] - base]`,
/// ascending, without repeats, the diagonal among them. Both arrays get the
/// mesh's index base added (1-based: `out_row_start[0]` = 1, as Fortran and
/// MKL's one-based CSR expect).
///
/// `out_row_start` holds `row_capacity` `int64_t` (>= node count + 1),
/// `out_columns` `column_capacity` `int32_t` (>= the count of
/// `psm_mesh_node_adjacency_count`); a smaller array gives
/// `PSM_BUFFER_TOO_SMALL` and nothing is written. The caller owns both.
///
/// # Safety
/// `mesh` must be a live handle; the arrays must hold their capacities.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_node_adjacency_csr(
    mesh: *const psm_mesh,
    out_row_start: *mut i64,
    row_capacity: usize,
    out_columns: *mut i32,
    column_capacity: usize,
) -> psm_status {
    ffi_boundary!(
        "psm_mesh_node_adjacency_csr",
        [mesh, out_row_start, out_columns],
        {
            // SAFETY: checked non-NULL; the caller guarantees a live handle.
            let handle = unsafe { &*mesh };
            let pattern = handle.inner.node_adjacency();
            let base = handle.index_base;
            let rows = pattern.row_start.len();
            if row_capacity < rows || column_capacity < pattern.columns.len() {
                return Err(Failure::new(
                    psm_status::PSM_BUFFER_TOO_SMALL,
                    format!(
                        "node adjacency needs {rows} row starts and {} columns, the arrays hold {row_capacity} and {column_capacity}",
                        pattern.columns.len()
                    ),
                ));
            }
            let starts = pattern
                .row_start
                .iter()
                .map(|&s| s as i64 + i64::from(base));
            // SAFETY: checked non-NULL; the capacities were checked above.
            unsafe {
                copy_out(
                    "node adjacency rows",
                    rows,
                    starts,
                    out_row_start,
                    row_capacity,
                )?
            };
            let columns = pattern.columns.iter().map(|&c| c as i32 + base as i32);
            // SAFETY: as above.
            unsafe {
                copy_out(
                    "node adjacency columns",
                    pattern.columns.len(),
                    columns,
                    out_columns,
                    column_capacity,
                )
            }
        }
    )
}

/// Sets the element order: 1 (linear triangles, the default) or 2 (one
/// mid-edge node per edge, on the B-spline at the arc-length midpoint for a
/// curved boundary or interface edge, at the chord midpoint elsewhere;
/// numbered after the corners unless `PSM_RENUMBER_RCM` interleaves them;
/// the 6-node triangles from `psm_mesh_triangles6`). Other values:
/// `PSM_INVALID_ARGUMENT`.
///
/// # Safety
/// `options` must be a live handle not used by another thread during the call.
#[no_mangle]
pub unsafe extern "C" fn psm_options_set_element_order(
    options: *mut psm_options,
    order: i32,
) -> psm_status {
    ffi_boundary!("psm_options_set_element_order", [options], {
        // A negative order becomes 0, which validation refuses with the rule.
        let order = u32::try_from(order).unwrap_or(0);
        // SAFETY: checked non-NULL by the boundary.
        unsafe { update(options, |o| o.element_order = order) }
    })
}

/// Writes the element order (1 or 2) to `*out_order`.
///
/// # Safety
/// `options` must be a live handle; `out_order` must point to one `int32_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_options_get_element_order(
    options: *const psm_options,
    out_order: *mut i32,
) -> psm_status {
    ffi_boundary!("psm_options_get_element_order", [options, out_order], {
        // SAFETY: both checked non-NULL; the caller guarantees the rest.
        unsafe {
            read(options, out_order, |o| {
                // Options::validate keeps it 1 or 2.
                i32::try_from(o.inner.element_order).unwrap_or(i32::MAX)
            })
        }
    })
}

/// Copies the 6-node triangles of an order-2 mesh, 6 node indices per
/// triangle with the index base added: the corners counter-clockwise (as
/// `psm_mesh_triangles` gives them), then the mid-edge nodes of the edges
/// 0-1, 1-2 and 2-0 (VTK's and Gmsh's order), into `out_triangles`, which
/// holds `capacity` `int32_t` (>= 6 * triangle count, else
/// `PSM_BUFFER_TOO_SMALL` and nothing is written). A mesh of order 1 has
/// no 6-node triangles: `PSM_INVALID_ARGUMENT`, naming the option. The
/// caller owns the array.
///
/// # Safety
/// `mesh` must be a live handle; `out_triangles` must point to `capacity` `int32_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_triangles6(
    mesh: *const psm_mesh,
    out_triangles: *mut i32,
    capacity: usize,
) -> psm_status {
    ffi_boundary!("psm_mesh_triangles6", [mesh, out_triangles], {
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        let handle = unsafe { &*mesh };
        let triangles6 = &handle.inner.triangles6;
        if triangles6.is_empty() && !handle.inner.triangles.is_empty() {
            return Err(Failure::new(
                psm_status::PSM_INVALID_ARGUMENT,
                "the mesh has element order 1 and no 6-node triangles: set psm_options_set_element_order(options, 2) before psm_generate",
            ));
        }
        let base = handle.index_base as i32;
        let values = triangles6
            .iter()
            .flat_map(|nodes| nodes.map(|node| node as i32 + base));
        // SAFETY: checked non-NULL; the caller guarantees `capacity` elements.
        unsafe {
            copy_out(
                "triangles6",
                6 * triangles6.len(),
                values,
                out_triangles,
                capacity,
            )
        }
    })
}

/// Writes the smallest scaled Jacobian of the 6-node triangles of domain
/// `domain` (0: the whole mesh) to `*out_min`: the smallest Bezier
/// coefficient of det J over the largest, per triangle (1 for a
/// straight-sided triangle; psmesh keeps every triangle at 0.2 or above by
/// pulling curved mid-edge nodes towards their chord). A mesh of order 1,
/// or a domain without triangles: `PSM_INVALID_ARGUMENT`, nothing written.
///
/// # Safety
/// `mesh` must be a live handle; `out_min` must point to one `double`.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_min_scaled_jacobian(
    mesh: *const psm_mesh,
    domain: i32,
    out_min: *mut f64,
) -> psm_status {
    ffi_boundary!("psm_mesh_min_scaled_jacobian", [mesh, out_min], {
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        let inner = unsafe { &(*mesh).inner };
        let Some(value) = crate::fe::order2::min_scaled_jacobian(inner, domain) else {
            return Err(Failure::new(
                psm_status::PSM_INVALID_ARGUMENT,
                format!("no 6-node triangles in domain {domain} (0: the whole mesh): the mesh has element order 1 or the domain no triangles"),
            ));
        };
        // SAFETY: checked non-NULL; the caller guarantees writable storage.
        unsafe { *out_min = value };
        Ok(())
    })
}
