//! Unit tests of the C boundary itself, called the way C calls it.

use std::ffi::CStr;
use std::ptr;

use super::boundary::{ffi_boundary, psm_status, Failure};
use super::geometry::psm_geometry_free;
use super::mesh::psm_mesh_free;
use super::options::*;
use super::*;

fn last_error() -> String {
    // SAFETY: psm_last_error_message always returns a valid NUL-terminated string.
    unsafe { CStr::from_ptr(psm_last_error_message()) }
        .to_string_lossy()
        .into_owned()
}

fn status_text(status: i32) -> String {
    // SAFETY: psm_status_message always returns a static NUL-terminated string.
    unsafe { CStr::from_ptr(psm_status_message(status)) }
        .to_string_lossy()
        .into_owned()
}

/// A function shaped like every extern "C" one, whose body panics.
fn panicking_entry(out: *mut i32) -> psm_status {
    ffi_boundary!("psm_test_panics", [out], {
        if out.is_null() {
            return Err(Failure::new(psm_status::PSM_INTERNAL, "unreachable"));
        }
        panic!("deliberate panic in the core");
    })
}

#[test]
fn a_panic_becomes_internal_with_its_message_and_place() {
    let mut out = 7;
    let status = panicking_entry(&mut out);
    assert_eq!(status, psm_status::PSM_INTERNAL);
    assert_eq!(out, 7, "outputs untouched on failure");
    let text = last_error();
    assert!(
        text.starts_with("psm_test_panics: internal error"),
        "{text}"
    );
    assert!(text.contains("deliberate panic in the core"), "{text}");
    assert!(text.contains("src/ffi/tests.rs"), "{text}");
}

#[test]
fn null_pointers_are_named_and_refused_before_the_body_runs() {
    assert_eq!(
        panicking_entry(ptr::null_mut()),
        psm_status::PSM_NULL_ARGUMENT
    );
    assert_eq!(last_error(), "psm_test_panics: argument `out` is NULL");
    // SAFETY: NULL handles are what is being tested; the boundary refuses them.
    let status = unsafe { psm_options_set_alpha(ptr::null_mut(), 0.7) };
    assert_eq!(status, psm_status::PSM_NULL_ARGUMENT);
    assert!(last_error().contains("`options`"), "{}", last_error());
}

#[test]
fn free_null_does_nothing() {
    // SAFETY: NULL is documented as a no-op for every _free.
    unsafe {
        psm_geometry_free(ptr::null_mut());
        psm_options_free(ptr::null_mut());
        psm_mesh_free(ptr::null_mut());
    }
}

#[test]
fn options_start_at_the_documented_defaults_and_setters_check_ranges() {
    let mut handle: *mut psm_options = ptr::null_mut();
    // SAFETY: a valid out-pointer; the handle is freed at the end.
    unsafe {
        assert_eq!(psm_options_new(&mut handle), psm_status::PSM_OK);
        assert_eq!((*handle).inner, crate::Options::default());
        assert_eq!((*handle).index_base, 0);

        assert_eq!(
            psm_options_set_alpha(handle, 0.4),
            psm_status::PSM_INVALID_ARGUMENT
        );
        assert!(last_error().contains("alpha = 0.4"), "{}", last_error());
        assert_eq!(
            psm_options_set_alpha(handle, f64::NAN),
            psm_status::PSM_INVALID_ARGUMENT
        );
        assert_eq!(psm_options_set_alpha(handle, 0.5), psm_status::PSM_OK);
        assert_eq!(
            psm_options_set_relaxation(handle, 0.0),
            psm_status::PSM_INVALID_ARGUMENT
        );
        assert_eq!(psm_options_set_relaxation(handle, 1.0), psm_status::PSM_OK);
        assert_eq!(
            psm_options_set_smoothing_iterations(handle, -1),
            psm_status::PSM_INVALID_ARGUMENT
        );
        assert_eq!(
            psm_options_set_smoothing_iterations(handle, 0),
            psm_status::PSM_OK
        );
        assert_eq!(
            psm_options_set_spacing_factor(handle, f64::INFINITY),
            psm_status::PSM_INVALID_ARGUMENT
        );
        assert_eq!(
            psm_options_set_spacing_factor(handle, 0.5),
            psm_status::PSM_OK
        );
        assert_eq!(
            psm_options_set_max_nodes(handle, 2),
            psm_status::PSM_INVALID_ARGUMENT
        );
        assert_eq!(psm_options_set_max_nodes(handle, 1000), psm_status::PSM_OK);
        assert_eq!(
            psm_options_set_method(handle, 3),
            psm_status::PSM_INVALID_ARGUMENT
        );
        assert_eq!(
            psm_options_set_method(handle, PSM_METHOD_DIRECT),
            psm_status::PSM_OK
        );
        assert_eq!(
            psm_options_set_index_base(handle, 2),
            psm_status::PSM_INVALID_ARGUMENT
        );
        assert!(last_error().contains("index_base"), "{}", last_error());
        assert_eq!(psm_options_set_index_base(handle, 1), psm_status::PSM_OK);

        let expected = crate::Options {
            alpha: 0.5,
            relaxation: 1.0,
            smoothing_iterations: 0,
            spacing_factor: 0.5,
            max_nodes: 1000,
            method: crate::InteriorMethod::Direct,
            ..crate::Options::default()
        };
        assert_eq!(
            (*handle).inner,
            expected,
            "refused values left the options unchanged"
        );
        assert_eq!((*handle).index_base, 1);
        psm_options_free(handle);
    }
}

#[test]
fn every_status_has_its_fixed_number_and_a_message() {
    let numbers: Vec<i32> = psm_status::ALL.iter().map(|s| *s as i32).collect();
    assert_eq!(numbers, (0..10).collect::<Vec<i32>>());
    assert_eq!(status_text(0), "ok");
    assert_eq!(status_text(4), "the output array is too small");
    assert_eq!(status_text(99), "unknown status");
    assert_eq!(status_text(-1), "unknown status");
}

#[test]
fn last_error_is_per_thread() {
    assert_eq!(
        panicking_entry(ptr::null_mut()),
        psm_status::PSM_NULL_ARGUMENT
    );
    let other = std::thread::spawn(last_error).join().expect("thread runs");
    assert_eq!(other, "", "a fresh thread has no last error");
    assert!(last_error().contains("`out`"));
}

#[test]
fn version_strings() {
    // SAFETY: static NUL-terminated string.
    let version = unsafe { CStr::from_ptr(psm_version()) };
    assert_eq!(version.to_str().unwrap(), env!("CARGO_PKG_VERSION"));
    assert_eq!(psm_abi_version(), info::PSM_ABI_VERSION);
}

#[test]
fn report_layout_has_no_hidden_padding() {
    // 26 int64 counts, 2 int32, 7 doubles: the C and Fortran drivers check the same size.
    assert_eq!(std::mem::size_of::<psm_report>(), 26 * 8 + 2 * 4 + 8 * 8);
    assert_eq!(std::mem::align_of::<psm_report>(), 8);
}

#[test]
fn every_getter_reads_back_its_setter() {
    let mut handle: *mut psm_options = ptr::null_mut();
    let (mut method, mut iterations, mut base) = (-1, -1, -1);
    let (mut alpha, mut relaxation, mut factor) = (0.0, 0.0, 0.0);
    let mut budget = 0i64;
    // SAFETY: a valid out-pointer and live outputs; the handle is freed at the end.
    unsafe {
        assert_eq!(psm_options_new(&mut handle), psm_status::PSM_OK);
        assert_eq!(psm_options_set_alpha(handle, 1.75), psm_status::PSM_OK);
        assert_eq!(
            psm_options_set_smoothing_iterations(handle, 1000),
            psm_status::PSM_OK
        );
        assert_eq!(psm_options_set_relaxation(handle, 0.3), psm_status::PSM_OK);
        assert_eq!(
            psm_options_set_spacing_factor(handle, 0.125),
            psm_status::PSM_OK
        );
        assert_eq!(
            psm_options_set_max_nodes(handle, 1_073_741_823),
            psm_status::PSM_OK
        );
        assert_eq!(
            psm_options_set_max_nodes(handle, 1_073_741_824),
            psm_status::PSM_INVALID_ARGUMENT
        );
        assert!(last_error().contains("[3, 1073741823]"), "{}", last_error());
        assert_eq!(psm_options_set_index_base(handle, 1), psm_status::PSM_OK);

        assert_eq!(
            psm_options_get_method(handle, &mut method),
            psm_status::PSM_OK
        );
        assert_eq!(
            psm_options_get_alpha(handle, &mut alpha),
            psm_status::PSM_OK
        );
        assert_eq!(
            psm_options_get_smoothing_iterations(handle, &mut iterations),
            psm_status::PSM_OK
        );
        assert_eq!(
            psm_options_get_relaxation(handle, &mut relaxation),
            psm_status::PSM_OK
        );
        assert_eq!(
            psm_options_get_spacing_factor(handle, &mut factor),
            psm_status::PSM_OK
        );
        assert_eq!(
            psm_options_get_max_nodes(handle, &mut budget),
            psm_status::PSM_OK
        );
        assert_eq!(
            psm_options_get_index_base(handle, &mut base),
            psm_status::PSM_OK
        );
        assert_eq!(
            psm_options_get_alpha(handle, ptr::null_mut()),
            psm_status::PSM_NULL_ARGUMENT
        );
        psm_options_free(handle);
    }
    assert_eq!(method, PSM_METHOD_QUALITY);
    assert_eq!(alpha, 1.75);
    assert_eq!(iterations, 1000);
    assert_eq!(relaxation, 0.3);
    assert_eq!(factor, 0.125);
    assert_eq!(budget, 1_073_741_823);
    assert_eq!(base, 1);
}

#[test]
fn a_binding_message_becomes_the_last_error() {
    // SAFETY: NUL-terminated literals, and NULL, which the boundary refuses.
    unsafe {
        assert_eq!(
            psm_set_last_error_message(c"psm_add_points: xy is 3 x 4".as_ptr()),
            psm_status::PSM_OK
        );
        assert_eq!(last_error(), "psm_add_points: xy is 3 x 4");
        assert_eq!(
            psm_set_last_error_message(ptr::null()),
            psm_status::PSM_NULL_ARGUMENT
        );
    }
    assert_eq!(
        last_error(),
        "psm_set_last_error_message: argument `message` is NULL"
    );
}

mod add_time_checks {
    use super::*;
    use crate::ffi::geometry::*;

    /// A geometry with points 0..=5 (a unit square and two inner points)
    /// and domain 1 without rings.
    fn square_points() -> *mut psm_geometry {
        let xy = [0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 0.5, 0.5, 0.25, 0.5];
        let spacing = [0.2; 6];
        let mut geometry = ptr::null_mut();
        let mut first = -1;
        // SAFETY: valid out-pointers and arrays of the stated lengths.
        unsafe {
            assert_eq!(psm_geometry_new(&mut geometry), psm_status::PSM_OK);
            assert_eq!(
                psm_geometry_add_points(geometry, xy.as_ptr(), spacing.as_ptr(), 6, &mut first),
                psm_status::PSM_OK
            );
            assert_eq!(psm_geometry_add_domain(geometry, 1), psm_status::PSM_OK);
        }
        geometry
    }

    /// Runs `add` on a fresh geometry; checks its status, that the last error
    /// contains `message` and that the geometry did not change.
    fn refused(
        add: impl FnOnce(*mut psm_geometry) -> psm_status,
        status: psm_status,
        message: &str,
    ) {
        let geometry = square_points();
        // SAFETY: a live handle from square_points, freed below.
        let before = unsafe { (*geometry).inner.clone() };
        assert_eq!(add(geometry), status, "{}", last_error());
        assert!(last_error().contains(message), "{}", last_error());
        // SAFETY: as above.
        unsafe {
            assert_eq!(
                (*geometry).inner,
                before,
                "a refused add changed the geometry"
            );
            psm_geometry_free(geometry);
        }
    }

    #[test]
    fn rings() {
        let ring = |domain: i32, points: &'static [i32]| {
            // SAFETY: `points` holds `points.len()` indices; no curved flags.
            move |g| unsafe {
                psm_geometry_add_ring(g, domain, points.as_ptr(), points.len(), ptr::null())
            }
        };
        refused(
            ring(2, &[0, 1, 2]),
            psm_status::PSM_INVALID_INDEX,
            "psm_geometry_add_ring: domain 2 does not exist",
        );
        refused(
            ring(1, &[0, 1]),
            psm_status::PSM_INVALID_GEOMETRY,
            "domain 1, ring 0: only 2 points (a ring needs at least 3)",
        );
        refused(
            ring(1, &[]),
            psm_status::PSM_INVALID_GEOMETRY,
            "domain 1, ring 0: only 0 points",
        );
        refused(
            ring(1, &[0, 1, 6]),
            psm_status::PSM_INVALID_INDEX,
            "domain 1, ring 0: position 2 refers to point 6, but there are only 6 points",
        );
        refused(
            ring(1, &[0, -3, 2]),
            psm_status::PSM_INVALID_INDEX,
            "domain 1, ring 0: point at position 1 is -3",
        );
        refused(
            ring(1, &[0, 1, 1, 2]),
            psm_status::PSM_INVALID_GEOMETRY,
            "domain 1, ring 0: point 1 appears twice, at positions 1 and 2",
        );
        refused(
            ring(1, &[0, 1, 2, 3, 0]),
            psm_status::PSM_INVALID_GEOMETRY,
            "point 0 appears twice, at positions 0 and 4",
        );
    }

    #[test]
    fn embedded_points_and_lines() {
        let line = |points: &'static [i32]| {
            // SAFETY: `points` holds `points.len()` indices.
            move |g| unsafe { psm_geometry_add_embedded_line(g, points.as_ptr(), points.len()) }
        };
        refused(
            line(&[4]),
            psm_status::PSM_INVALID_GEOMETRY,
            "embedded line 0: only 1 points",
        );
        refused(
            line(&[4, 9]),
            psm_status::PSM_INVALID_INDEX,
            "embedded line 0: position 1 refers to point 9",
        );
        refused(
            line(&[4, 5, 4]),
            psm_status::PSM_INVALID_GEOMETRY,
            "embedded line 0: point 4 appears twice, at positions 0 and 2",
        );
        refused(
            // SAFETY: a live handle.
            |g| unsafe { psm_geometry_add_embedded_point(g, 6) },
            psm_status::PSM_INVALID_INDEX,
            "embedded point 0 refers to point 6",
        );
        refused(
            // SAFETY: a live handle.
            |g| unsafe { psm_geometry_add_embedded_point(g, -1) },
            psm_status::PSM_INVALID_INDEX,
            "embedded point 0 is -1",
        );
    }

    #[test]
    fn point_values() {
        let mut index = -7;
        refused(
            // SAFETY: a live handle and a writable index.
            |g| unsafe { psm_geometry_add_point(g, 0.5, 0.5, 0.0, &mut index) },
            psm_status::PSM_INVALID_GEOMETRY,
            "point 6: spacing 0 is not allowed",
        );
        refused(
            // SAFETY: a live handle and a writable index.
            |g| unsafe { psm_geometry_add_point(g, f64::NAN, 0.5, 0.1, &mut index) },
            psm_status::PSM_INVALID_GEOMETRY,
            "point 6: coordinates (NaN, 0.5) are not finite",
        );
        assert_eq!(index, -7, "outputs untouched on failure");
        let xy = [2.0, 2.0, 3.0, f64::INFINITY];
        let spacing = [0.1, 0.1];
        let mut first = -7;
        refused(
            // SAFETY: arrays of 2 points and a writable index.
            |g| unsafe { psm_geometry_add_points(g, xy.as_ptr(), spacing.as_ptr(), 2, &mut first) },
            psm_status::PSM_INVALID_GEOMETRY,
            "point 7: coordinates (3, inf) are not finite",
        );
        assert_eq!(first, -7);
    }
}

/// Two x coordinates one unit in the last place apart stay two different
/// points through psm_geometry_read_json, each the nearest double to its
/// text, and the used one comes out of psm_mesh_node_xy bit for bit.
#[test]
fn json_numbers_one_ulp_apart_stay_apart_through_the_c_abi() {
    use super::geometry::{psm_geometry_read_json, psm_geometry_validate};
    use super::mesh::{psm_generate, psm_mesh_node_count, psm_mesh_node_xy};

    let (near, other) = ("-10846.774642989145", "-10846.774642989143");
    let text = format!(
        r#"{{"format": "psmesh-geometry", "version": 1,
            "points": [[{near}, 5321.0987654321094, 20], [-10746.5, 5321.0987654321094, 20],
                       [-10746.5, 5421.25, 20], [{near}, 5421.25, 20], [{other}, 0.0, 20]],
            "domains": [{{"id": 1, "rings": [{{"points": [0, 1, 2, 3]}}]}}]}}"#
    );
    let path = std::env::temp_dir().join(format!("psmesh-ffi-ulp-{}.json", std::process::id()));
    std::fs::write(&path, text).expect("write the scratch file");
    let c_path = std::ffi::CString::new(path.to_str().expect("UTF-8 temp path")).unwrap();
    let mut geometry: *mut psm_geometry = ptr::null_mut();
    let mut options: *mut psm_options = ptr::null_mut();
    let mut mesh: *mut psm_mesh = ptr::null_mut();
    let mut count = 0usize;
    // SAFETY: a NUL-terminated path, valid out-pointers; every handle is freed below.
    let xy = unsafe {
        let status = psm_geometry_read_json(c_path.as_ptr(), &mut geometry);
        let _ = std::fs::remove_file(&path);
        assert_eq!(status, psm_status::PSM_OK, "{}", last_error());
        let points = &(*geometry).inner.points;
        assert_eq!(
            points[0].x.to_bits(),
            near.parse::<f64>().unwrap().to_bits()
        );
        assert_eq!(
            points[4].x.to_bits(),
            other.parse::<f64>().unwrap().to_bits()
        );
        assert_eq!(points[0].x.to_bits().abs_diff(points[4].x.to_bits()), 1);
        assert_eq!(psm_geometry_validate(geometry), psm_status::PSM_OK);
        assert_eq!(psm_options_new(&mut options), psm_status::PSM_OK);
        assert_eq!(
            psm_generate(geometry, options, &mut mesh),
            psm_status::PSM_OK,
            "{}",
            last_error()
        );
        assert_eq!(psm_mesh_node_count(mesh, &mut count), psm_status::PSM_OK);
        let mut xy = vec![0.0; 2 * count];
        assert_eq!(
            psm_mesh_node_xy(mesh, xy.as_mut_ptr(), xy.len()),
            psm_status::PSM_OK
        );
        psm_mesh_free(mesh);
        psm_options_free(options);
        psm_geometry_free(geometry);
        xy
    };
    let near_bits = near.parse::<f64>().unwrap().to_bits();
    let corner_nodes = xy
        .chunks_exact(2)
        .filter(|node| node[0].to_bits() == near_bits)
        .count();
    assert!(
        corner_nodes >= 2,
        "the corners at x = {near} reach the mesh bit for bit ({corner_nodes} nodes)"
    );
}

#[test]
fn curve_options_read_back_and_refuse_their_out_of_range_values() {
    use super::curve_options::*;
    let mut handle: *mut psm_options = ptr::null_mut();
    let (mut degree, mut per_turn) = (-1i32, -1.0f64);
    // SAFETY: a valid out-pointer and live outputs; the handle is freed at the end.
    unsafe {
        assert_eq!(psm_options_new(&mut handle), psm_status::PSM_OK);
        assert_eq!(
            psm_options_get_spline_degree(handle, &mut degree),
            psm_status::PSM_OK
        );
        assert_eq!(degree, 3);
        assert_eq!(psm_options_set_spline_degree(handle, 5), psm_status::PSM_OK);
        for bad in [-1, 0, 8] {
            assert_eq!(
                psm_options_set_spline_degree(handle, bad),
                psm_status::PSM_INVALID_ARGUMENT
            );
            assert!(last_error().contains("spline_degree"), "{}", last_error());
        }
        assert_eq!(
            psm_options_get_spline_degree(handle, &mut degree),
            psm_status::PSM_OK
        );
        assert_eq!(degree, 5);
        assert_eq!(
            psm_options_set_min_points_per_turn(handle, 24.0),
            psm_status::PSM_OK
        );
        assert_eq!(
            psm_options_set_min_points_per_turn(handle, 0.5),
            psm_status::PSM_INVALID_ARGUMENT
        );
        assert_eq!(
            psm_options_get_min_points_per_turn(handle, &mut per_turn),
            psm_status::PSM_OK
        );
        assert_eq!(per_turn, 24.0);
        let mut gradation = -1.0f64;
        assert_eq!(psm_options_set_gradation(handle, 0.3), psm_status::PSM_OK);
        assert_eq!(
            psm_options_set_gradation(handle, 11.0),
            psm_status::PSM_INVALID_ARGUMENT
        );
        assert!(last_error().contains("gradation"), "{}", last_error());
        assert_eq!(
            psm_options_get_gradation(handle, &mut gradation),
            psm_status::PSM_OK
        );
        assert_eq!(gradation, 0.3);
        assert_eq!(
            psm_options_get_spline_degree(handle, ptr::null_mut()),
            psm_status::PSM_NULL_ARGUMENT
        );
        psm_options_free(handle);
    }
}

/// Threads and the domain list: setters, getters and their refusals.
#[test]
fn threads_and_domains_read_back_and_refuse_bad_values() {
    use super::domains::*;
    let mut handle: *mut psm_options = ptr::null_mut();
    let mut threads = -1;
    let mut count = 99usize;
    // SAFETY: valid out-pointers and arrays; NULL only where refusals are tested.
    unsafe {
        assert_eq!(psm_options_new(&mut handle), psm_status::PSM_OK);
        assert_eq!(
            psm_options_get_threads(handle, &mut threads),
            psm_status::PSM_OK
        );
        assert_eq!(threads, 0, "default: one thread per core");
        assert_eq!(psm_options_set_threads(handle, 4), psm_status::PSM_OK);
        assert_eq!(
            psm_options_set_threads(handle, -1),
            psm_status::PSM_INVALID_ARGUMENT
        );
        assert!(last_error().contains("threads = -1"), "{}", last_error());
        assert_eq!(
            psm_options_set_threads(handle, 1025),
            psm_status::PSM_INVALID_ARGUMENT
        );
        assert!(last_error().contains("threads"), "{}", last_error());
        assert_eq!(psm_options_set_threads(handle, 1024), psm_status::PSM_OK);
        assert_eq!(
            psm_options_get_threads(handle, &mut threads),
            psm_status::PSM_OK
        );
        assert_eq!(threads, 1024, "refused values left the last good one");
        assert_eq!(
            psm_options_set_threads(ptr::null_mut(), 1),
            psm_status::PSM_NULL_ARGUMENT
        );
        assert_eq!(
            psm_options_get_threads(handle, ptr::null_mut()),
            psm_status::PSM_NULL_ARGUMENT
        );
        assert!(last_error().contains("`out_threads`"), "{}", last_error());

        assert_eq!(
            psm_options_domain_count(handle, &mut count),
            psm_status::PSM_OK
        );
        assert_eq!(count, 0, "default: every domain");
        let ids = [5, 2, 9];
        assert_eq!(
            psm_options_set_domains(handle, ids.as_ptr(), ids.len()),
            psm_status::PSM_OK
        );
        assert_eq!(
            psm_options_domain_count(handle, &mut count),
            psm_status::PSM_OK
        );
        assert_eq!(count, 3);
        let mut out = [-7; 3];
        assert_eq!(
            psm_options_get_domains(handle, out.as_mut_ptr(), 2),
            psm_status::PSM_BUFFER_TOO_SMALL
        );
        assert_eq!(out, [-7; 3], "nothing written on a short array");
        assert!(last_error().contains("domains needs 3"), "{}", last_error());
        assert_eq!(
            psm_options_get_domains(handle, out.as_mut_ptr(), 3),
            psm_status::PSM_OK
        );
        assert_eq!(out, ids, "the ids in the order given");
        assert_eq!(
            psm_options_get_domains(handle, ptr::null_mut(), 3),
            psm_status::PSM_NULL_ARGUMENT
        );
        // NULL ids with a count: refused, the list kept.
        assert_eq!(
            psm_options_set_domains(handle, ptr::null(), 2),
            psm_status::PSM_NULL_ARGUMENT
        );
        assert!(last_error().contains("`ids`"), "{}", last_error());
        assert_eq!((*handle).inner.domains, ids.to_vec());
        // NULL ids with count 0: back to every domain.
        assert_eq!(
            psm_options_set_domains(handle, ptr::null(), 0),
            psm_status::PSM_OK
        );
        assert_eq!(
            psm_options_domain_count(handle, &mut count),
            psm_status::PSM_OK
        );
        assert_eq!(count, 0);
        assert_eq!(
            psm_options_domain_count(ptr::null(), &mut count),
            psm_status::PSM_NULL_ARGUMENT
        );
        psm_options_free(handle);
    }
}

/// Two unit squares side by side: domain 1 on [0, 1], domain 2 on [1, 2].
fn two_squares() -> *mut psm_geometry {
    use super::geometry::{
        psm_geometry_add_domain, psm_geometry_add_points, psm_geometry_add_ring, psm_geometry_new,
    };
    let xy = [0.0, 0.0, 1.0, 0.0, 2.0, 0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 1.0];
    let spacing = [0.2, 0.1, 0.2, 0.2, 0.1, 0.2];
    let mut geometry: *mut psm_geometry = ptr::null_mut();
    let mut first = -1;
    // SAFETY: valid arrays and out-pointers; the caller frees the geometry.
    unsafe {
        assert_eq!(psm_geometry_new(&mut geometry), psm_status::PSM_OK);
        assert_eq!(
            psm_geometry_add_points(geometry, xy.as_ptr(), spacing.as_ptr(), 6, &mut first),
            psm_status::PSM_OK
        );
        for (id, ring) in [(1, [0, 1, 4, 5]), (2, [1, 2, 3, 4])] {
            assert_eq!(psm_geometry_add_domain(geometry, id), psm_status::PSM_OK);
            assert_eq!(
                psm_geometry_add_ring(geometry, id, ring.as_ptr(), 4, ptr::null()),
                psm_status::PSM_OK
            );
        }
    }
    geometry
}

/// Meshes `geometry` with index base `base` and the domain list `ids`.
fn mesh_domains(
    geometry: *const psm_geometry,
    base: i32,
    ids: &[i32],
) -> Result<*mut psm_mesh, psm_status> {
    use super::domains::psm_options_set_domains;
    use super::mesh::psm_generate;
    let mut options: *mut psm_options = ptr::null_mut();
    let mut mesh: *mut psm_mesh = ptr::null_mut();
    // SAFETY: valid out-pointers; the options are freed here, the mesh by the caller.
    unsafe {
        assert_eq!(psm_options_new(&mut options), psm_status::PSM_OK);
        assert_eq!(
            psm_options_set_index_base(options, base),
            psm_status::PSM_OK
        );
        assert_eq!(
            psm_options_set_domains(options, ids.as_ptr(), ids.len()),
            psm_status::PSM_OK
        );
        let status = psm_generate(geometry, options, &mut mesh);
        psm_options_free(options);
        if status == psm_status::PSM_OK {
            Ok(mesh)
        } else {
            Err(status)
        }
    }
}

#[test]
fn an_unknown_subset_domain_fails_generate_naming_domains() {
    let geometry = two_squares();
    assert_eq!(
        mesh_domains(geometry, 0, &[3]).err(),
        Some(psm_status::PSM_INVALID_ARGUMENT)
    );
    assert!(last_error().contains("psm_generate"), "{}", last_error());
    assert!(last_error().contains("domains"), "{}", last_error());
    assert_eq!(
        mesh_domains(geometry, 0, &[2, 2]).err(),
        Some(psm_status::PSM_INVALID_ARGUMENT)
    );
    assert!(last_error().contains("domains"), "{}", last_error());
    // SAFETY: made by two_squares, freed once.
    unsafe { psm_geometry_free(geometry) };
}

/// Every per-domain query of one mesh: counts, coordinates, triangles and
/// the node map, all consistent with the whole mesh's arrays.
#[test]
fn per_domain_queries_match_the_whole_mesh_through_the_node_map() {
    use super::domains::*;
    use super::mesh::{
        psm_mesh_node_count, psm_mesh_node_xy, psm_mesh_triangle_count, psm_mesh_triangle_domains,
        psm_mesh_triangles,
    };
    let geometry = two_squares();
    let mesh = mesh_domains(geometry, 1, &[]).expect("two squares mesh");
    // SAFETY: a live mesh; arrays sized from the counts; NULL only where refusals are tested.
    unsafe {
        let (mut nodes, mut triangles) = (0usize, 0usize);
        assert_eq!(psm_mesh_node_count(mesh, &mut nodes), psm_status::PSM_OK);
        assert_eq!(
            psm_mesh_triangle_count(mesh, &mut triangles),
            psm_status::PSM_OK
        );
        let mut xy = vec![0.0; 2 * nodes];
        let mut corners = vec![0; 3 * triangles];
        let mut domains = vec![0; triangles];
        assert_eq!(
            psm_mesh_node_xy(mesh, xy.as_mut_ptr(), xy.len()),
            psm_status::PSM_OK
        );
        assert_eq!(
            psm_mesh_triangles(mesh, corners.as_mut_ptr(), corners.len()),
            psm_status::PSM_OK
        );
        assert_eq!(
            psm_mesh_triangle_domains(mesh, domains.as_mut_ptr(), triangles),
            psm_status::PSM_OK
        );

        let mut seen_nodes = 0;
        for domain in [1, 2] {
            let (mut n, mut t) = (0usize, 0usize);
            assert_eq!(
                psm_mesh_domain_node_count(mesh, domain, &mut n),
                psm_status::PSM_OK
            );
            assert_eq!(
                psm_mesh_domain_triangle_count(mesh, domain, &mut t),
                psm_status::PSM_OK
            );
            assert_eq!(t, domains.iter().filter(|&&d| d == domain).count());
            assert!(n >= 3 && n < nodes, "domain {domain}: {n} of {nodes} nodes");
            seen_nodes += n;
            let mut local_xy = vec![0.0; 2 * n];
            let mut local = vec![0; 3 * t];
            let mut map = vec![0; n];
            assert_eq!(
                psm_mesh_domain_node_xy(mesh, domain, local_xy.as_mut_ptr(), 2 * n),
                psm_status::PSM_OK
            );
            assert_eq!(
                psm_mesh_domain_triangles(mesh, domain, local.as_mut_ptr(), 3 * t),
                psm_status::PSM_OK
            );
            assert_eq!(
                psm_mesh_domain_node_map(mesh, domain, map.as_mut_ptr(), n),
                psm_status::PSM_OK
            );
            assert!(map.windows(2).all(|w| w[0] < w[1]), "map ascending");
            for (l, &g) in map.iter().enumerate() {
                // 1-based on both sides.
                let g = (g - 1) as usize;
                assert_eq!(local_xy[2 * l].to_bits(), xy[2 * g].to_bits());
                assert_eq!(local_xy[2 * l + 1].to_bits(), xy[2 * g + 1].to_bits());
            }
            let whole: Vec<i32> = (0..triangles)
                .filter(|&k| domains[k] == domain)
                .flat_map(|k| corners[3 * k..3 * k + 3].to_vec())
                .collect();
            let through_map: Vec<i32> = local.iter().map(|&l| map[(l - 1) as usize]).collect();
            assert_eq!(
                through_map, whole,
                "domain {domain} triangles, in the whole mesh's order"
            );
            assert!(
                local.iter().all(|&l| l >= 1 && l as usize <= n),
                "1-based local indices"
            );
        }
        assert!(
            seen_nodes > nodes,
            "the interface nodes belong to both domains"
        );

        // Errors: unknown domain, short arrays, NULL; nothing written on any.
        let mut count = 77usize;
        assert_eq!(
            psm_mesh_domain_node_count(mesh, 7, &mut count),
            psm_status::PSM_INVALID_INDEX
        );
        assert!(last_error().contains("domain 7"), "{}", last_error());
        assert!(
            last_error().contains("psm_mesh_domain_node_count"),
            "{}",
            last_error()
        );
        assert_eq!(count, 77);
        assert_eq!(
            psm_mesh_domain_triangle_count(mesh, 0, &mut count),
            psm_status::PSM_INVALID_INDEX
        );
        assert!(last_error().contains("domain 0"), "{}", last_error());
        let mut small = [-5.0; 4];
        assert_eq!(
            psm_mesh_domain_node_xy(mesh, 1, small.as_mut_ptr(), 4),
            psm_status::PSM_BUFFER_TOO_SMALL
        );
        assert_eq!(small, [-5.0; 4]);
        let mut small = [-5; 4];
        assert_eq!(
            psm_mesh_domain_triangles(mesh, 1, small.as_mut_ptr(), 4),
            psm_status::PSM_BUFFER_TOO_SMALL
        );
        assert_eq!(
            psm_mesh_domain_node_map(mesh, 2, small.as_mut_ptr(), 4),
            psm_status::PSM_BUFFER_TOO_SMALL
        );
        assert_eq!(
            psm_mesh_domain_node_map(mesh, 9, small.as_mut_ptr(), 4),
            psm_status::PSM_INVALID_INDEX
        );
        assert_eq!(small, [-5; 4]);
        assert_eq!(
            psm_mesh_domain_node_count(ptr::null(), 1, &mut count),
            psm_status::PSM_NULL_ARGUMENT
        );
        assert_eq!(
            psm_mesh_domain_node_count(mesh, 1, ptr::null_mut()),
            psm_status::PSM_NULL_ARGUMENT
        );
        assert_eq!(
            psm_mesh_domain_triangles(mesh, 1, ptr::null_mut(), 100),
            psm_status::PSM_NULL_ARGUMENT
        );
        assert!(last_error().contains("`out_triangles`"), "{}", last_error());
        psm_mesh_free(mesh);
    }
}

/// A subset run: its one domain's mesh is bitwise the whole-model run's,
/// and the domain it left out is unknown to it.
#[test]
fn a_domain_meshed_alone_equals_its_part_of_the_whole_mesh() {
    use super::domains::*;
    let geometry = two_squares();
    let whole = mesh_domains(geometry, 0, &[]).expect("whole");
    let alone = mesh_domains(geometry, 0, &[2]).expect("domain 2 alone");
    // SAFETY: live meshes; arrays sized from the counts.
    unsafe {
        let copy = |mesh: *mut psm_mesh| {
            let (mut n, mut t) = (0usize, 0usize);
            assert_eq!(
                psm_mesh_domain_node_count(mesh, 2, &mut n),
                psm_status::PSM_OK
            );
            assert_eq!(
                psm_mesh_domain_triangle_count(mesh, 2, &mut t),
                psm_status::PSM_OK
            );
            let mut xy = vec![0.0f64; 2 * n];
            let mut corners = vec![0; 3 * t];
            assert_eq!(
                psm_mesh_domain_node_xy(mesh, 2, xy.as_mut_ptr(), 2 * n),
                psm_status::PSM_OK
            );
            assert_eq!(
                psm_mesh_domain_triangles(mesh, 2, corners.as_mut_ptr(), 3 * t),
                psm_status::PSM_OK
            );
            (
                xy.iter().map(|v| v.to_bits()).collect::<Vec<u64>>(),
                corners,
            )
        };
        assert_eq!(copy(alone), copy(whole));
        let mut count = 0usize;
        assert_eq!(
            psm_mesh_domain_node_count(alone, 1, &mut count),
            psm_status::PSM_INVALID_INDEX
        );
        assert!(last_error().contains("its domains: 2"), "{}", last_error());
        psm_mesh_free(whole);
        psm_mesh_free(alone);
        psm_geometry_free(geometry);
    }
}

#[test]
fn quality_summary_layout_has_no_hidden_padding() {
    use super::quality::psm_quality_summary;
    use std::mem::{align_of, offset_of, size_of};
    // 2 int32, 8 int64 counts, 11 doubles, 2 x 3 percentiles, 12 int64 bins:
    // the C and Fortran drivers check the same size and offsets.
    assert_eq!(
        size_of::<psm_quality_summary>(),
        2 * 4 + 8 * 8 + 11 * 8 + 6 * 8 + 12 * 8
    );
    assert_eq!(size_of::<psm_quality_summary>(), 304);
    assert_eq!(align_of::<psm_quality_summary>(), 8);
    assert_eq!(offset_of!(psm_quality_summary, triangles), 8);
    assert_eq!(offset_of!(psm_quality_summary, min_angle_deg), 72);
    assert_eq!(
        offset_of!(psm_quality_summary, min_angle_percentiles_deg),
        160
    );
    assert_eq!(offset_of!(psm_quality_summary, min_angle_histogram), 208);
}

/// The summary through the C ABI, for the whole mesh and each domain, is
/// bitwise psmesh::quality::quality_summary, field by field.
#[test]
fn quality_summaries_through_the_abi_are_bitwise_the_core_ones() {
    use super::quality::{psm_mesh_quality_summary, psm_quality_summary};
    use crate::quality::quality_summary;
    let geometry = two_squares();
    let mesh = mesh_domains(geometry, 1, &[]).expect("two squares mesh");
    let mut triangles_per_domain = 0;
    for domain in [0, 1, 2] {
        let mut got = psm_quality_summary::default();
        // SAFETY: a live mesh and a writable struct.
        let status = unsafe { psm_mesh_quality_summary(mesh, domain, &mut got) };
        assert_eq!(status, psm_status::PSM_OK, "{}", last_error());
        // SAFETY: a live mesh handle.
        let want = quality_summary(unsafe { &(*mesh).inner }, domain);
        let m = &want.mesh;
        assert_eq!(got.domain, domain);
        assert_eq!(got.reserved, 0);
        assert!(got.triangles > 0);
        let counts = [
            (got.triangles, m.triangles),
            (got.edges, m.edges),
            (got.degenerate_triangles, m.degenerate_triangles),
            (got.inverted_triangles, m.inverted_triangles),
            (got.degenerate_edges, m.degenerate_edges),
            (got.triangles_below_30_deg, want.triangles_below_bar),
            (
                got.triangles_at_sharp_corners,
                want.triangles_at_sharp_corners,
            ),
            (
                got.triangles_below_30_deg_away_from_sharp_corners,
                want.triangles_below_bar_away_from_sharp_corners,
            ),
        ];
        for (k, (a, b)) in counts.iter().enumerate() {
            assert_eq!(*a, *b as i64, "domain {domain}, count {k}");
        }
        let doubles = [
            (got.min_angle_deg, m.min_angle_deg),
            (got.max_angle_deg, m.max_angle_deg),
            (got.mean_min_angle_deg, m.mean_min_angle_deg),
            (got.min_radius_ratio, m.min_radius_ratio),
            (got.mean_radius_ratio, m.mean_radius_ratio),
            (got.tau, m.spacing_efficiency),
            (got.min_length_ratio, m.min_length_ratio),
            (got.max_length_ratio, m.max_length_ratio),
            (got.edges_within_band, want.edges_within_band),
            (
                got.min_angle_away_from_sharp_corners_deg,
                want.min_angle_away_from_sharp_corners_deg,
            ),
            (got.total_area, m.total_area),
            (
                got.min_angle_percentiles_deg[0],
                want.min_angle_percentiles_deg[0],
            ),
            (
                got.min_angle_percentiles_deg[1],
                want.min_angle_percentiles_deg[1],
            ),
            (
                got.min_angle_percentiles_deg[2],
                want.min_angle_percentiles_deg[2],
            ),
            (
                got.radius_ratio_percentiles[0],
                want.radius_ratio_percentiles[0],
            ),
            (
                got.radius_ratio_percentiles[1],
                want.radius_ratio_percentiles[1],
            ),
            (
                got.radius_ratio_percentiles[2],
                want.radius_ratio_percentiles[2],
            ),
        ];
        for (k, (a, b)) in doubles.iter().enumerate() {
            assert_eq!(a.to_bits(), b.to_bits(), "domain {domain}, double {k}");
        }
        for (k, (a, b)) in got
            .min_angle_histogram
            .iter()
            .zip(&want.min_angle_histogram)
            .enumerate()
        {
            assert_eq!(*a, *b as i64, "domain {domain}, bin {k}");
        }
        assert_eq!(got.min_angle_histogram.iter().sum::<i64>(), got.triangles);
        // A unit square of domain 1 or 2 (area 1), both together (area 2).
        let area = if domain == 0 { 2.0 } else { 1.0 };
        assert!((got.total_area - area).abs() < 1e-12, "{}", got.total_area);
        if domain != 0 {
            triangles_per_domain += got.triangles;
        }
    }
    let mut whole = psm_quality_summary::default();
    // SAFETY: a live mesh and a writable struct; the mesh and geometry are freed once.
    unsafe {
        assert_eq!(
            psm_mesh_quality_summary(mesh, 0, &mut whole),
            psm_status::PSM_OK
        );
        psm_mesh_free(mesh);
        psm_geometry_free(geometry);
    }
    assert_eq!(triangles_per_domain, whole.triangles);
}

/// The per-triangle arrays are bitwise psmesh::quality::element_qualities,
/// and the Jacobians are twice the (positive) triangle areas.
#[test]
fn per_triangle_quality_arrays_are_bitwise_the_core_ones() {
    use super::mesh::psm_mesh_triangle_count;
    use super::quality::*;
    use crate::quality::{element_qualities, element_quality};
    let geometry = two_squares();
    let mesh = mesh_domains(geometry, 0, &[]).expect("two squares mesh");
    // SAFETY: a live mesh; every array holds `triangles` doubles.
    unsafe {
        let mut triangles = 0usize;
        assert_eq!(
            psm_mesh_triangle_count(mesh, &mut triangles),
            psm_status::PSM_OK
        );
        let want = element_qualities(&(*mesh).inner);
        assert_eq!(want.len(), triangles);
        type Query = unsafe extern "C" fn(*const psm_mesh, *mut f64, usize) -> psm_status;
        type Field = fn(&crate::quality::ElementQuality) -> f64;
        let queries: [(Query, Field); 4] = [
            (psm_mesh_triangle_min_angles, |e| e.min_angle_deg),
            (psm_mesh_triangle_max_angles, |e| e.max_angle_deg),
            (psm_mesh_triangle_radius_ratios, |e| e.radius_ratio),
            (psm_mesh_triangle_jacobians, |e| e.jacobian),
        ];
        for (k, (query, field)) in queries.iter().enumerate() {
            let mut got = vec![f64::NAN; triangles];
            assert_eq!(query(mesh, got.as_mut_ptr(), got.len()), psm_status::PSM_OK);
            for (t, (g, w)) in got.iter().zip(&want).enumerate() {
                assert_eq!(g.to_bits(), field(w).to_bits(), "query {k}, triangle {t}");
            }
        }
        let mut jacobians = vec![0.0; triangles];
        assert_eq!(
            psm_mesh_triangle_jacobians(mesh, jacobians.as_mut_ptr(), triangles),
            psm_status::PSM_OK
        );
        for (t, j) in jacobians.iter().enumerate() {
            let q = element_quality(&(*mesh).inner, t).expect("in range");
            assert!(*j > 0.0, "triangle {t}: {j}");
            assert_eq!(j.to_bits(), (2.0 * q.area).to_bits(), "triangle {t}");
        }
        psm_mesh_free(mesh);
        psm_geometry_free(geometry);
    }
}

#[test]
fn quality_queries_refuse_null_unknown_domains_and_short_arrays_untouched() {
    use super::quality::*;
    let geometry = two_squares();
    let mesh = mesh_domains(geometry, 0, &[]).expect("two squares mesh");
    let sentinel = psm_quality_summary {
        domain: 77,
        triangles: -5,
        ..psm_quality_summary::default()
    };
    // SAFETY: a live mesh; NULL only where the refusal is tested; short arrays sized as passed.
    unsafe {
        let mut out = sentinel;
        assert_eq!(
            psm_mesh_quality_summary(ptr::null(), 0, &mut out),
            psm_status::PSM_NULL_ARGUMENT
        );
        assert!(last_error().contains("mesh"), "{}", last_error());
        assert_eq!(
            psm_mesh_quality_summary(mesh, 0, ptr::null_mut()),
            psm_status::PSM_NULL_ARGUMENT
        );
        assert!(last_error().contains("out_summary"), "{}", last_error());
        for domain in [3, -1] {
            assert_eq!(
                psm_mesh_quality_summary(mesh, domain, &mut out),
                psm_status::PSM_INVALID_INDEX
            );
            let message = last_error();
            assert!(message.contains(&format!("domain {domain} ")), "{message}");
            assert!(message.contains("1, 2"), "{message}");
            assert_eq!(out, sentinel);
        }

        let mut triangles = 0usize;
        assert_eq!(
            super::mesh::psm_mesh_triangle_count(mesh, &mut triangles),
            psm_status::PSM_OK
        );
        type Query = unsafe extern "C" fn(*const psm_mesh, *mut f64, usize) -> psm_status;
        let queries: [Query; 4] = [
            psm_mesh_triangle_min_angles,
            psm_mesh_triangle_max_angles,
            psm_mesh_triangle_radius_ratios,
            psm_mesh_triangle_jacobians,
        ];
        for query in queries {
            let mut short = vec![-3.0; triangles - 1];
            assert_eq!(
                query(mesh, short.as_mut_ptr(), short.len()),
                psm_status::PSM_BUFFER_TOO_SMALL
            );
            assert!(
                last_error().contains(&format!("needs {triangles} values")),
                "{}",
                last_error()
            );
            assert!(short.iter().all(|&v| v == -3.0));
            assert_eq!(
                query(mesh, ptr::null_mut(), triangles),
                psm_status::PSM_NULL_ARGUMENT
            );
            assert_eq!(
                query(ptr::null(), short.as_mut_ptr(), short.len()),
                psm_status::PSM_NULL_ARGUMENT
            );
        }
        psm_mesh_free(mesh);
        psm_geometry_free(geometry);
    }
}

/// Four threads query one mesh handle's per-domain meshes at once: each
/// domain is built once, and every thread reads the same coordinates.
#[test]
fn per_domain_meshes_are_built_once_when_threads_query_one_mesh() {
    use super::domains::{
        psm_mesh_domain_builds, psm_mesh_domain_node_count, psm_mesh_domain_node_xy,
    };
    let geometry = two_squares();
    let mesh = mesh_domains(geometry, 0, &[]).expect("two squares mesh");
    // The handle's address: raw pointers are not Send, the queries only read.
    let address = mesh as usize;
    let read = move || -> Vec<Vec<u64>> {
        let mesh = address as *const psm_mesh;
        [1, 2]
            .iter()
            .map(|&domain| {
                let mut n = 0usize;
                // SAFETY: a live mesh, freed only after every thread has ended;
                // the array is sized from the count.
                unsafe {
                    assert_eq!(
                        psm_mesh_domain_node_count(mesh, domain, &mut n),
                        psm_status::PSM_OK
                    );
                    let mut xy = vec![0.0; 2 * n];
                    assert_eq!(
                        psm_mesh_domain_node_xy(mesh, domain, xy.as_mut_ptr(), xy.len()),
                        psm_status::PSM_OK
                    );
                    xy.iter().map(|v| v.to_bits()).collect()
                }
            })
            .collect()
    };
    let copies: Vec<Vec<Vec<u64>>> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..4).map(|_| scope.spawn(read)).collect();
        workers
            .into_iter()
            .map(|w| w.join().expect("query thread"))
            .collect()
    });
    let mut builds = 99usize;
    // SAFETY: a live mesh and a valid out-pointer; both handles freed once.
    unsafe {
        assert_eq!(
            psm_mesh_domain_builds(mesh, &mut builds),
            psm_status::PSM_OK
        );
        psm_mesh_free(mesh);
        psm_geometry_free(geometry);
    }
    assert_eq!(builds, 2);
    assert!(copies
        .iter()
        .all(|c| c == &copies[0] && c.iter().all(|d| !d.is_empty())));
}

#[test]
fn the_csr_pattern_through_the_abi_is_the_core_one_in_the_index_base() {
    use super::fe::{
        psm_mesh_node_adjacency_count, psm_mesh_node_adjacency_csr, psm_options_get_renumber,
        psm_options_set_renumber, PSM_RENUMBER_RCM,
    };
    let geometry = two_squares();
    for base in [0, 1] {
        let mesh = mesh_domains(geometry, base, &[]).expect("two squares mesh");
        // SAFETY: a live mesh handle and arrays of the sizes passed.
        unsafe {
            let pattern = (*mesh).inner.node_adjacency();
            let mut nonzeros = 0usize;
            assert_eq!(
                psm_mesh_node_adjacency_count(mesh, &mut nonzeros),
                psm_status::PSM_OK
            );
            assert_eq!(nonzeros, pattern.columns.len());
            let rows = pattern.row_start.len();
            let mut starts = vec![-7i64; rows];
            let mut columns = vec![-7i32; nonzeros];
            // One entry short: refused, nothing written.
            assert_eq!(
                psm_mesh_node_adjacency_csr(
                    mesh,
                    starts.as_mut_ptr(),
                    rows,
                    columns.as_mut_ptr(),
                    nonzeros - 1
                ),
                psm_status::PSM_BUFFER_TOO_SMALL
            );
            assert!(starts.iter().all(|&s| s == -7) && columns.iter().all(|&c| c == -7));
            assert_eq!(
                psm_mesh_node_adjacency_csr(
                    mesh,
                    starts.as_mut_ptr(),
                    rows,
                    columns.as_mut_ptr(),
                    nonzeros
                ),
                psm_status::PSM_OK
            );
            assert_eq!(starts[0], i64::from(base));
            for (s, &r) in starts.iter().zip(&pattern.row_start) {
                assert_eq!(*s, r as i64 + i64::from(base));
            }
            for (c, &p) in columns.iter().zip(&pattern.columns) {
                assert_eq!(*c, p as i32 + base);
            }
            psm_mesh_free(mesh);
        }
    }
    let mut options: *mut psm_options = ptr::null_mut();
    // SAFETY: valid out-pointers; the handles are freed here.
    unsafe {
        assert_eq!(psm_options_new(&mut options), psm_status::PSM_OK);
        let mut value = -1;
        assert_eq!(
            psm_options_get_renumber(options, &mut value),
            psm_status::PSM_OK
        );
        assert_eq!(value, 0, "Hilbert by default");
        assert_eq!(
            psm_options_set_renumber(options, PSM_RENUMBER_RCM),
            psm_status::PSM_OK
        );
        assert_eq!(
            psm_options_get_renumber(options, &mut value),
            psm_status::PSM_OK
        );
        assert_eq!(value, PSM_RENUMBER_RCM);
        assert_eq!(
            psm_options_set_renumber(options, 3),
            psm_status::PSM_INVALID_ARGUMENT
        );
        assert!(last_error().contains("renumber = 3"), "{}", last_error());
        assert_eq!(
            psm_options_get_renumber(options, &mut value),
            psm_status::PSM_OK
        );
        assert_eq!(value, PSM_RENUMBER_RCM, "a refused value changes nothing");
        psm_options_free(options);
        psm_geometry_free(geometry);
    }
}
