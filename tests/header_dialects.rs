//! include/psmesh.h compiles cleanly in the dialects C and C++ programs are
//! still written in: C89 and C++98 with `-pedantic -Werror` (gcc, g++), and
//! C99 with every clang warning turned on (`-Weverything -Werror`).
//!
//! Each test compiles c_tests/header_dialects.c, which uses every kind of item
//! the header declares, to an object file. A missing compiler fails the test
//! (never skips it); ./run-tests.sh installs gcc, g++ and clang with apt-get
//! when running as root.

use std::path::{Path, PathBuf};
use std::process::Command;

const MANIFEST_DIR: &str = env!("CARGO_MANIFEST_DIR");

/// clang -Weverything warnings psmesh.h is allowed to trigger, each with the
/// reason. None today: clang 14 (the Debian 12 package run-tests.sh
/// installs) reports nothing for the header. A newer clang that adds a
/// warning the header cannot avoid goes here, with its reason.
const CLANG_ALLOWED_WARNINGS: &[(&str, &str)] = &[];

fn source() -> PathBuf {
    Path::new(MANIFEST_DIR).join("c_tests/header_dialects.c")
}

/// Compiles the check file with `compiler` and `flags`; fails with the
/// compiler's output on any diagnostic, and when the compiler is missing.
fn compile(compiler: &str, flags: &[&str], name: &str) {
    let version = Command::new(compiler).arg("--version").output();
    assert!(
        version.is_ok_and(|o| o.status.success()),
        "`{compiler}` is missing: install it (./run-tests.sh does, with apt-get as root); \
         the header dialect checks are never skipped"
    );
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("header-{name}.o"));
    let output = Command::new(compiler)
        .args(flags)
        .arg(format!("-I{MANIFEST_DIR}/include"))
        .arg("-c")
        .arg(source())
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {compiler}: {e}"));
    let diagnostics = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success() && diagnostics.trim().is_empty(),
        "{compiler} {} rejects include/psmesh.h:\n{diagnostics}",
        flags.join(" ")
    );
    assert!(out.exists(), "{} was not written", out.display());
}

#[test]
fn header_compiles_as_c89_pedantic() {
    compile(
        "gcc",
        &["-std=c89", "-pedantic", "-Werror", "-Wall", "-Wextra"],
        "c89",
    );
}

#[test]
fn header_compiles_as_cxx98_pedantic() {
    compile(
        "g++",
        &[
            "-x",
            "c++",
            "-std=c++98",
            "-pedantic",
            "-Werror",
            "-Wall",
            "-Wextra",
        ],
        "cxx98",
    );
}

#[test]
fn header_compiles_under_clang_weverything() {
    let mut flags = vec!["-std=c99", "-Weverything", "-Werror"];
    let allowed: Vec<String> = CLANG_ALLOWED_WARNINGS
        .iter()
        .map(|(warning, _why)| format!("-Wno-{warning}"))
        .collect();
    flags.extend(allowed.iter().map(String::as_str));
    compile("clang", &flags, "clang-c99");
}
