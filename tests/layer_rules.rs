//! The layer rules of ARCHITECTURE.md, checked on the source: the module
//! table is read from ARCHITECTURE.md itself, every file of `src/` is read,
//! and every `crate::<module>` path and every use of a dependency crate must
//! be allowed by the row of the module the file belongs to. The table must
//! also be a layering: each module may use only modules on rows above it,
//! so the module graph has no circle.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Dependency crates whose use the table governs.
const CRATES: &[&str] = &[
    "robust",
    "glam",
    "serde",
    "serde_json",
    "thiserror",
    "libc",
    "clap",
    "base64",
    "tempfile",
    "roxmltree",
    "indicatif",
    "signal_hook",
];

/// Root re-exports free to every module (sentinels shared by the table and
/// the output arrays; see ARCHITECTURE.md).
const FREE_ROOT_ITEMS: &[&str] = &["NO_NEIGHBOR", "NO_VERTEX"];

struct Row {
    module: String,
    allowed: Vec<String>,
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The rows of the module table, top to bottom.
fn table() -> Vec<Row> {
    let text = std::fs::read_to_string(root().join("ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    let start = text
        .find("| module | may use | rule |")
        .expect("the module table in ARCHITECTURE.md");
    let mut rows: Vec<Row> = Vec::new();
    for line in text[start..].lines().skip(2) {
        if !line.starts_with('|') {
            break;
        }
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        let module = cells[1].trim_matches('`').to_owned();
        let mut allowed: Vec<String> = cells[2]
            .split(',')
            .map(|c| c.trim().trim_matches('`').to_owned())
            .filter(|c| !c.is_empty())
            .collect();
        if allowed.first().is_some_and(|c| c == "all of the above") {
            allowed.remove(0);
            allowed.extend(rows.iter().map(|r| r.module.clone()));
        }
        rows.push(Row { module, allowed });
    }
    rows
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("readable src").flatten() {
        let path = entry.path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The module a file of `src/` belongs to (None for the crate root and the
/// command-line program, which uses the public API as any crate does).
fn module_of(path: &Path) -> Option<String> {
    let relative = path.strip_prefix(root().join("src")).ok()?;
    let first = relative.components().next()?.as_os_str().to_str()?;
    match first {
        "lib.rs" | "bin" => None,
        name => Some(name.trim_end_matches(".rs").to_owned()),
    }
}

/// Maps the crate root's re-exported names to the module they come from.
fn root_reexports() -> BTreeMap<String, String> {
    let lib = std::fs::read_to_string(root().join("src/lib.rs")).expect("src/lib.rs");
    let mut map = BTreeMap::new();
    // Statements, so that a re-export spread over several lines reads as one.
    for statement in lib.split(';') {
        let statement = statement.trim();
        let Some(rest) = statement.strip_prefix("pub use ") else {
            continue;
        };
        let Some((module, names)) = rest.split_once("::") else {
            continue;
        };
        for name in names.trim_matches(|c| c == '{' || c == '}').split(',') {
            let name = name.trim();
            if !name.is_empty() {
                map.insert(name.to_owned(), module.trim().to_owned());
            }
        }
    }
    map
}

/// Every module and crate a source text refers to, with the line, comments
/// (doc links included) left out. A module's unit tests (`#[cfg(test)]`
/// followed by `mod ...`, at the end of a file by the house style) may use
/// anything and are not read.
fn references(source: &str, reexports: &BTreeMap<String, String>) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    let lines: Vec<&str> = source.lines().collect();
    for (number, line) in lines.iter().enumerate() {
        if line.trim() == "#[cfg(test)]"
            && lines[number + 1..]
                .iter()
                .find(|l| !l.trim().is_empty())
                .is_some_and(|l| l.trim_start().starts_with("mod "))
        {
            break;
        }
        let code = line.split("//").next().unwrap_or_default();
        let words: Vec<&str> = code
            .split(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':' || c == '$'))
            .collect();
        for word in words {
            let word = word.trim_start_matches('$');
            if let Some(rest) = word.strip_prefix("crate::") {
                let first = rest.split("::").next().unwrap_or_default();
                if FREE_ROOT_ITEMS.contains(&first) {
                    continue;
                }
                let module = reexports.get(first).cloned().unwrap_or(first.to_owned());
                found.push((number + 1, module));
                continue;
            }
            let first = word.split("::").next().unwrap_or_default();
            if word.contains("::") && CRATES.contains(&first) {
                found.push((number + 1, first.to_owned()));
            }
        }
        // `use glam::DVec2;` and `use serde::Deserialize;` are caught above;
        // a bare `use robust;` would not be, and is not written here.
    }
    found
}

#[test]
fn the_module_table_is_a_layering() {
    let rows = table();
    assert!(rows.len() >= 10, "read only {} rows", rows.len());
    for (i, row) in rows.iter().enumerate() {
        for used in &row.allowed {
            if CRATES.contains(&used.as_str()) || used == "the public API" {
                continue;
            }
            let position = rows.iter().position(|r| &r.module == used);
            assert!(
                position.is_some_and(|p| p < i),
                "ARCHITECTURE.md: `{}` may use `{used}`, which is not a module on a row above it",
                row.module
            );
        }
    }
}

#[test]
fn every_import_is_allowed_by_the_module_table() {
    let rows = table();
    let reexports = root_reexports();
    let mut files = Vec::new();
    rust_files(&root().join("src"), &mut files);
    files.sort();
    let mut checked = 0;
    let mut broken = Vec::new();
    for path in &files {
        let Some(module) = module_of(path) else {
            continue;
        };
        if path.file_name().is_some_and(|n| n == "tests.rs") {
            continue; // a module's unit tests, kept in their own file
        }
        let row = rows.iter().find(|r| r.module == module).unwrap_or_else(|| {
            panic!(
                "{}: module `{module}` has no row in ARCHITECTURE.md",
                path.display()
            )
        });
        let source = std::fs::read_to_string(path).expect("readable source");
        for (line, used) in references(&source, &reexports) {
            checked += 1;
            if used != module && !row.allowed.contains(&used) {
                broken.push(format!(
                    "{}:{line}: `{module}` uses `{used}`, which its row does not allow",
                    path.display()
                ));
            }
        }
    }
    assert!(checked > 50, "only {checked} references found");
    assert!(broken.is_empty(), "{}", broken.join("\n"));
}

#[test]
fn the_reference_reader_sees_what_it_must() {
    let reexports = root_reexports();
    assert_eq!(
        reexports.get("MeshError").map(String::as_str),
        Some("error")
    );
    let found = references(
        "use crate::mesher::Options;\n// crate::ffi in a comment\nlet p = glam::DVec2::ZERO;\nlet e: crate::MeshError;\nlet n = crate::NO_NEIGHBOR;\n#[cfg(test)]\n\nmod tests {\n use crate::ffi;\n}",
        &reexports,
    );
    assert_eq!(
        found,
        vec![
            (1, "mesher".to_owned()),
            (3, "glam".to_owned()),
            (4, "error".to_owned())
        ]
    );
}
