//! Domains in parallel, subsets of domains, and one domain's own mesh: the
//! options `Options::threads` and `Options::domains`, and the queries over
//! `Mesh::domain_mesh`.
//!
//! A run over a subset of the domains gives exactly the nodes along every
//! shared edge, and exactly the triangles of those domains, that the
//! whole-model run gives, so separate processes (MPI ranks) can each mesh
//! their own domains without communicating.

use std::collections::BTreeSet;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;

use super::boundary::{ffi_boundary, psm_status, Failure};
use super::geometry::psm_geometry;
use super::mesh::{copy_out, psm_mesh};
use super::options::{psm_options, read, update};
use crate::mesh::{DomainMesh, Mesh};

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

/// The per-domain meshes of one mesh handle, each built on its first query
/// and kept until the handle is freed, so that a host looping over the
/// `psm_mesh_domain_*` getters of a domain builds its mesh once. Only the
/// domains queried are built (unless the options asked for every one at
/// `psm_generate`), so the memory held grows with what the host asks for,
/// up to one more copy of the mesh.
///
/// Thread safety: one slot per domain, each a `OnceLock`, so several host
/// threads may query one mesh handle at the same time (the `psm_mesh_*`
/// queries only read it); a domain's mesh is built by the first of them
/// while the others wait, and never twice.
#[derive(Debug, Default)]
pub(crate) struct DomainCache {
    /// The mesh's domain ids, ascending, each with its mesh once built.
    slots: Vec<(i32, OnceLock<Option<DomainMesh>>)>,
    /// How many domain meshes were built (`psm_mesh_domain_builds`).
    builds: AtomicUsize,
}

impl DomainCache {
    /// An empty slot for every domain id that has triangles in `mesh`.
    pub(crate) fn new(mesh: &Mesh) -> Self {
        let ids: BTreeSet<i32> = mesh.triangle_domain.iter().copied().collect();
        DomainCache {
            slots: ids.into_iter().map(|id| (id, OnceLock::new())).collect(),
            builds: AtomicUsize::new(0),
        }
    }

    /// `new`, with every domain's mesh built at once.
    pub(crate) fn built(mesh: &Mesh) -> Self {
        let cache = Self::new(mesh);
        for (id, _) in &cache.slots {
            cache.get(mesh, *id);
        }
        cache
    }

    /// The mesh of `domain` (of `mesh`, the mesh this cache was made for),
    /// built now if no query built it before; `None` for an id with no
    /// triangles.
    fn get(&self, mesh: &Mesh, domain: i32) -> Option<&DomainMesh> {
        let k = self
            .slots
            .binary_search_by_key(&domain, |(id, _)| *id)
            .ok()?;
        self.slots[k]
            .1
            .get_or_init(|| {
                self.builds.fetch_add(1, Ordering::Relaxed);
                mesh.domain_mesh(domain)
            })
            .as_ref()
    }

    /// The domain ids, ascending.
    fn ids(&self) -> impl Iterator<Item = i32> + '_ {
        self.slots.iter().map(|(id, _)| *id)
    }
}

/// The mesh of one domain, or `PSM_INVALID_INDEX` naming the domain when no
/// triangle of the mesh has that id.
///
/// # Safety
/// `mesh` must be non-NULL and a live handle.
unsafe fn domain_of<'a>(
    mesh: *const psm_mesh,
    domain: i32,
) -> Result<(&'a DomainMesh, i32), Failure> {
    // SAFETY: checked non-NULL by the boundary; the caller guarantees a live handle.
    let handle = unsafe { &*mesh };
    let base = handle.index_base as i32;
    handle
        .domains
        .get(&handle.inner, domain)
        .map(|d| (d, base))
        .ok_or_else(|| {
            let ids: Vec<String> = handle.domains.ids().map(|id| id.to_string()).collect();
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
/// run) gives `PSM_INVALID_INDEX`. The first `psm_mesh_domain_*` query of a
/// domain builds its mesh (time linear in the size of the whole mesh) and
/// the handle keeps it, so the other queries of that domain only copy it
/// out; `psm_options_set_domain_meshes_eager` builds every domain's at
/// `psm_generate` instead. Several threads may query one mesh handle at
/// the same time.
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

/// Writes to `*out_builds` how many per-domain meshes this handle has built
/// so far (each domain's at most once: by its first `psm_mesh_domain_*`
/// query, or all at `psm_generate` with
/// `psm_options_set_domain_meshes_eager`). A diagnostic, for checking that
/// a host's queries do not rebuild; meshing never depends on it.
///
/// # Safety
/// `mesh` must be a live handle; `out_builds` must point to one `size_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_domain_builds(
    mesh: *const psm_mesh,
    out_builds: *mut usize,
) -> psm_status {
    ffi_boundary!("psm_mesh_domain_builds", [mesh, out_builds], {
        // SAFETY: both checked non-NULL; the caller guarantees a live handle
        // and writable storage.
        unsafe { *out_builds = (*mesh).domains.builds.load(Ordering::Relaxed) };
        Ok(())
    })
}

/// With `eager` = 1, asks `psm_generate` to build every domain's own mesh
/// at once, rather than on each domain's first `psm_mesh_domain_*` query
/// (`eager` = 0, the default, which holds memory only for the domains
/// queried). Any other value: `PSM_INVALID_ARGUMENT`, and the options are
/// unchanged.
///
/// # Safety
/// `options` must be a live handle not used by another thread during the call.
#[no_mangle]
pub unsafe extern "C" fn psm_options_set_domain_meshes_eager(
    options: *mut psm_options,
    eager: i32,
) -> psm_status {
    ffi_boundary!("psm_options_set_domain_meshes_eager", [options], {
        if eager != 0 && eager != 1 {
            return Err(Failure::new(
                psm_status::PSM_INVALID_ARGUMENT,
                format!("option domain_meshes_eager = {eager} is invalid: must be 0 or 1"),
            ));
        }
        // SAFETY: checked non-NULL; the caller guarantees a live handle used
        // by no other thread.
        unsafe { (*options).domain_meshes_eager = eager == 1 };
        Ok(())
    })
}

/// Writes 1 to `*out_eager` when `psm_generate` builds every domain's own
/// mesh at once, 0 when each is built on its first query (the default).
///
/// # Safety
/// `options` must be a live handle; `out_eager` must point to one `int32_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_options_get_domain_meshes_eager(
    options: *const psm_options,
    out_eager: *mut i32,
) -> psm_status {
    ffi_boundary!(
        "psm_options_get_domain_meshes_eager",
        [options, out_eager],
        {
            // SAFETY: both checked non-NULL; the caller guarantees the rest.
            unsafe { *out_eager = i32::from((*options).domain_meshes_eager) };
            Ok(())
        }
    )
}

/// Writes the number of domains of the geometry (those added with
/// `psm_geometry_add_domain` or read from a file) to `*out_count`.
///
/// # Safety
/// `geometry` must be a live handle; `out_count` must point to one `size_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_geometry_domain_count(
    geometry: *const psm_geometry,
    out_count: *mut usize,
) -> psm_status {
    ffi_boundary!("psm_geometry_domain_count", [geometry, out_count], {
        // SAFETY: both checked non-NULL; the caller guarantees a live handle
        // and writable storage.
        unsafe { *out_count = (*geometry).inner.domains.len() };
        Ok(())
    })
}

/// Copies the geometry's domain ids, in the order the domains were added
/// (the file's order for a geometry read from JSON), into `out_ids`, which
/// holds `capacity` `int32_t` (>= `psm_geometry_domain_count`, else
/// `PSM_BUFFER_TOO_SMALL` and nothing is written). These are the ids
/// `psm_options_set_domains` takes: MPI ranks can share them out without
/// meshing first. The caller owns `out_ids`.
///
/// # Safety
/// `geometry` must be a live handle; `out_ids` must point to `capacity` `int32_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_geometry_domain_ids(
    geometry: *const psm_geometry,
    out_ids: *mut i32,
    capacity: usize,
) -> psm_status {
    ffi_boundary!("psm_geometry_domain_ids", [geometry, out_ids], {
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        let domains = unsafe { &(*geometry).inner.domains };
        // SAFETY: checked non-NULL; the caller guarantees `capacity` elements.
        unsafe {
            copy_out(
                "geometry domain ids",
                domains.len(),
                domains.iter().map(|d| d.id),
                out_ids,
                capacity,
            )
        }
    })
}
