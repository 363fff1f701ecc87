//! The rules of src/ffi that the compiler cannot check, checked on its source:
//! every `extern "C"` function runs its body inside `ffi_boundary!` under its
//! own name, and the NULL check of a status-returning function lists every
//! pointer argument except the ones documented as optional.

use std::path::Path;

/// Pointer arguments that may be NULL by contract (each says so in its doc).
const OPTIONAL_POINTERS: &[(&str, &str)] = &[
    ("psm_geometry_add_ring", "curved"),
    ("psm_mesh_write", "options"),
    ("psm_options_set_domains", "ids"),
    ("psm_write_options_set_layers", "botm"),
    ("psm_write_options_set_active_domains", "ids"),
    ("psm_geometry_set_spacing_function", "user"),
    ("psm_write_options_set_domain_layers", "botm"),
];

struct ExternFn {
    name: String,
    pointer_args: Vec<String>,
    body: String,
}

fn extern_functions(source: &str) -> Vec<ExternFn> {
    let mut found = Vec::new();
    let mut rest = source;
    while let Some(at) = rest.find("extern \"C\" fn ") {
        let after = &rest[at + "extern \"C\" fn ".len()..];
        let name_end = after.find('(').expect("fn name followed by arguments");
        let name = after[..name_end].trim().to_owned();
        // Arguments: up to the parenthesis that closes the list.
        let mut depth = 0usize;
        let mut args_end = name_end;
        for (i, c) in after[name_end..].char_indices() {
            match c {
                '(' => depth += 1,
                ')' => {
                    depth -= 1;
                    if depth == 0 {
                        args_end = name_end + i;
                        break;
                    }
                }
                _ => {}
            }
        }
        let pointer_args = after[name_end + 1..args_end]
            .split(',')
            .filter_map(|arg| {
                let (arg_name, ty) = arg.split_once(':')?;
                (ty.contains("*const") || ty.contains("*mut")).then(|| arg_name.trim().to_owned())
            })
            .collect();
        // Body: up to the next function (good enough for this flat module style).
        let body_start = args_end;
        let body_end = after[body_start..]
            .find("\n}\n")
            .map_or(after.len(), |e| body_start + e);
        found.push(ExternFn {
            name,
            pointer_args,
            // Whitespace dropped, so rustfmt's line breaks do not matter.
            body: after[body_start..body_end]
                .chars()
                .filter(|c| !c.is_whitespace())
                .collect(),
        });
        rest = &after[body_end..];
    }
    found
}

#[test]
fn every_extern_fn_runs_inside_the_boundary_and_null_checks_every_pointer() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/ffi");
    let mut checked = 0;
    for entry in std::fs::read_dir(&dir).expect("src/ffi").flatten() {
        let path = entry.path();
        let source = std::fs::read_to_string(&path).expect("readable source");
        for function in extern_functions(&source) {
            let name = &function.name;
            let status_form = format!("ffi_boundary!(\"{name}\",[");
            let value_form = format!("ffi_boundary!(\"{name}\",value=");
            if let Some(at) = function.body.find(&status_form) {
                let list_start = at + status_form.len();
                let list_end = list_start + function.body[list_start..].find(']').expect("]");
                let listed: Vec<&str> = function.body[list_start..list_end]
                    .split(',')
                    .map(str::trim)
                    .filter(|s| !s.is_empty())
                    .collect();
                for arg in &function.pointer_args {
                    let optional = OPTIONAL_POINTERS.contains(&(name.as_str(), arg.as_str()));
                    assert!(
                        optional || listed.contains(&arg.as_str()),
                        "{}: {name} does not NULL-check its pointer argument `{arg}`",
                        path.display()
                    );
                }
            } else {
                assert!(
                    function.body.contains(&value_form),
                    "{}: {name} does not run inside ffi_boundary!(\"{name}\", ...)",
                    path.display()
                );
                // The value form checks nothing: only _free (NULL is a no-op)
                // and argument-free functions may use it.
                assert!(
                    name.ends_with("_free") || function.pointer_args.is_empty(),
                    "{}: {name} takes pointers but skips the NULL checks",
                    path.display()
                );
            }
            checked += 1;
        }
    }
    assert!(checked >= 30, "only {checked} extern \"C\" functions found");
}
