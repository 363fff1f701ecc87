//! Domains in parallel, subsets of domains, and one domain's own mesh: the
//! options `Options::threads` and `Options::domains`, and the queries over
//! `Mesh::domain_mesh`.
//!
//! A run over a subset of the domains gives exactly the nodes along every
//! shared edge, and exactly the triangles of those domains, that the
//! whole-model run gives, so separate processes (MPI ranks) can each mesh
//! their own domains without communicating.

use super::boundary::{ffi_boundary, psm_status, Failure};
use super::mesh::{copy_out, psm_mesh};
use super::options::{psm_options, read, update};
use crate::mesh::DomainMesh;

/// Sets the number of worker threads for the per-domain stages (interior
/// points, smoothing), in [0, 1024]; 0 (the default) uses one per core. The
/// mesh is bitwise the same for every thread count. Out of range (negative
/// or above 1024): `PSM_INVALID_ARGUMENT`, and the options are unchanged.
///
/// # Safety
/// `options` must be a live handle not used by another thread during the call.
#[no_mangle]
pub unsafe extern "C" fn psm_options_set_threads(
    options: *mut psm_options,
    threads: i32,
) -> psm_status {
    ffi_boundary!("psm_options_set_threads", [options], {
        let Ok(threads) = usize::try_from(threads) else {
            return Err(Failure::new(
                psm_status::PSM_INVALID_ARGUMENT,
                format!("option threads = {threads} is invalid: must be in [0, 1024]"),
            ));
        };
        // SAFETY: checked non-NULL by the boundary.
        unsafe { update(options, |o| o.threads = threads) }
    })
}

/// Writes the number of worker threads (0: one per core) to `*out_threads`.
///
/// # Safety
/// `options` must be a live handle; `out_threads` must point to one `int32_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_options_get_threads(
    options: *const psm_options,
    out_threads: *mut i32,
) -> psm_status {
    ffi_boundary!("psm_options_get_threads", [options, out_threads], {
        // SAFETY: both checked non-NULL; the caller guarantees the rest.
        unsafe {
            read(options, out_threads, |o| {
                // Options::validate keeps it at most 1024.
                i32::try_from(o.inner.threads).unwrap_or(i32::MAX)
            })
        }
    })
}

/// Sets the domains to mesh: the `count` domain ids in `ids` (the ids given
/// to `psm_geometry_add_domain`, never shifted by the index base). `count` 0
/// meshes every domain (the default); `ids` may be NULL only then, otherwise
/// a NULL `ids` gives `PSM_NULL_ARGUMENT`. The list is copied: `ids` stays
/// the caller's and is only read during the call.
///
/// The ids are checked against the geometry by `psm_generate`: an id that
/// names no domain, or one named twice, makes it fail with
/// `PSM_INVALID_ARGUMENT` naming `domains`. The mesh of a subset has exactly
/// the triangles of those domains, and the nodes along their rings, that the
/// whole-model run has.
///
/// # Safety
/// `options` must be a live handle not used by another thread during the
/// call; `ids` must be NULL (with `count` 0) or point to `count` `int32_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_options_set_domains(
    options: *mut psm_options,
    ids: *const i32,
    count: usize,
) -> psm_status {
    ffi_boundary!("psm_options_set_domains", [options], {
        let list = if count == 0 {
            Vec::new()
        } else if ids.is_null() {
            return Err(Failure::new(
                psm_status::PSM_NULL_ARGUMENT,
                format!("argument `ids` is NULL with count {count}"),
            ));
        } else {
            // SAFETY: non-NULL; the caller guarantees `count` readable elements.
            unsafe { std::slice::from_raw_parts(ids, count) }.to_vec()
        };
        // SAFETY: checked non-NULL by the boundary.
        unsafe { update(options, |o| o.domains = list) }
    })
}

/// Writes the number of domain ids set by `psm_options_set_domains` to
/// `*out_count` (0: every domain is meshed).
///
/// # Safety
/// `options` must be a live handle; `out_count` must point to one `size_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_options_domain_count(
    options: *const psm_options,
    out_count: *mut usize,
) -> psm_status {
    ffi_boundary!("psm_options_domain_count", [options, out_count], {
        // SAFETY: both checked non-NULL; the caller guarantees the rest.
        unsafe { read(options, out_count, |o| o.inner.domains.len()) }
    })
}

/// Copies the domain ids set by `psm_options_set_domains`, in the order they
/// were given, into `out_ids`, which holds `capacity` `int32_t` (>=
/// `psm_options_domain_count`, else `PSM_BUFFER_TOO_SMALL` and nothing is
/// written). The caller owns `out_ids`.
///
/// # Safety
/// `options` must be a live handle; `out_ids` must point to `capacity` `int32_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_options_get_domains(
    options: *const psm_options,
    out_ids: *mut i32,
    capacity: usize,
) -> psm_status {
    ffi_boundary!("psm_options_get_domains", [options, out_ids], {
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        let domains = unsafe { &(*options).inner.domains };
        // SAFETY: checked non-NULL; the caller guarantees `capacity` elements.
        unsafe {
            copy_out(
                "domains",
                domains.len(),
                domains.iter().copied(),
                out_ids,
                capacity,
            )
        }
    })
}

/// The mesh of one domain, or `PSM_INVALID_INDEX` naming the domain when no
/// triangle of the mesh has that id.
///
/// # Safety
/// `mesh` must be non-NULL and a live handle.
unsafe fn domain_of(mesh: *const psm_mesh, domain: i32) -> Result<(DomainMesh, i32), Failure> {
    // SAFETY: checked non-NULL by the boundary; the caller guarantees a live handle.
    let handle = unsafe { &*mesh };
    let base = handle.index_base as i32;
    handle
        .inner
        .domain_mesh(domain)
        .map(|d| (d, base))
        .ok_or_else(|| {
            let mut ids: Vec<i32> = handle.inner.triangle_domain.clone();
            ids.sort_unstable();
            ids.dedup();
            let ids: Vec<String> = ids.iter().map(i32::to_string).collect();
            Failure::new(
                psm_status::PSM_INVALID_INDEX,
                format!(
                    "domain {domain} has no triangles in this mesh (its domains: {})",
                    ids.join(", ")
                ),
            )
        })
}

/// Writes the number of nodes of domain `domain`'s own mesh (the nodes its
/// triangles use, shared nodes included) to `*out_count`. A domain id with
/// no triangles in the mesh (not in the geometry, or not meshed in a subset
/// run) gives `PSM_INVALID_INDEX`. Each `psm_mesh_domain_*` call takes time
/// linear in the size of the whole mesh.
///
/// # Safety
/// `mesh` must be a live handle; `out_count` must point to one `size_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_domain_node_count(
    mesh: *const psm_mesh,
    domain: i32,
    out_count: *mut usize,
) -> psm_status {
    ffi_boundary!("psm_mesh_domain_node_count", [mesh, out_count], {
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        let (part, _) = unsafe { domain_of(mesh, domain) }?;
        // SAFETY: checked non-NULL; the caller guarantees writable storage.
        unsafe { *out_count = part.nodes.len() };
        Ok(())
    })
}

/// Writes the number of triangles of domain `domain` to `*out_count`. An
/// unknown domain gives `PSM_INVALID_INDEX`.
///
/// # Safety
/// `mesh` must be a live handle; `out_count` must point to one `size_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_domain_triangle_count(
    mesh: *const psm_mesh,
    domain: i32,
    out_count: *mut usize,
) -> psm_status {
    ffi_boundary!("psm_mesh_domain_triangle_count", [mesh, out_count], {
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        let (part, _) = unsafe { domain_of(mesh, domain) }?;
        // SAFETY: checked non-NULL; the caller guarantees writable storage.
        unsafe { *out_count = part.triangles.len() };
        Ok(())
    })
}

/// Copies the coordinates of domain `domain`'s nodes, interleaved (x0, y0,
/// x1, y1, ...) in its local numbering (the whole mesh's node order with the
/// other domains' nodes left out), into `out_xy`, which holds `capacity`
/// doubles (>= 2 * `psm_mesh_domain_node_count`, else `PSM_BUFFER_TOO_SMALL`
/// and nothing is written). An unknown domain gives `PSM_INVALID_INDEX`. The
/// caller owns `out_xy`.
///
/// # Safety
/// `mesh` must be a live handle; `out_xy` must point to `capacity` doubles.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_domain_node_xy(
    mesh: *const psm_mesh,
    domain: i32,
    out_xy: *mut f64,
    capacity: usize,
) -> psm_status {
    ffi_boundary!("psm_mesh_domain_node_xy", [mesh, out_xy], {
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        let (part, _) = unsafe { domain_of(mesh, domain) }?;
        let values = part.nodes.iter().flat_map(|node| *node);
        // SAFETY: checked non-NULL; the caller guarantees `capacity` elements.
        unsafe {
            copy_out(
                "domain node xy",
                2 * part.nodes.len(),
                values,
                out_xy,
                capacity,
            )
        }
    })
}

/// Copies the triangles of domain `domain`, 3 local node indices per
/// triangle (positions in `psm_mesh_domain_node_xy`'s array with the mesh's
/// index base added), counter-clockwise, in the whole mesh's triangle order,
/// into `out_triangles`, which holds `capacity` `int32_t` (>= 3 *
/// `psm_mesh_domain_triangle_count`, else `PSM_BUFFER_TOO_SMALL` and nothing
/// is written). An unknown domain gives `PSM_INVALID_INDEX`. The caller owns
/// `out_triangles`.
///
/// # Safety
/// `mesh` must be a live handle; `out_triangles` must point to `capacity` `int32_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_domain_triangles(
    mesh: *const psm_mesh,
    domain: i32,
    out_triangles: *mut i32,
    capacity: usize,
) -> psm_status {
    ffi_boundary!("psm_mesh_domain_triangles", [mesh, out_triangles], {
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        let (part, base) = unsafe { domain_of(mesh, domain) }?;
        let values = part
            .triangles
            .iter()
            .flat_map(|corners| corners.map(|node| node as i32 + base));
        // SAFETY: checked non-NULL; the caller guarantees `capacity` elements.
        unsafe {
            copy_out(
                "domain triangles",
                3 * part.triangles.len(),
                values,
                out_triangles,
                capacity,
            )
        }
    })
}

/// Copies the node map of domain `domain`: entry l is the whole mesh's node
/// index of local node l (both in the mesh's index base; ascending), into
/// `out_map`, which holds `capacity` `int32_t` (>=
/// `psm_mesh_domain_node_count`, else `PSM_BUFFER_TOO_SMALL` and nothing is
/// written). An unknown domain gives `PSM_INVALID_INDEX`. The caller owns
/// `out_map`.
///
/// # Safety
/// `mesh` must be a live handle; `out_map` must point to `capacity` `int32_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_domain_node_map(
    mesh: *const psm_mesh,
    domain: i32,
    out_map: *mut i32,
    capacity: usize,
) -> psm_status {
    ffi_boundary!("psm_mesh_domain_node_map", [mesh, out_map], {
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        let (part, base) = unsafe { domain_of(mesh, domain) }?;
        let values = part.global_node.iter().map(|&node| node as i32 + base);
        // SAFETY: checked non-NULL; the caller guarantees `capacity` elements.
        unsafe {
            copy_out(
                "domain node map",
                part.global_node.len(),
                values,
                out_map,
                capacity,
            )
        }
    })
}
