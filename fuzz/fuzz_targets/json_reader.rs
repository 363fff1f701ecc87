//! Arbitrary bytes -> psmesh's JSON geometry reader, as the CLI reads a
//! file -> when it parses, a mesh with a small node budget -> a typed
//! error or a mesh that meets the invariants (`tests/fuzz_support`).
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../../tests/fuzz_support/mod.rs"]
mod fuzz_support;

fuzz_target!(|data: &[u8]| {
    if let Err(report) = fuzz_support::json_case(data) {
        panic!("{report}");
    }
});
