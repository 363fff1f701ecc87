//! Structured input (the `arbitrary` crate) -> random polygons with holes,
//! neighbouring domains, wells and rivers on a small integer grid, built
//! through the public builder API -> a mesh with a small node budget -> a
//! typed error or a mesh that meets the invariants (`tests/fuzz_support`).
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../../tests/fuzz_support/mod.rs"]
mod fuzz_support;

fuzz_target!(|data: &[u8]| {
    let case = fuzz_support::PolygonCase::from_bytes(data);
    if let Err(report) = case.run() {
        panic!(
            "{report}\noptions: {:?}\ngeometry:\n{}",
            case.options,
            fuzz_support::geometry_json(&case.geometry)
        );
    }
});
