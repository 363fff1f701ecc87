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
            psm_options_set_method(handle, 1),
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
    // 15 int64 counts, 2 int32, 7 doubles: the C and Fortran drivers check the same size.
    assert_eq!(std::mem::size_of::<psm_report>(), 15 * 8 + 2 * 4 + 7 * 8);
    assert_eq!(std::mem::align_of::<psm_report>(), 8);
}
