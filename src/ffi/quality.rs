//! Mesh quality over the C ABI: the summary of `psmesh::quality` for the
//! whole mesh or one domain, and the per-triangle measures.
//!
//! Every value is exactly (bitwise) the one `crate::quality` computes; this
//! module only converts counts to `int64_t` and copies.

use super::boundary::{ffi_boundary, psm_status, Failure};
use super::mesh::{copy_out, psm_mesh};
use crate::mesh::Mesh;
use crate::quality::{element_qualities, quality_summary, ElementQuality, QualitySummary};

/// Bins of `psm_quality_summary::min_angle_histogram`: 5 degrees each over
/// the smallest angle's range [0, 60] degrees (60 itself goes into the last).
pub const PSM_QUALITY_HISTOGRAM_BINS: usize = 12;

const _: () = assert!(PSM_QUALITY_HISTOGRAM_BINS == crate::quality::HISTOGRAM_BINS);
const _: () = assert!(std::mem::size_of::<psm_quality_summary>() == 304);

/// The quality summary of a mesh or of one domain, filled by
/// `psm_mesh_quality_summary`. Plain data the caller owns (C struct, Fortran
/// `bind(C)` derived type `psm_quality_summary_t`): no pointers, counts not
/// negative, angles in degrees, lengths relative to the wanted spacing s
/// (l/s); 304 bytes, no hidden padding.
#[repr(C)]
#[allow(non_camel_case_types)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct psm_quality_summary {
    /// The domain summarised, or 0 for the whole mesh.
    pub domain: i32,
    /// Always 0; keeps the fields below 8-byte aligned without hidden padding.
    pub reserved: i32,
    /// Number of triangles.
    pub triangles: i64,
    /// Number of unique edges (an edge shared by two triangles counts once).
    pub edges: i64,
    /// Triangles with zero area (or broken node indices / non-finite coordinates).
    pub degenerate_triangles: i64,
    /// Triangles whose corners run clockwise (negative area).
    pub inverted_triangles: i64,
    /// Edges without a usable length or spacing; each makes `tau` 0.
    pub degenerate_edges: i64,
    /// Triangles with a smallest angle below 30 degrees.
    pub triangles_below_30_deg: i64,
    /// Triangles touching a sharp corner: a boundary node where the triangles
    /// of one domain meet at a total angle below 60 degrees.
    pub triangles_at_sharp_corners: i64,
    /// Triangles below 30 degrees that touch no sharp corner.
    pub triangles_below_30_deg_away_from_sharp_corners: i64,
    /// Smallest interior angle over the triangles, degrees.
    pub min_angle_deg: f64,
    /// Largest interior angle over the triangles, degrees.
    pub max_angle_deg: f64,
    /// Mean over the triangles of each one's smallest angle, degrees.
    pub mean_min_angle_deg: f64,
    /// Smallest normalised radius ratio 2 r_in / R_circ (1: equilateral).
    pub min_radius_ratio: f64,
    /// Mean normalised radius ratio.
    pub mean_radius_ratio: f64,
    /// Spacing efficiency tau = exp(mean over unique edges of ln(min(l/s, s/l))),
    /// s the mean spacing of the edge's end nodes; 1: every edge exactly s long.
    pub tau: f64,
    /// Smallest l/s over the edges (0 without edges).
    pub min_length_ratio: f64,
    /// Largest l/s over the edges (0 without edges).
    pub max_length_ratio: f64,
    /// Share (0 to 1) of the edges with l/s in [0.7, 1.4].
    pub edges_within_band: f64,
    /// Smallest angle over the triangles touching no sharp corner, degrees.
    pub min_angle_away_from_sharp_corners_deg: f64,
    /// Total (absolute) area of the triangles, in the unit of x and y squared.
    pub total_area: f64,
    /// Percentiles 1, 5 and 50 of the triangles' smallest angles, degrees
    /// (nearest rank).
    pub min_angle_percentiles_deg: [f64; 3],
    /// Percentiles 1, 5 and 50 of the radius ratios.
    pub radius_ratio_percentiles: [f64; 3],
    /// Triangles per 5-degree bin of smallest angle: bin k holds [5k, 5k + 5)
    /// degrees, 60 in the last bin, degenerate triangles in bin 0. Sums to
    /// `triangles`.
    pub min_angle_histogram: [i64; PSM_QUALITY_HISTOGRAM_BINS],
}

fn count(value: usize) -> i64 {
    i64::try_from(value).unwrap_or(i64::MAX)
}

impl From<&QualitySummary> for psm_quality_summary {
    fn from(s: &QualitySummary) -> Self {
        let m = &s.mesh;
        psm_quality_summary {
            domain: s.domain,
            reserved: 0,
            triangles: count(m.triangles),
            edges: count(m.edges),
            degenerate_triangles: count(m.degenerate_triangles),
            inverted_triangles: count(m.inverted_triangles),
            degenerate_edges: count(m.degenerate_edges),
            triangles_below_30_deg: count(s.triangles_below_bar),
            triangles_at_sharp_corners: count(s.triangles_at_sharp_corners),
            triangles_below_30_deg_away_from_sharp_corners: count(
                s.triangles_below_bar_away_from_sharp_corners,
            ),
            min_angle_deg: m.min_angle_deg,
            max_angle_deg: m.max_angle_deg,
            mean_min_angle_deg: m.mean_min_angle_deg,
            min_radius_ratio: m.min_radius_ratio,
            mean_radius_ratio: m.mean_radius_ratio,
            tau: m.spacing_efficiency,
            min_length_ratio: m.min_length_ratio,
            max_length_ratio: m.max_length_ratio,
            edges_within_band: s.edges_within_band,
            min_angle_away_from_sharp_corners_deg: s.min_angle_away_from_sharp_corners_deg,
            total_area: m.total_area,
            min_angle_percentiles_deg: s.min_angle_percentiles_deg,
            radius_ratio_percentiles: s.radius_ratio_percentiles,
            min_angle_histogram: s.min_angle_histogram.map(count),
        }
    }
}

/// Writes the quality summary of domain `domain` of `mesh` (0: the whole
/// mesh) to `*out_summary`, a struct the caller owns. A domain id (other than
/// 0) with no triangles in the mesh gives `PSM_INVALID_INDEX`, with
/// `psm_last_error_message` naming it and the mesh's domains; nothing is
/// written then. Takes time linear in the size of the mesh (plus a sort).
///
/// # Safety
/// `mesh` must be a live handle; `out_summary` must point to one
/// `psm_quality_summary`.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_quality_summary(
    mesh: *const psm_mesh,
    domain: i32,
    out_summary: *mut psm_quality_summary,
) -> psm_status {
    ffi_boundary!("psm_mesh_quality_summary", [mesh, out_summary], {
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        let mesh = unsafe { &(*mesh).inner };
        if domain != 0 && !mesh.triangle_domain.contains(&domain) {
            let mut ids = mesh.triangle_domain.clone();
            ids.sort_unstable();
            ids.dedup();
            let ids: Vec<String> = ids.iter().map(i32::to_string).collect();
            return Err(Failure::new(
                psm_status::PSM_INVALID_INDEX,
                format!(
                    "domain {domain} has no triangles in this mesh (its domains: {}; 0 is the whole mesh)",
                    ids.join(", ")
                ),
            ));
        }
        let summary = psm_quality_summary::from(&quality_summary(mesh, domain));
        // SAFETY: checked non-NULL; the caller guarantees writable storage.
        unsafe { *out_summary = summary };
        Ok(())
    })
}

/// Copies one measure of every triangle, in triangle order, into `out`.
///
/// # Safety
/// `mesh` and `out` must be non-NULL; `mesh` a live handle, `out` pointing to
/// `capacity` doubles.
unsafe fn per_triangle(
    what: &str,
    mesh: *const psm_mesh,
    out: *mut f64,
    capacity: usize,
    measure: fn(&ElementQuality) -> f64,
) -> Result<(), Failure> {
    // SAFETY: non-NULL (checked by the boundary); the caller guarantees a live handle.
    let mesh: &Mesh = unsafe { &(*mesh).inner };
    let needed = mesh.triangles.len();
    let elements = if capacity < needed {
        Vec::new() // copy_out fails on the capacity before reading any value
    } else {
        element_qualities(mesh)
    };
    // SAFETY: non-NULL; the caller guarantees `capacity` elements.
    unsafe { copy_out(what, needed, elements.iter().map(measure), out, capacity) }
}

/// Copies the smallest interior angle of each triangle, degrees (0 for a
/// degenerate triangle), into `out_values`, which holds `capacity` doubles
/// (>= triangle count, else `PSM_BUFFER_TOO_SMALL` and nothing is written).
/// The caller owns the array.
///
/// # Safety
/// `mesh` must be a live handle; `out_values` must point to `capacity` doubles.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_triangle_min_angles(
    mesh: *const psm_mesh,
    out_values: *mut f64,
    capacity: usize,
) -> psm_status {
    ffi_boundary!("psm_mesh_triangle_min_angles", [mesh, out_values], {
        // SAFETY: both checked non-NULL; the caller guarantees the rest.
        unsafe {
            per_triangle("triangle min angles", mesh, out_values, capacity, |e| {
                e.min_angle_deg
            })
        }
    })
}

/// Copies the largest interior angle of each triangle, degrees (180 for a
/// degenerate triangle), into `out_values`, which holds `capacity` doubles
/// (>= triangle count, else `PSM_BUFFER_TOO_SMALL` and nothing is written).
/// The caller owns the array.
///
/// # Safety
/// `mesh` must be a live handle; `out_values` must point to `capacity` doubles.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_triangle_max_angles(
    mesh: *const psm_mesh,
    out_values: *mut f64,
    capacity: usize,
) -> psm_status {
    ffi_boundary!("psm_mesh_triangle_max_angles", [mesh, out_values], {
        // SAFETY: both checked non-NULL; the caller guarantees the rest.
        unsafe {
            per_triangle("triangle max angles", mesh, out_values, capacity, |e| {
                e.max_angle_deg
            })
        }
    })
}

/// Copies the normalised radius ratio 2 r_in / R_circ of each triangle (1
/// for an equilateral triangle, 0 for a degenerate one) into `out_values`,
/// which holds `capacity` doubles (>= triangle count, else
/// `PSM_BUFFER_TOO_SMALL` and nothing is written). The caller owns the array.
///
/// # Safety
/// `mesh` must be a live handle; `out_values` must point to `capacity` doubles.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_triangle_radius_ratios(
    mesh: *const psm_mesh,
    out_values: *mut f64,
    capacity: usize,
) -> psm_status {
    ffi_boundary!("psm_mesh_triangle_radius_ratios", [mesh, out_values], {
        // SAFETY: both checked non-NULL; the caller guarantees the rest.
        unsafe {
            per_triangle("triangle radius ratios", mesh, out_values, capacity, |e| {
                e.radius_ratio
            })
        }
    })
}

/// Copies the Jacobian of eq. (7) and eq. (8) of each triangle,
/// det [[xi - xk, yi - yk], [xj - xi, yj - yi]]: for a linear triangle the
/// same at its three corners, twice its signed area (unit of x and y
/// squared), > 0 for a counter-clockwise triangle. `out_values` holds
/// `capacity` doubles (>= triangle count, else `PSM_BUFFER_TOO_SMALL` and
/// nothing is written). The caller owns the array.
///
/// # Safety
/// `mesh` must be a live handle; `out_values` must point to `capacity` doubles.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_triangle_jacobians(
    mesh: *const psm_mesh,
    out_values: *mut f64,
    capacity: usize,
) -> psm_status {
    ffi_boundary!("psm_mesh_triangle_jacobians", [mesh, out_values], {
        // SAFETY: both checked non-NULL; the caller guarantees the rest.
        unsafe {
            per_triangle("triangle jacobians", mesh, out_values, capacity, |e| {
                e.jacobian
            })
        }
    })
}
