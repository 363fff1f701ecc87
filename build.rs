//! Generates the C header from src/ffi with cbindgen.
//!
//! The header is always written to `$OUT_DIR/psmesh.h` (the test
//! `tests/header_up_to_date.rs` compares it with the committed
//! `include/psmesh.h`); only with `PSMESH_UPDATE_HEADER=1` is the committed
//! copy rewritten, so an ordinary build never touches the source tree.
//!
//! The header must compile as C89 and C++98 with `-pedantic -Werror` (see
//! `tests/header_dialects.rs`). cbindgen gets there through cbindgen.toml
//! (C-style comments) except for two spots it always writes in C99 form: the
//! comma after the last enumerator and the `//` labels of the `extern "C"`
//! guards. [`strict_c89`] rewrites exactly those two.

use std::env;
use std::path::PathBuf;

fn main() {
    let manifest_dir =
        PathBuf::from(env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    let out_dir = PathBuf::from(env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    let ffi_dir = manifest_dir.join("src/ffi");
    let config_path = manifest_dir.join("cbindgen.toml");

    // Only the C ABI feeds the header: keep ordinary builds from rerunning this.
    println!("cargo:rerun-if-changed=src/ffi");
    println!("cargo:rerun-if-changed=cbindgen.toml");
    println!("cargo:rerun-if-env-changed=PSMESH_UPDATE_HEADER");

    // The driver tests build C with the `cc` crate outside a build script,
    // where TARGET and HOST are not set: hand them over.
    for name in ["TARGET", "HOST"] {
        if let Ok(value) = env::var(name) {
            println!("cargo:rustc-env=PSMESH_BUILD_{name}={value}");
        }
    }

    let config =
        cbindgen::Config::from_file(&config_path).expect("cbindgen.toml is readable and valid");
    let bindings = cbindgen::Builder::new()
        .with_config(config)
        .with_src(ffi_dir.join("mod.rs"))
        .generate()
        .expect("cbindgen could not generate psmesh.h from src/ffi");
    let mut generated = Vec::new();
    bindings.write(&mut generated);
    let header = strict_c89(&String::from_utf8(generated).expect("cbindgen writes UTF-8"));
    write_if_changed(&out_dir.join("psmesh.h"), &header);
    if env::var("PSMESH_UPDATE_HEADER").as_deref() == Ok("1") {
        write_if_changed(&manifest_dir.join("include/psmesh.h"), &header);
    }
}

/// cbindgen's output with the C99-only spots made C89 (and C++98) clean:
/// no comma after the last enumerator (`-pedantic` warns on it in C89 and
/// C++98) and no `//` label after code (`#endif  // __cplusplus`,
/// `}  // extern "C"`). Documentation comments are left alone.
fn strict_c89(header: &str) -> String {
    let lines: Vec<&str> = header.lines().collect();
    let mut out = String::with_capacity(header.len());
    for (i, line) in lines.iter().enumerate() {
        let next_closes_enum = lines[i + 1..]
            .iter()
            .find(|next| !next.trim().is_empty())
            .is_some_and(|next| next.trim_start().starts_with('}'));
        let in_comment = line.trim_start().starts_with('*') || line.trim_start().starts_with("/*");
        let line = match line.split_once("//") {
            Some((code, label)) if !in_comment => format!("{code}/* {} */", label.trim()),
            _ if next_closes_enum && line.ends_with(',') => line[..line.len() - 1].to_owned(),
            _ => (*line).to_owned(),
        };
        out.push_str(&line);
        out.push('\n');
    }
    out
}

/// Writes `text` to `path` unless it is already there (keeps timestamps, so
/// nothing rebuilds for an unchanged header).
fn write_if_changed(path: &std::path::Path, text: &str) {
    if std::fs::read_to_string(path).ok().as_deref() != Some(text) {
        std::fs::write(path, text)
            .unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
    }
}
