//! Version, status texts and the thread-local last error.

use std::ffi::{c_char, CStr};

use super::boundary::{ffi_boundary, last_error_ptr, psm_status, set_last_error};

/// The ABI version returned by `psm_abi_version`: raised whenever a function,
/// struct or status of this header changes meaning or layout.
pub const PSM_ABI_VERSION: i32 = 3;

const VERSION_NUL: &str = concat!(env!("CARGO_PKG_VERSION"), "\0");

/// The psmesh library version, e.g. "0.1.0": a static NUL-terminated string
/// owned by the library (never free it).
#[no_mangle]
pub extern "C" fn psm_version() -> *const c_char {
    ffi_boundary!("psm_version", value = c"".as_ptr(), {
        VERSION_NUL.as_ptr().cast()
    })
}

/// The ABI version of the library (`PSM_ABI_VERSION` of the header it was
/// built with); a program can compare it with the header's at start-up.
#[no_mangle]
pub extern "C" fn psm_abi_version() -> i32 {
    ffi_boundary!("psm_abi_version", value = PSM_ABI_VERSION, {
        PSM_ABI_VERSION
    })
}

/// A short description of a status code, e.g. "the output array is too
/// small": a static NUL-terminated string owned by the library (never free
/// it). A number that is no `psm_status` gives "unknown status".
#[no_mangle]
pub extern "C" fn psm_status_message(status: i32) -> *const c_char {
    ffi_boundary!("psm_status_message", value = c"".as_ptr(), {
        match psm_status::from_code(i64::from(status)) {
            Some(known) => known.message_nul().as_ptr().cast(),
            None => c"unknown status".as_ptr(),
        }
    })
}

/// The details of the last failure on the calling thread: the function, the
/// rule broken and its place (domain, ring, point, edge), e.g.
/// "psm_geometry_add_ring: domain 1, ring 0: point at position 2 is -1, a
/// negative index". Empty before any failure; successful calls do not clear
/// it. The NUL-terminated text is owned by the library and stays valid until
/// the next failing psmesh call (or `psm_set_last_error_message`) on this
/// thread (copy it to keep it; never free it).
#[no_mangle]
pub extern "C" fn psm_last_error_message() -> *const c_char {
    ffi_boundary!("psm_last_error_message", value = c"".as_ptr(), {
        last_error_ptr()
    })
}

/// Stores `message` (a NUL-terminated string, copied; invalid UTF-8 becomes
/// U+FFFD) as the calling thread's last error, so that a binding which finds
/// an error itself before calling psmesh (the Fortran module's size checks,
/// for one) reports it through `psm_last_error_message` like the library's
/// own failures, per thread and in order. By convention the text starts with
/// the name of the function that failed, e.g. "psm_add_points: ...".
///
/// Returns `PSM_OK`, or `PSM_NULL_ARGUMENT` (and the last error says so)
/// for a NULL `message`.
///
/// # Safety
/// `message` must be NULL or a NUL-terminated string.
#[no_mangle]
pub unsafe extern "C" fn psm_set_last_error_message(message: *const c_char) -> psm_status {
    ffi_boundary!("psm_set_last_error_message", [message], {
        // SAFETY: checked non-NULL; the caller guarantees NUL termination.
        let text = unsafe { CStr::from_ptr(message) }.to_string_lossy();
        set_last_error(&text);
        Ok(())
    })
}
