//! The panic boundary shared by every `extern "C"` function: status codes, the
//! thread-local last error, NULL checks and `catch_unwind`.

use std::cell::{Cell, RefCell};
use std::ffi::CString;
use std::panic::{self, AssertUnwindSafe};
use std::sync::Once;

use crate::error::MeshError;
use crate::geometry::{GeometryError, GeometryErrorKind};

/// The result of every fallible psmesh C function.
///
/// The numbers are part of the ABI: they are never reused or renumbered, and
/// new codes are only ever added at the end.
#[repr(C)]
#[allow(non_camel_case_types)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum psm_status {
    /// Success: the outputs have been written.
    PSM_OK = 0,
    /// A required pointer argument (handle, array or out-parameter) was NULL.
    PSM_NULL_ARGUMENT = 1,
    /// A point index (or domain id) refers to nothing: negative, out of range or unknown.
    PSM_INVALID_INDEX = 2,
    /// The geometry breaks a rule of the format (crossing rings, bad spacing, ...).
    PSM_INVALID_GEOMETRY = 3,
    /// A caller array is smaller than the data to copy; nothing was written.
    PSM_BUFFER_TOO_SMALL = 4,
    /// A file could not be read.
    PSM_IO = 5,
    /// A work budget ran out before a stage could finish.
    PSM_LIMIT_REACHED = 6,
    /// A bug in psmesh (a broken invariant or a caught panic); please report it.
    PSM_INTERNAL = 7,
    /// A plain argument (an option value, a count, an index base) is out of range.
    PSM_INVALID_ARGUMENT = 8,
    /// A geometry file is not valid `psmesh-geometry` JSON.
    PSM_PARSE = 9,
}

impl psm_status {
    /// Every status, in numeric order.
    pub const ALL: [psm_status; 10] = [
        psm_status::PSM_OK,
        psm_status::PSM_NULL_ARGUMENT,
        psm_status::PSM_INVALID_INDEX,
        psm_status::PSM_INVALID_GEOMETRY,
        psm_status::PSM_BUFFER_TOO_SMALL,
        psm_status::PSM_IO,
        psm_status::PSM_LIMIT_REACHED,
        psm_status::PSM_INTERNAL,
        psm_status::PSM_INVALID_ARGUMENT,
        psm_status::PSM_PARSE,
    ];

    /// The status with this number, if there is one.
    pub fn from_code(code: i64) -> Option<psm_status> {
        Self::ALL.iter().copied().find(|s| *s as i64 == code)
    }

    /// A short static description, NUL-terminated for C.
    pub(crate) fn message_nul(self) -> &'static str {
        match self {
            psm_status::PSM_OK => "ok\0",
            psm_status::PSM_NULL_ARGUMENT => "a required pointer argument is NULL\0",
            psm_status::PSM_INVALID_INDEX => "an index refers to nothing\0",
            psm_status::PSM_INVALID_GEOMETRY => "the geometry breaks a rule\0",
            psm_status::PSM_BUFFER_TOO_SMALL => "the output array is too small\0",
            psm_status::PSM_IO => "a file could not be read\0",
            psm_status::PSM_LIMIT_REACHED => "a work limit was reached\0",
            psm_status::PSM_INTERNAL => "internal error in psmesh\0",
            psm_status::PSM_INVALID_ARGUMENT => "an argument is out of range\0",
            psm_status::PSM_PARSE => "the geometry file could not be parsed\0",
        }
    }
}

/// Why a C call failed: the status to return and the text for
/// `psm_last_error_message`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Failure {
    pub(crate) status: psm_status,
    pub(crate) message: String,
}

impl Failure {
    pub(crate) fn new(status: psm_status, message: impl Into<String>) -> Self {
        Self {
            status,
            message: message.into(),
        }
    }
}

/// The status of a geometry error, from its broad class.
pub(crate) fn geometry_status(error: &GeometryError) -> psm_status {
    match error.kind() {
        GeometryErrorKind::InvalidIndex => psm_status::PSM_INVALID_INDEX,
        GeometryErrorKind::InvalidGeometry => psm_status::PSM_INVALID_GEOMETRY,
        GeometryErrorKind::Io => psm_status::PSM_IO,
        GeometryErrorKind::Parse => psm_status::PSM_PARSE,
    }
}

impl From<GeometryError> for Failure {
    fn from(error: GeometryError) -> Self {
        Failure::new(geometry_status(&error), error.to_string())
    }
}

impl From<MeshError> for Failure {
    fn from(error: MeshError) -> Self {
        let status = match &error {
            MeshError::Geometry(geometry) => geometry_status(geometry),
            MeshError::InvalidOption { .. } => psm_status::PSM_INVALID_ARGUMENT,
            // Features closer than floating point can separate: a property of the input.
            MeshError::CoincidentNodes { .. } => psm_status::PSM_INVALID_GEOMETRY,
            MeshError::InvalidSpacingFunction { .. } => psm_status::PSM_INVALID_GEOMETRY,
            MeshError::LimitReached { .. } => psm_status::PSM_LIMIT_REACHED,
            MeshError::Internal { .. } => psm_status::PSM_INTERNAL,
        };
        Failure::new(status, error.to_string())
    }
}

thread_local! {
    /// Text of the last failure on this thread (what `psm_last_error_message` returns).
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
    /// How many psmesh boundaries this thread is inside (the panic hook stays quiet then).
    static BOUNDARY_DEPTH: Cell<u32> = const { Cell::new(0) };
    /// Message and place of the last panic caught on this thread.
    static PANIC_TEXT: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// Stores `text` as this thread's last error (interior NULs become '?').
pub(crate) fn set_last_error(text: &str) {
    let clean = CString::new(text.replace('\0', "?")).unwrap_or_default();
    let _ = LAST_ERROR.try_with(|slot| *slot.borrow_mut() = clean);
}

/// Pointer to this thread's last error text; valid until the next failing
/// psmesh call on this thread.
pub(crate) fn last_error_ptr() -> *const std::ffi::c_char {
    LAST_ERROR
        .try_with(|slot| slot.borrow().as_ptr())
        .unwrap_or(c"".as_ptr())
}

fn record(function: &str, failure: Failure) -> psm_status {
    set_last_error(&format!("{function}: {}", failure.message));
    failure.status
}

/// The library never prints: while a thread is inside a psmesh boundary the
/// panic message is kept for `psm_last_error_message` instead of going to
/// stderr. Panics anywhere else still reach the hook that was there before.
fn install_quiet_panic_hook() {
    static INSTALL: Once = Once::new();
    INSTALL.call_once(|| {
        let previous = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            let inside = BOUNDARY_DEPTH.try_with(Cell::get).unwrap_or(0) > 0;
            if !inside {
                previous(info);
                return;
            }
            let payload = payload_text(info.payload());
            let text = match info.location() {
                Some(place) => format!("{payload} (at {}:{})", place.file(), place.line()),
                None => payload,
            };
            let _ = PANIC_TEXT.try_with(|slot| *slot.borrow_mut() = Some(text));
        }));
    });
}

fn payload_text(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(text) = payload.downcast_ref::<&str>() {
        (*text).to_owned()
    } else if let Some(text) = payload.downcast_ref::<String>() {
        text.clone()
    } else {
        "panic with a non-text payload".to_owned()
    }
}

/// Runs `body` with panics caught; `Err(text)` when it panicked.
fn catch<T>(body: impl FnOnce() -> T) -> Result<T, String> {
    install_quiet_panic_hook();
    let _ = BOUNDARY_DEPTH.try_with(|depth| depth.set(depth.get() + 1));
    let outcome = panic::catch_unwind(AssertUnwindSafe(body));
    let _ = BOUNDARY_DEPTH.try_with(|depth| depth.set(depth.get().saturating_sub(1)));
    outcome.map_err(|payload| {
        let hooked = PANIC_TEXT
            .try_with(|slot| slot.borrow_mut().take())
            .ok()
            .flatten();
        let fallback = payload_text(payload.as_ref());
        // Dropping a panic payload can itself panic; keep that from unwinding into C.
        let _ = panic::catch_unwind(AssertUnwindSafe(move || drop(payload)));
        hooked.unwrap_or(fallback)
    })
}

/// The boundary of a status-returning function: NULL checks, then `body`
/// with panics caught. Used through [`ffi_boundary!`].
pub(crate) fn run_status(
    function: &'static str,
    pointers: &[(&'static str, bool)],
    body: impl FnOnce() -> Result<(), Failure>,
) -> psm_status {
    if let Some((name, _)) = pointers.iter().find(|(_, null)| *null) {
        return record(
            function,
            Failure::new(
                psm_status::PSM_NULL_ARGUMENT,
                format!("argument `{name}` is NULL"),
            ),
        );
    }
    match catch(body) {
        Ok(Ok(())) => psm_status::PSM_OK,
        Ok(Err(failure)) => record(function, failure),
        Err(panic_text) => record(
            function,
            Failure::new(
                psm_status::PSM_INTERNAL,
                format!("internal error (panic caught at the C boundary): {panic_text}"),
            ),
        ),
    }
}

/// The boundary of a function that returns a value instead of a status
/// (version strings, `_free`): `fallback` is returned if `body` panics.
pub(crate) fn run_value<T>(function: &'static str, fallback: T, body: impl FnOnce() -> T) -> T {
    match catch(body) {
        Ok(value) => value,
        Err(panic_text) => {
            record(
                function,
                Failure::new(
                    psm_status::PSM_INTERNAL,
                    format!("internal error (panic caught at the C boundary): {panic_text}"),
                ),
            );
            fallback
        }
    }
}

/// Whether an argument is a NULL pointer; plain values never are.
pub(crate) trait IsNull {
    /// True for a NULL pointer.
    fn is_null_pointer(&self) -> bool;
}

impl<T> IsNull for *const T {
    fn is_null_pointer(&self) -> bool {
        self.is_null()
    }
}

impl<T> IsNull for *mut T {
    fn is_null_pointer(&self) -> bool {
        self.is_null()
    }
}

/// The one macro around the body of every `extern "C"` function.
///
/// - `ffi_boundary!("psm_f", [a, b], { ... })`: a status-returning function.
///   Each listed pointer is checked for NULL first (`PSM_NULL_ARGUMENT`
///   naming it); the body returns `Result<(), Failure>` and must write its
///   outputs only as its last step; a panic becomes `PSM_INTERNAL`.
/// - `ffi_boundary!("psm_f", value = fallback, { ... })`: a function that
///   returns a value; a panic returns `fallback` and sets the last error.
///
/// It wraps the body rather than the whole function so that cbindgen, which
/// does not expand macros, still sees every signature and doc comment.
macro_rules! ffi_boundary {
    ($function:literal, value = $fallback:expr, $body:block) => {
        $crate::ffi::boundary::run_value($function, $fallback, || $body)
    };
    ($function:literal, [$($pointer:ident),* $(,)?], $body:block) => {
        $crate::ffi::boundary::run_status(
            $function,
            &[$((
                stringify!($pointer),
                $crate::ffi::boundary::IsNull::is_null_pointer(&$pointer),
            )),*],
            || $body,
        )
    };
}
pub(crate) use ffi_boundary;

/// Checks that a C count fits the Rust side's `u32` indices.
pub(crate) fn index_from_c(value: i32, what: &str) -> Result<u32, Failure> {
    u32::try_from(value).map_err(|_| {
        Failure::new(
            psm_status::PSM_INVALID_INDEX,
            format!("{what} is {value}, a negative index"),
        )
    })
}
