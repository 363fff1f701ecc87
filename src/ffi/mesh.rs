//! Meshing and the mesh handle: counts, copies into caller arrays, the report.

use super::boundary::{ffi_boundary, psm_status, Failure};
use super::domains::DomainCache;
use super::geometry::psm_geometry;
use super::options::psm_options;
use crate::mesh::Mesh;
use crate::mesher::generate;
use crate::report::Report;
use crate::NO_NEIGHBOR;

/// Opaque handle to a generated mesh. Made by `psm_generate`, read with the
/// `psm_mesh_*` functions, freed with `psm_mesh_free`. It owns all its data
/// and does not depend on the geometry or options it was made from.
#[allow(non_camel_case_types)]
pub struct psm_mesh {
    pub(crate) inner: Mesh,
    /// Index base (0 or 1) taken from the options at `psm_generate`.
    pub(crate) index_base: u32,
    /// Each domain's own mesh, built on its first query (ffi/domains.rs).
    pub(crate) domains: DomainCache,
}

/// What `psm_mesh_neighbors` writes across a mesh-boundary edge, whatever the
/// index base (0 or 1): -1 is never a valid triangle index in either.
pub const PSM_NO_NEIGHBOR: i32 = -1;

/// Values per boundary edge written by `psm_mesh_boundary_edges`:
/// node a, node b, domain id, ring position, edge position.
pub const PSM_BOUNDARY_EDGE_VALUES: usize = 5;

/// The figures of one meshing run: counts per stage and stage times.
/// Plain data (C struct, Fortran `bind(C)` derived type), filled by
/// `psm_mesh_report`; counts are >= 0, times in seconds of wall-clock time.
#[repr(C)]
#[allow(non_camel_case_types)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct psm_report {
    /// Data points referenced by rings or embedded features.
    pub input_points: i64,
    /// Points added on boundary edges by recursive midpoint insertion (eq. (5) and eq. (6)).
    pub boundary_points: i64,
    /// Boundary segments found missing after boundary-point insertion.
    pub lost_edges: i64,
    /// Pseudo-points inserted to recover lost edges.
    pub pseudo_points_added: i64,
    /// Pseudo-points removed again by a removal mode.
    pub pseudo_points_removed: i64,
    /// Pseudo-points kept because no removal mode was valid.
    pub pseudo_points_left: i64,
    /// Interior points inserted.
    pub interior_points: i64,
    /// Interior candidates rejected by the termination rule near the boundary.
    pub interior_rejected_near_boundary: i64,
    /// Interior candidates rejected because an existing node was too close.
    pub interior_rejected_too_close: i64,
    /// Node moves made by smoothing (summed over sweeps).
    pub smoothing_moves: i64,
    /// Node moves refused because they would invert or flatten a triangle.
    pub smoothing_refused: i64,
    /// Edge flips made to restore the Delaunay property.
    pub flips: i64,
    /// Curved segments of the boundary, each meshed on its interpolating B-spline.
    pub curved_segments: i64,
    /// Embedded lines split at a point lying on them (a well on a river).
    pub line_splits: i64,
    /// Ring edges split at a point lying on them (a T-junction, a well on a
    /// boundary, a line ending on one).
    pub ring_splits: i64,
    /// Nodes where an embedded line crosses another line or a ring edge (new,
    /// or a point within 2^-40 of the model's size the crossing snapped to).
    pub crossing_nodes: i64,
    /// Pieces of embedded lines outside every domain, dropped.
    pub clipped_pieces: i64,
    /// Nodes in the mesh.
    pub nodes: i64,
    /// Triangles in the mesh.
    pub triangles: i64,
    /// Bandwidth of the matrix pattern (max |i - j| over adjacent nodes)
    /// before the renumbering of `psm_options_set_renumber`.
    pub bandwidth_before: i64,
    /// Profile of the pattern (sum over rows i of i - smallest adjacent j)
    /// before the renumbering.
    pub profile_before: i64,
    /// Bandwidth in the mesh's final numbering.
    pub bandwidth: i64,
    /// Profile in the mesh's final numbering.
    pub profile: i64,
    /// Mid-edge nodes of an order-2 mesh (0 at order 1).
    pub mid_edge_nodes: i64,
    /// Curved mid-edge nodes pulled towards their chord so that no
    /// triangle's scaled Jacobian falls below 0.2.
    pub mid_edge_nodes_pulled: i64,
    /// Triangles the quality guarantee left below the angle bar away from
    /// sharp corners (a feature below 1/1024 of the spacing, an interface
    /// segment the interface passes could not split on both sides, a tie the
    /// user frame's rounding tipped); 0 almost always.
    pub guarantee_left: i64,
    /// 1 when the node budget (max nodes) stopped interior-point insertion,
    /// else 0 (a budget too small for the boundary fails `psm_generate` instead).
    pub budget_exhausted: i32,
    /// Always 0; keeps the doubles below 8-byte aligned without hidden padding.
    pub reserved: i32,
    /// Seconds spent validating the geometry.
    pub time_validation: f64,
    /// Seconds spent placing and inserting boundary points.
    pub time_boundary: f64,
    /// Seconds spent recovering lost edges and removing exterior triangles.
    pub time_recovery: f64,
    /// Seconds spent building the spacing field.
    pub time_field: f64,
    /// Seconds spent inserting interior points.
    pub time_interior: f64,
    /// Seconds spent smoothing and flipping.
    pub time_smoothing: f64,
    /// Seconds spent building the output arrays.
    pub time_output: f64,
    /// Sum of all stages, in seconds.
    pub time_total: f64,
}

impl From<&Report> for psm_report {
    fn from(report: &Report) -> Self {
        let count = |value: usize| i64::try_from(value).unwrap_or(i64::MAX);
        psm_report {
            input_points: count(report.input_points),
            boundary_points: count(report.boundary_points),
            lost_edges: count(report.lost_edges),
            pseudo_points_added: count(report.pseudo_points_added),
            pseudo_points_removed: count(report.pseudo_points_removed),
            pseudo_points_left: count(report.pseudo_points_left),
            interior_points: count(report.interior_points),
            interior_rejected_near_boundary: count(report.interior_rejected_near_boundary),
            interior_rejected_too_close: count(report.interior_rejected_too_close),
            smoothing_moves: count(report.smoothing_moves),
            smoothing_refused: count(report.smoothing_refused),
            flips: count(report.flips),
            curved_segments: count(report.curved_segments),
            line_splits: count(report.line_splits),
            ring_splits: count(report.ring_splits),
            crossing_nodes: count(report.crossing_nodes),
            clipped_pieces: count(report.clipped_pieces),
            nodes: count(report.nodes),
            triangles: count(report.triangles),
            bandwidth_before: count(report.bandwidth_before),
            profile_before: count(report.profile_before),
            bandwidth: count(report.bandwidth),
            profile: count(report.profile),
            mid_edge_nodes: count(report.mid_edge_nodes),
            mid_edge_nodes_pulled: count(report.mid_edge_nodes_pulled),
            guarantee_left: count(report.guarantee_left),
            budget_exhausted: i32::from(report.budget_exhausted),
            reserved: 0,
            time_validation: report.times.validation,
            time_boundary: report.times.boundary,
            time_recovery: report.times.recovery,
            time_field: report.times.field,
            time_interior: report.times.interior,
            time_smoothing: report.times.smoothing,
            time_output: report.times.output,
            time_total: report.times.total,
        }
    }
}

/// Meshes `geometry` with `options` and writes a new mesh handle to
/// `*out_mesh`; the caller frees it with `psm_mesh_free`. The geometry and
/// options are only read (they may be freed or reused afterwards).
///
/// A broken geometry rule gives `PSM_INVALID_GEOMETRY` (or
/// `PSM_INVALID_INDEX`), with `psm_last_error_message` naming the rule and
/// its place; a work budget that runs out gives `PSM_LIMIT_REACHED`, a bug
/// in psmesh `PSM_INTERNAL`. `*out_mesh` is untouched on any failure.
///
/// The node budget (`psm_options_set_max_nodes`) can fail the call: when the
/// expected node count (predicted from the spacing before any large
/// allocation) or the boundary alone needs more nodes than the budget, the
/// result is `PSM_LIMIT_REACHED` and no mesh. When it runs out during interior-point
/// insertion, that stage stops, the (valid, coarser) mesh is made and its
/// report has `budget_exhausted` = 1. The mesh's queries use the index base
/// of `options` (`psm_mesh_index_base` reads it back).
///
/// # Safety
/// `geometry` and `options` must be live handles not changed by another
/// thread during the call; `out_mesh` must point to storage for one pointer.
#[no_mangle]
pub unsafe extern "C" fn psm_generate(
    geometry: *const psm_geometry,
    options: *const psm_options,
    out_mesh: *mut *mut psm_mesh,
) -> psm_status {
    ffi_boundary!("psm_generate", [geometry, options, out_mesh], {
        // SAFETY: checked non-NULL; the caller guarantees live handles.
        let (geometry, options) = unsafe { (&(*geometry).inner, &*options) };
        let mesh = generate(geometry, &options.inner)?;
        if mesh.nodes.len() > i32::MAX as usize || mesh.triangles.len() > i32::MAX as usize {
            return Err(Failure::new(
                psm_status::PSM_LIMIT_REACHED,
                format!(
                    "{} nodes and {} triangles do not fit int32_t indices",
                    mesh.nodes.len(),
                    mesh.triangles.len()
                ),
            ));
        }
        let domains = if options.domain_meshes_eager {
            DomainCache::built(&mesh)
        } else {
            DomainCache::new(&mesh)
        };
        let handle = Box::new(psm_mesh {
            inner: mesh,
            index_base: options.index_base,
            domains,
        });
        // SAFETY: checked non-NULL; the caller guarantees it is writable.
        unsafe { *out_mesh = Box::into_raw(handle) };
        Ok(())
    })
}

/// Frees a mesh made by `psm_generate`. `psm_mesh_free(NULL)` does nothing.
///
/// # Safety
/// `mesh` must be NULL or a handle from psmesh not freed before.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_free(mesh: *mut psm_mesh) {
    ffi_boundary!("psm_mesh_free", value = (), {
        if !mesh.is_null() {
            // SAFETY: a handle made by Box::into_raw in this module, freed once.
            drop(unsafe { Box::from_raw(mesh) });
        }
    })
}

/// Writes the number of mesh nodes to `*out_count`.
///
/// # Safety
/// `mesh` must be a live handle; `out_count` must point to one `size_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_node_count(
    mesh: *const psm_mesh,
    out_count: *mut usize,
) -> psm_status {
    ffi_boundary!("psm_mesh_node_count", [mesh, out_count], {
        // SAFETY: checked non-NULL; the caller guarantees live, writable storage.
        unsafe { *out_count = (*mesh).inner.nodes.len() };
        Ok(())
    })
}

/// Writes the number of triangles to `*out_count`.
///
/// # Safety
/// `mesh` must be a live handle; `out_count` must point to one `size_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_triangle_count(
    mesh: *const psm_mesh,
    out_count: *mut usize,
) -> psm_status {
    ffi_boundary!("psm_mesh_triangle_count", [mesh, out_count], {
        // SAFETY: checked non-NULL; the caller guarantees live, writable storage.
        unsafe { *out_count = (*mesh).inner.triangles.len() };
        Ok(())
    })
}

/// Writes the number of boundary edges to `*out_count`: one per ring use (an
/// edge shared by two domains counts once for each), then embedded line segments.
///
/// # Safety
/// `mesh` must be a live handle; `out_count` must point to one `size_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_boundary_edge_count(
    mesh: *const psm_mesh,
    out_count: *mut usize,
) -> psm_status {
    ffi_boundary!("psm_mesh_boundary_edge_count", [mesh, out_count], {
        // SAFETY: checked non-NULL; the caller guarantees live, writable storage.
        unsafe { *out_count = (*mesh).inner.boundary_edges.len() };
        Ok(())
    })
}

/// Writes the index base (0 or 1) of the mesh's index outputs to
/// `*out_index_base`: the options' base at `psm_generate`, added to every
/// node, triangle, ring and edge index the `psm_mesh_*` copies write.
///
/// # Safety
/// `mesh` must be a live handle; `out_index_base` must point to one `int32_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_index_base(
    mesh: *const psm_mesh,
    out_index_base: *mut i32,
) -> psm_status {
    ffi_boundary!("psm_mesh_index_base", [mesh, out_index_base], {
        // SAFETY: checked non-NULL; the caller guarantees live, writable storage.
        unsafe { *out_index_base = (*mesh).index_base as i32 };
        Ok(())
    })
}

/// Copies the `needed` items of `values` into the caller's array of
/// `capacity` elements, or fails with `PSM_BUFFER_TOO_SMALL` leaving it
/// untouched. Streams straight into the array: no temporary copy of a large mesh.
///
/// # Safety
/// `out` must be non-NULL and point to `capacity` writable elements.
pub(super) unsafe fn copy_out<T: Copy>(
    what: &str,
    needed: usize,
    values: impl Iterator<Item = T>,
    out: *mut T,
    capacity: usize,
) -> Result<(), Failure> {
    if capacity < needed {
        return Err(Failure::new(
            psm_status::PSM_BUFFER_TOO_SMALL,
            format!("{what} needs {needed} values, the array holds {capacity}"),
        ));
    }
    // SAFETY: the caller guarantees `capacity >= needed` writable elements.
    let target = unsafe { std::slice::from_raw_parts_mut(out, needed) };
    let mut written = 0;
    for (slot, value) in target.iter_mut().zip(values) {
        *slot = value;
        written += 1;
    }
    debug_assert_eq!(written, needed, "{what}: iterator length");
    Ok(())
}

/// Copies the node coordinates, interleaved (x0, y0, x1, y1, ...), in the
/// unit and frame of the input, into `out_xy`, which holds `capacity`
/// doubles (>= 2 * node count, else `PSM_BUFFER_TOO_SMALL` and nothing is
/// written). Node i (0-based position in this array) is index i + base in
/// the connectivity queries. The caller owns `out_xy`.
///
/// # Safety
/// `mesh` must be a live handle; `out_xy` must point to `capacity` doubles.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_node_xy(
    mesh: *const psm_mesh,
    out_xy: *mut f64,
    capacity: usize,
) -> psm_status {
    ffi_boundary!("psm_mesh_node_xy", [mesh, out_xy], {
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        let mesh = unsafe { &(*mesh).inner };
        let values = mesh.nodes.iter().flat_map(|node| *node);
        // SAFETY: checked non-NULL; the caller guarantees `capacity` elements.
        unsafe { copy_out("node xy", 2 * mesh.nodes.len(), values, out_xy, capacity) }
    })
}

/// Copies the point spacing of each node (> 0, unit of x and y) into
/// `out_spacing`, which holds `capacity` doubles (>= node count, else
/// `PSM_BUFFER_TOO_SMALL` and nothing is written). The caller owns the array.
///
/// # Safety
/// `mesh` must be a live handle; `out_spacing` must point to `capacity` doubles.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_node_spacing(
    mesh: *const psm_mesh,
    out_spacing: *mut f64,
    capacity: usize,
) -> psm_status {
    ffi_boundary!("psm_mesh_node_spacing", [mesh, out_spacing], {
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        let mesh = unsafe { &(*mesh).inner };
        // SAFETY: checked non-NULL; the caller guarantees `capacity` elements.
        unsafe {
            copy_out(
                "node spacing",
                mesh.node_spacing.len(),
                mesh.node_spacing.iter().copied(),
                out_spacing,
                capacity,
            )
        }
    })
}

/// Writes the spacing field the mesh was made for at `(x, y)` (the user's
/// coordinates) to `*out_spacing`, in the user's units: the value a node
/// there gets (`psm_mesh_node_spacing` is the field at the nodes). The
/// field covers the domains; a point outside them gets the value at the
/// nearest point of the field's triangles.
///
/// # Safety
/// `mesh` must be a live handle; `out_spacing` must point to one `double`.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_spacing_at(
    mesh: *const psm_mesh,
    x: f64,
    y: f64,
    out_spacing: *mut f64,
) -> psm_status {
    ffi_boundary!("psm_mesh_spacing_at", [mesh, out_spacing], {
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        let mesh = unsafe { &(*mesh).inner };
        if !(x.is_finite() && y.is_finite()) {
            return Err(Failure::new(
                psm_status::PSM_INVALID_ARGUMENT,
                format!("the point ({x}, {y}) is not finite"),
            ));
        }
        let Some(field) = mesh.spacing_field.as_ref() else {
            return Err(Failure::new(
                psm_status::PSM_INVALID_ARGUMENT,
                "the mesh has no spacing field".to_string(),
            ));
        };
        // SAFETY: checked non-NULL; the caller guarantees writable storage.
        unsafe { *out_spacing = field.at_user(x, y) };
        Ok(())
    })
}

/// Copies the triangles, 3 node indices per triangle, counter-clockwise
/// (positive area), with the options' index base added, into `out_triangles`,
/// which holds `capacity` `int32_t` (>= 3 * triangle count, else
/// `PSM_BUFFER_TOO_SMALL` and nothing is written). The caller owns the array.
///
/// # Safety
/// `mesh` must be a live handle; `out_triangles` must point to `capacity` `int32_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_triangles(
    mesh: *const psm_mesh,
    out_triangles: *mut i32,
    capacity: usize,
) -> psm_status {
    ffi_boundary!("psm_mesh_triangles", [mesh, out_triangles], {
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        let handle = unsafe { &*mesh };
        let base = handle.index_base as i32;
        let values = handle
            .inner
            .triangles
            .iter()
            .flat_map(|corners| corners.map(|node| node as i32 + base));
        // SAFETY: checked non-NULL; the caller guarantees `capacity` elements.
        unsafe {
            copy_out(
                "triangles",
                3 * handle.inner.triangles.len(),
                values,
                out_triangles,
                capacity,
            )
        }
    })
}

/// Copies the domain id of each triangle (the id given to
/// `psm_geometry_add_domain`, never shifted by the index base) into
/// `out_domains`, which holds `capacity` `int32_t` (>= triangle count, else
/// `PSM_BUFFER_TOO_SMALL` and nothing is written). The caller owns the array.
///
/// # Safety
/// `mesh` must be a live handle; `out_domains` must point to `capacity` `int32_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_triangle_domains(
    mesh: *const psm_mesh,
    out_domains: *mut i32,
    capacity: usize,
) -> psm_status {
    ffi_boundary!("psm_mesh_triangle_domains", [mesh, out_domains], {
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        let mesh = unsafe { &(*mesh).inner };
        // SAFETY: checked non-NULL; the caller guarantees `capacity` elements.
        unsafe {
            copy_out(
                "triangle domains",
                mesh.triangle_domain.len(),
                mesh.triangle_domain.iter().copied(),
                out_domains,
                capacity,
            )
        }
    })
}

/// Copies the neighbours, 3 triangle indices per triangle, with the options'
/// index base added: entry 3t+i is the triangle across the edge opposite
/// corner i of triangle t, or `PSM_NO_NEIGHBOR` (-1, for either base) on the
/// mesh boundary. `out_neighbors` holds `capacity` `int32_t` (>= 3 *
/// triangle count, else `PSM_BUFFER_TOO_SMALL` and nothing is written). The
/// caller owns the array.
///
/// # Safety
/// `mesh` must be a live handle; `out_neighbors` must point to `capacity` `int32_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_neighbors(
    mesh: *const psm_mesh,
    out_neighbors: *mut i32,
    capacity: usize,
) -> psm_status {
    ffi_boundary!("psm_mesh_neighbors", [mesh, out_neighbors], {
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        let handle = unsafe { &*mesh };
        let base = handle.index_base as i32;
        let values = handle.inner.neighbors.iter().flat_map(|across| {
            across.map(|t| {
                if t == NO_NEIGHBOR {
                    PSM_NO_NEIGHBOR
                } else {
                    t as i32 + base
                }
            })
        });
        // SAFETY: checked non-NULL; the caller guarantees `capacity` elements.
        unsafe {
            copy_out(
                "neighbors",
                3 * handle.inner.neighbors.len(),
                values,
                out_neighbors,
                capacity,
            )
        }
    })
}

/// Copies the boundary edges, `PSM_BOUNDARY_EDGE_VALUES` (5) `int32_t` per
/// edge: node a, node b (index base added; the domain lies on the left of
/// a->b), domain id (not shifted; 0 for a segment of an embedded line), ring
/// position in that domain as the rings were added (0 = outer, index base
/// added; the embedded line's position for domain 0), edge position k in that
/// ring (edge k runs from ring point k to k+1; index base added; segment
/// position for an embedded line). An edge of the input is split into
/// several mesh edges with the same ring and edge.
///
/// `out_edges` holds `capacity` `int32_t` (>= 5 * boundary edge count, else
/// `PSM_BUFFER_TOO_SMALL` and nothing is written). The caller owns it.
///
/// # Safety
/// `mesh` must be a live handle; `out_edges` must point to `capacity` `int32_t`.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_boundary_edges(
    mesh: *const psm_mesh,
    out_edges: *mut i32,
    capacity: usize,
) -> psm_status {
    ffi_boundary!("psm_mesh_boundary_edges", [mesh, out_edges], {
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        let handle = unsafe { &*mesh };
        let base = handle.index_base as i32;
        let values = handle.inner.boundary_edges.iter().flat_map(|edge| {
            [
                edge.nodes[0] as i32 + base,
                edge.nodes[1] as i32 + base,
                edge.domain,
                edge.ring as i32 + base,
                edge.edge as i32 + base,
            ]
        });
        // SAFETY: checked non-NULL; the caller guarantees `capacity` elements.
        unsafe {
            copy_out(
                "boundary edges",
                5 * handle.inner.boundary_edges.len(),
                values,
                out_edges,
                capacity,
            )
        }
    })
}

/// Writes the meshing report (counts per stage, stage times in seconds) to
/// `*out_report`, a struct the caller owns.
///
/// # Safety
/// `mesh` must be a live handle; `out_report` must point to one `psm_report`.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_report(
    mesh: *const psm_mesh,
    out_report: *mut psm_report,
) -> psm_status {
    ffi_boundary!("psm_mesh_report", [mesh, out_report], {
        // SAFETY: checked non-NULL; the caller guarantees a live handle and storage.
        unsafe { *out_report = psm_report::from(&(*mesh).inner.report) };
        Ok(())
    })
}
