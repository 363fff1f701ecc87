//! One shape for the report: the C struct `psm_report` (include/psmesh.h)
//! carries exactly the fields of the Rust [`psmesh::Report`] as its `serde`
//! serialisation names them (counts by name, stage times as `time_<stage>`),
//! plus the documented padding field `reserved`; the Fortran type
//! `psm_report_t` (fortran/psmesh.f90) has the C struct's fields in the C
//! struct's order, as `bind(C)` requires.

use std::path::Path;

/// Field names of the Rust report as C names them, sorted.
fn rust_fields() -> Vec<String> {
    let value = serde_json::to_value(psmesh::Report::default()).expect("Report serialises");
    let object = value.as_object().expect("Report is a JSON object");
    let mut fields = Vec::new();
    for (key, value) in object {
        match value.as_object() {
            Some(times) if key == "seconds_stages" => {
                fields.extend(times.keys().map(|stage| format!("time_{stage}")))
            }
            _ => fields.push(key.clone()),
        }
    }
    fields.sort();
    fields
}

fn read(relative: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(relative))
        .unwrap_or_else(|e| panic!("{relative}: {e}"))
}

/// Drops `/* ... */` and `// ...` comments.
fn strip_c_comments(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while !rest.is_empty() {
        if let Some(after) = rest.strip_prefix("/*") {
            rest = after.find("*/").map_or("", |end| &after[end + 2..]);
        } else if let Some(after) = rest.strip_prefix("//") {
            rest = after.find('\n').map_or("", |end| &after[end..]);
        } else {
            let c = rest.chars().next().unwrap_or_default();
            out.push(c);
            rest = &rest[c.len_utf8()..];
        }
    }
    out
}

/// Field names of `typedef struct psm_report { ... } psm_report;`.
fn c_fields() -> Vec<String> {
    let header = strip_c_comments(&read("include/psmesh.h"));
    let start = header
        .find("typedef struct psm_report {")
        .expect("psm_report in the header");
    let body = &header[start..];
    let body = &body[body.find('{').unwrap() + 1..body.find('}').unwrap()];
    body.split(';')
        .filter_map(|declaration| declaration.split_whitespace().last())
        .map(str::to_owned)
        .collect()
}

/// Component names of `type, bind(C), public :: psm_report_t`.
fn fortran_fields() -> Vec<String> {
    let module = read("fortran/psmesh.f90");
    let start = module
        .find(":: psm_report_t")
        .expect("psm_report_t in the Fortran module");
    let body = &module[start..];
    let body = &body[..body.find("end type").expect("end type")];
    body.lines()
        .skip(1)
        .map(|line| line.split('!').next().unwrap_or_default())
        .filter_map(|line| line.split_once("::"))
        .map(|(_, name)| name.trim().to_lowercase())
        .collect()
}

#[test]
fn c_struct_has_the_rust_report_fields() {
    let rust = rust_fields();
    let mut c: Vec<String> = c_fields().into_iter().filter(|f| f != "reserved").collect();
    c.sort();
    assert_eq!(
        c, rust,
        "psm_report fields (left) differ from Report's (right)"
    );
}

#[test]
fn fortran_type_matches_the_c_struct() {
    let c = c_fields();
    assert!(c.len() > 10, "parsed only {c:?}");
    assert_eq!(
        fortran_fields(),
        c,
        "psm_report_t components (left) differ from psm_report's fields (right)"
    );
}
