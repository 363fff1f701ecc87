//! Writing a mesh to a file: `psm_mesh_write` and the write-options handle.
//!
//! The format is an `int32_t` (`PSM_FORMAT_*`), not a C enum, so that any
//! number a caller passes is a defined value the function can refuse.

use std::ffi::{c_char, CStr};
use std::path::PathBuf;

use super::boundary::{ffi_boundary, psm_status, Failure};
use super::mesh::psm_mesh;
use crate::export::{
    write_file, DomainElevations, ExportError, Format, SvgColoring, VtuEncoding, WriteOptions,
};

/// `psm_mesh_write` format: from the file name's extension (`.vtu`, `.msh`
/// = MSH 4.1, `.node` = Triangle, `.disv` = one cell per triangle, `.svg`).
pub const PSM_FORMAT_BY_EXTENSION: i32 = 0;
/// VTK XML unstructured grid (`.vtu`).
pub const PSM_FORMAT_VTU: i32 = 1;
/// Gmsh MSH 4.1, ASCII.
pub const PSM_FORMAT_MSH41: i32 = 2;
/// Gmsh MSH 2.2, ASCII.
pub const PSM_FORMAT_MSH22: i32 = 3;
/// Triangle's `.node`, `.ele`, `.neigh` and `.poly` files, named after the path.
pub const PSM_FORMAT_TRIANGLE: i32 = 4;
/// MODFLOW 6 DISV, one cell per triangle.
pub const PSM_FORMAT_DISV: i32 = 5;
/// MODFLOW 6 DISV, one cell per node (the Voronoi dual of the mesh).
pub const PSM_FORMAT_DISV_VORONOI: i32 = 6;
/// SVG picture.
pub const PSM_FORMAT_SVG: i32 = 7;

/// `psm_write_options_set_vtu_encoding`: ASCII up to 100,000 triangles, raw
/// appended binary above (the default).
pub const PSM_VTU_AUTO: i32 = 0;
/// VTU data as ASCII text.
pub const PSM_VTU_ASCII: i32 = 1;
/// VTU data appended as base64 (the file stays well-formed XML).
pub const PSM_VTU_BASE64: i32 = 2;
/// VTU data appended as raw little-endian bytes.
pub const PSM_VTU_RAW: i32 = 3;

/// `psm_write_options_set_svg_coloring`: one colour per domain (the default).
pub const PSM_SVG_COLOR_DOMAIN: i32 = 0;
/// `psm_write_options_set_svg_coloring`: colour by radius-ratio class.
pub const PSM_SVG_COLOR_QUALITY: i32 = 1;

/// Opaque handle to the choices of the file writers. Created with every
/// default by `psm_write_options_new`, changed by the
/// `psm_write_options_set_*` functions, freed with `psm_write_options_free`.
/// `psm_mesh_write` also takes NULL for all defaults.
#[allow(non_camel_case_types)]
pub struct psm_write_options {
    pub(crate) inner: WriteOptions,
}

/// Creates write options with the defaults: VTU encoding `PSM_VTU_AUTO`, no
/// quality arrays, boundary lines in the VTU, Triangle index base 1, DISV
/// top 1.0 and bottom 0.0, SVG coloured by domain. On success writes a new
/// handle to `*out_options` (free it with `psm_write_options_free`).
///
/// # Safety
/// `out_options` must be NULL or point to writable storage for one pointer.
#[no_mangle]
pub unsafe extern "C" fn psm_write_options_new(
    out_options: *mut *mut psm_write_options,
) -> psm_status {
    ffi_boundary!("psm_write_options_new", [out_options], {
        let handle = Box::new(psm_write_options {
            inner: WriteOptions::default(),
        });
        // SAFETY: checked non-NULL; the caller guarantees it is writable.
        unsafe { *out_options = Box::into_raw(handle) };
        Ok(())
    })
}

/// Frees write options. `psm_write_options_free(NULL)` does nothing.
///
/// # Safety
/// `options` must be NULL or a handle from psmesh not freed before.
#[no_mangle]
pub unsafe extern "C" fn psm_write_options_free(options: *mut psm_write_options) {
    ffi_boundary!("psm_write_options_free", value = (), {
        if !options.is_null() {
            // SAFETY: a handle made by Box::into_raw in this module, freed once.
            drop(unsafe { Box::from_raw(options) });
        }
    })
}

/// Applies `change` to a copy of the options, validates the copy and keeps
/// it only then: a refused value leaves the options as they were.
///
/// # Safety
/// `options` must be non-NULL and a live handle.
unsafe fn update(
    options: *mut psm_write_options,
    change: impl FnOnce(&mut WriteOptions) -> Result<(), Failure>,
) -> Result<(), Failure> {
    // SAFETY: checked non-NULL by the caller's boundary; a live handle.
    let handle = unsafe { &mut *options };
    let mut copy = handle.inner.clone();
    change(&mut copy)?;
    copy.validate()
        .map_err(|e| Failure::new(psm_status::PSM_INVALID_ARGUMENT, e.to_string()))?;
    handle.inner = copy;
    Ok(())
}

fn invalid(message: String) -> Failure {
    Failure::new(psm_status::PSM_INVALID_ARGUMENT, message)
}

/// Sets the VTU encoding: `PSM_VTU_AUTO`, `PSM_VTU_ASCII`, `PSM_VTU_BASE64`
/// or `PSM_VTU_RAW`; another value gives `PSM_INVALID_ARGUMENT`.
///
/// # Safety
/// `options` must be a live handle.
#[no_mangle]
pub unsafe extern "C" fn psm_write_options_set_vtu_encoding(
    options: *mut psm_write_options,
    encoding: i32,
) -> psm_status {
    ffi_boundary!("psm_write_options_set_vtu_encoding", [options], {
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        unsafe {
            update(options, |o| {
                o.vtu_encoding = match encoding {
                    PSM_VTU_AUTO => VtuEncoding::Auto,
                    PSM_VTU_ASCII => VtuEncoding::Ascii,
                    PSM_VTU_BASE64 => VtuEncoding::Base64,
                    PSM_VTU_RAW => VtuEncoding::Raw,
                    other => return Err(invalid(format!("VTU encoding {other} is unknown (0-3)"))),
                };
                Ok(())
            })
        }
    })
}

/// Adds (`on` = 1) or leaves out (0, the default) the per-triangle quality
/// cell arrays of the VTU (`min_angle`, `max_angle`, `radius_ratio`, `area`).
///
/// # Safety
/// `options` must be a live handle.
#[no_mangle]
pub unsafe extern "C" fn psm_write_options_set_vtu_quality(
    options: *mut psm_write_options,
    on: i32,
) -> psm_status {
    ffi_boundary!("psm_write_options_set_vtu_quality", [options], {
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        unsafe {
            update(options, |o| {
                o.quality = flag(on, "quality")?;
                Ok(())
            })
        }
    })
}

/// Writes the boundary edges as line cells in the VTU (`on` = 1, the
/// default) or leaves them out (0: an OpenGeoSys bulk mesh).
///
/// # Safety
/// `options` must be a live handle.
#[no_mangle]
pub unsafe extern "C" fn psm_write_options_set_vtu_boundary_lines(
    options: *mut psm_write_options,
    on: i32,
) -> psm_status {
    ffi_boundary!("psm_write_options_set_vtu_boundary_lines", [options], {
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        unsafe {
            update(options, |o| {
                o.boundary_lines = flag(on, "boundary lines")?;
                Ok(())
            })
        }
    })
}

fn flag(value: i32, what: &str) -> Result<bool, Failure> {
    match value {
        0 => Ok(false),
        1 => Ok(true),
        other => Err(invalid(format!("{what} flag is {other}, must be 0 or 1"))),
    }
}

/// Sets the first index of the Triangle files, 0 or 1 (the default, as
/// Triangle itself writes); another value gives `PSM_INVALID_ARGUMENT`.
///
/// # Safety
/// `options` must be a live handle.
#[no_mangle]
pub unsafe extern "C" fn psm_write_options_set_index_base(
    options: *mut psm_write_options,
    base: i32,
) -> psm_status {
    ffi_boundary!("psm_write_options_set_index_base", [options], {
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        unsafe {
            update(options, |o| {
                o.index_base = u32::try_from(base)
                    .map_err(|_| invalid(format!("index base {base} must be 0 or 1")))?;
                Ok(())
            })
        }
    })
}

/// Sets the top and bottom elevation of the single DISV layer (finite,
/// `botm` < `top`; defaults 1.0 and 0.0), else `PSM_INVALID_ARGUMENT`.
///
/// # Safety
/// `options` must be a live handle.
#[no_mangle]
pub unsafe extern "C" fn psm_write_options_set_layer(
    options: *mut psm_write_options,
    top: f64,
    botm: f64,
) -> psm_status {
    ffi_boundary!("psm_write_options_set_layer", [options], {
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        unsafe {
            update(options, |o| {
                o.top = top;
                o.botm = botm;
                Ok(())
            })
        }
    })
}

/// Sets the DISV layers: the top elevation and the bottom of each of
/// `count` layers, top down (finite, each below the one above, the first
/// below `top`); NLAY is `count`. `count` 0 goes back to the single layer of
/// `psm_write_options_set_layer`. A broken rule gives `PSM_INVALID_ARGUMENT`
/// naming the layer; the options are then unchanged.
///
/// # Safety
/// `options` must be a live handle; `botm` must be NULL (with `count` 0) or
/// point to `count` doubles, read during the call only.
#[no_mangle]
pub unsafe extern "C" fn psm_write_options_set_layers(
    options: *mut psm_write_options,
    top: f64,
    botm: *const f64,
    count: usize,
) -> psm_status {
    ffi_boundary!("psm_write_options_set_layers", [options], {
        let bottoms = if count == 0 {
            Vec::new()
        } else if botm.is_null() {
            return Err(Failure::new(
                psm_status::PSM_NULL_ARGUMENT,
                format!("argument `botm` is NULL with count {count}"),
            ));
        } else {
            // SAFETY: non-NULL; the caller guarantees `count` readable elements.
            unsafe { std::slice::from_raw_parts(botm, count) }.to_vec()
        };
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        unsafe {
            update(options, |o| {
                o.top = top;
                o.layer_botm = bottoms;
                Ok(())
            })
        }
    })
}

/// Sets the domains whose DISV cells are active (IDOMAIN 1 in every layer;
/// the other cells get 0; a Voronoi cell is active when one of its node's
/// triangles is). `count` 0: no IDOMAIN, every cell active (the default).
/// An id that is no domain of the mesh makes `psm_mesh_write` fail with
/// `PSM_INVALID_ARGUMENT` naming it.
///
/// # Safety
/// `options` must be a live handle; `ids` must be NULL (with `count` 0) or
/// point to `count` `int32_t`, read during the call only.
#[no_mangle]
pub unsafe extern "C" fn psm_write_options_set_active_domains(
    options: *mut psm_write_options,
    ids: *const i32,
    count: usize,
) -> psm_status {
    ffi_boundary!("psm_write_options_set_active_domains", [options], {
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
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        unsafe {
            update(options, |o| {
                o.active_domains = list;
                Ok(())
            })
        }
    })
}

/// Sets the DISV elevations of one domain's cells: `top`, the top of
/// layer 1, and `botm`, the bottom of each of `count` layers, top down
/// (finite, each below the one above, the first below `top`; `count` must
/// be the grid's number of layers, so set the layers first with
/// `psm_write_options_set_layer` or `_set_layers`). These override the
/// options' constant elevations for the cells of domain `domain`; TOP and
/// BOTM are then written per cell. A triangle cell belongs to its domain; a
/// Voronoi cell to the lowest domain id among its node's triangles (a node
/// on an interface takes the lower domain's elevations). Setting a domain
/// again replaces its elevations; `count` 0 removes them (`botm` may then
/// be NULL). A broken rule gives `PSM_INVALID_ARGUMENT` naming the domain
/// and the layer, and the options are unchanged; a domain that is not in
/// the mesh makes `psm_mesh_write` fail with `PSM_INVALID_ARGUMENT`
/// naming it.
///
/// # Safety
/// `options` must be a live handle; `botm` must be NULL (with `count` 0) or
/// point to `count` doubles, read during the call only.
#[no_mangle]
pub unsafe extern "C" fn psm_write_options_set_domain_layers(
    options: *mut psm_write_options,
    domain: i32,
    top: f64,
    botm: *const f64,
    count: usize,
) -> psm_status {
    ffi_boundary!("psm_write_options_set_domain_layers", [options], {
        let bottoms = if count == 0 {
            None
        } else if botm.is_null() {
            return Err(Failure::new(
                psm_status::PSM_NULL_ARGUMENT,
                format!("argument `botm` is NULL with count {count}"),
            ));
        } else {
            // SAFETY: non-NULL; the caller guarantees `count` readable elements.
            Some(unsafe { std::slice::from_raw_parts(botm, count) }.to_vec())
        };
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        unsafe {
            update(options, |o| {
                o.domain_elevations.retain(|e| e.domain != domain);
                if let Some(botm) = bottoms {
                    o.domain_elevations
                        .push(DomainElevations { domain, top, botm });
                }
                Ok(())
            })
        }
    })
}

/// Sets what the SVG colours show: `PSM_SVG_COLOR_DOMAIN` (the default) or
/// `PSM_SVG_COLOR_QUALITY`; another value gives `PSM_INVALID_ARGUMENT`.
///
/// # Safety
/// `options` must be a live handle.
#[no_mangle]
pub unsafe extern "C" fn psm_write_options_set_svg_coloring(
    options: *mut psm_write_options,
    coloring: i32,
) -> psm_status {
    ffi_boundary!("psm_write_options_set_svg_coloring", [options], {
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        unsafe {
            update(options, |o| {
                o.svg_coloring = match coloring {
                    PSM_SVG_COLOR_DOMAIN => SvgColoring::Domain,
                    PSM_SVG_COLOR_QUALITY => SvgColoring::Quality,
                    other => {
                        return Err(invalid(format!("SVG colouring {other} is unknown (0-1)")))
                    }
                };
                Ok(())
            })
        }
    })
}

fn format_from_c(format: i32, path: &std::path::Path) -> Result<Format, Failure> {
    Ok(match format {
        PSM_FORMAT_BY_EXTENSION => Format::from_path(path).ok_or_else(|| {
            invalid(format!(
                "{}: no format for this extension (.vtu, .msh, .node, .disv, .svg); pass a PSM_FORMAT_* value",
                path.display()
            ))
        })?,
        PSM_FORMAT_VTU => Format::Vtu,
        PSM_FORMAT_MSH41 => Format::Msh41,
        PSM_FORMAT_MSH22 => Format::Msh22,
        PSM_FORMAT_TRIANGLE => Format::Triangle,
        PSM_FORMAT_DISV => Format::Disv,
        PSM_FORMAT_DISV_VORONOI => Format::DisvVoronoi,
        PSM_FORMAT_SVG => Format::Svg,
        other => return Err(invalid(format!("format {other} is unknown (0-7)"))),
    })
}

#[cfg(unix)]
fn path_from_bytes(bytes: &[u8]) -> Result<PathBuf, Failure> {
    use std::os::unix::ffi::OsStrExt;
    Ok(PathBuf::from(std::ffi::OsStr::from_bytes(bytes)))
}

#[cfg(not(unix))]
fn path_from_bytes(bytes: &[u8]) -> Result<PathBuf, Failure> {
    std::str::from_utf8(bytes)
        .map(PathBuf::from)
        .map_err(|_| invalid("path is not UTF-8".to_owned()))
}

/// Writes `mesh` to the file `path` (a NUL-terminated file name) in `format`
/// (`PSM_FORMAT_*`; `PSM_FORMAT_BY_EXTENSION` takes it from the name) with
/// `options` (NULL: the defaults of `psm_write_options_new`). The mesh and
/// options are only read; nothing is allocated for the caller.
///
/// The data go to a temporary file in the target's directory that is renamed
/// onto `path` once complete, so a failed call never leaves a partial file
/// (`PSM_FORMAT_TRIANGLE` writes `NAME.node`, `.ele`, `.neigh`, `.poly`).
/// File indices in the output follow each format (1-based for Gmsh and
/// MODFLOW, the options' base for Triangle, 0-based for VTU), whatever the
/// mesh's index base.
///
/// An unwritable path (missing directory, no permission, full disk) gives
/// `PSM_IO`, with the path and the operating system's reason in
/// `psm_last_error_message`; an unknown format or extension
/// `PSM_INVALID_ARGUMENT`.
///
/// # Safety
/// `mesh` must be a live handle, `path` a NUL-terminated string, `options`
/// NULL or a live handle; none may be changed by another thread during the call.
#[no_mangle]
pub unsafe extern "C" fn psm_mesh_write(
    mesh: *const psm_mesh,
    path: *const c_char,
    format: i32,
    options: *const psm_write_options,
) -> psm_status {
    ffi_boundary!("psm_mesh_write", [mesh, path], {
        // SAFETY: checked non-NULL; the caller guarantees NUL termination.
        let bytes = unsafe { CStr::from_ptr(path) }.to_bytes();
        let path = path_from_bytes(bytes)?;
        let format = format_from_c(format, &path)?;
        let defaults = WriteOptions::default();
        let options = if options.is_null() {
            &defaults
        } else {
            // SAFETY: non-NULL; the caller guarantees a live handle.
            unsafe { &(*options).inner }
        };
        // SAFETY: checked non-NULL; the caller guarantees a live handle.
        let mesh = unsafe { &(*mesh).inner };
        write_file(mesh, &path, format, options).map_err(|error| {
            let status = match &error {
                ExportError::Io { .. } | ExportError::Stream(_) | ExportError::Cancelled(_) => {
                    psm_status::PSM_IO
                }
                // A mesh from psm_generate always passes the writers' checks.
                ExportError::InconsistentMesh(_) => psm_status::PSM_INTERNAL,
                _ => psm_status::PSM_INVALID_ARGUMENT,
            };
            Failure::new(status, error.to_string())
        })
    })
}
