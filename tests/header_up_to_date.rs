//! The committed C header must be exactly what build.rs generates from src/ffi.

#[test]
fn committed_header_matches_generated_header() {
    let generated_path = concat!(env!("OUT_DIR"), "/psmesh.h");
    let committed_path = concat!(env!("CARGO_MANIFEST_DIR"), "/include/psmesh.h");
    let generated =
        std::fs::read_to_string(generated_path).expect("build.rs writes $OUT_DIR/psmesh.h");
    let committed = std::fs::read_to_string(committed_path).unwrap_or_default();
    assert!(
        generated == committed,
        "include/psmesh.h differs from the header cbindgen generates from src/ffi \
         ({generated_path}); regenerate it with\n    PSMESH_UPDATE_HEADER=1 cargo build --release\n\
         and commit it (never edit it by hand)"
    );
}

#[test]
fn header_declares_every_status_with_its_fixed_number() {
    let header = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/include/psmesh.h"));
    for (name, number) in [
        ("PSM_OK", 0),
        ("PSM_NULL_ARGUMENT", 1),
        ("PSM_INVALID_INDEX", 2),
        ("PSM_INVALID_GEOMETRY", 3),
        ("PSM_BUFFER_TOO_SMALL", 4),
        ("PSM_IO", 5),
        ("PSM_LIMIT_REACHED", 6),
        ("PSM_INTERNAL", 7),
        ("PSM_INVALID_ARGUMENT", 8),
        ("PSM_PARSE", 9),
    ] {
        // The last enumerator has no comma (C89 and C++98 forbid a trailing one).
        let line = format!("  {name} = {number}");
        assert!(
            header.contains(&format!("{line},\n")) || header.contains(&format!("{line}\n}}")),
            "{name} = {number} missing from include/psmesh.h"
        );
    }
}

/// The Fortran module binds every function of the C header, so the two never drift apart.
#[test]
fn every_header_function_has_a_fortran_interface() {
    let header = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/include/psmesh.h"));
    let module = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/fortran/psmesh.f90"));
    let code = without_comments(header);
    let functions: Vec<&str> = code
        .lines()
        .filter_map(|line| {
            let before_arguments = &line[..line.find('(')?];
            let name = before_arguments.rsplit([' ', '*']).next()?;
            name.starts_with("psm_").then_some(name)
        })
        .collect();
    assert!(functions.len() >= 30, "header functions: {functions:?}");
    for name in functions {
        assert!(
            module.contains(&format!("bind(C, name=\"{name}\")")),
            "fortran/psmesh.f90 has no bind(C) interface for {name}"
        );
    }
}

/// C source with every `/* ... */` comment removed (the header's docs mention
/// function names too).
fn without_comments(source: &str) -> String {
    let mut code = String::with_capacity(source.len());
    let mut rest = source;
    while let Some(start) = rest.find("/*") {
        code.push_str(&rest[..start]);
        let end = rest[start..].find("*/").expect("closed comment") + start + 2;
        rest = &rest[end..];
    }
    code.push_str(rest);
    code
}
