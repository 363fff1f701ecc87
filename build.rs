//! Generates the C header from src/ffi with cbindgen.
//!
//! The header is always written to `$OUT_DIR/psmesh.h` (the test
//! `tests/header_up_to_date.rs` compares it with the committed
//! `include/psmesh.h`); only with `PSMESH_UPDATE_HEADER=1` is the committed
//! copy rewritten, so an ordinary build never touches the source tree.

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
    bindings.write_to_file(out_dir.join("psmesh.h"));
    if env::var("PSMESH_UPDATE_HEADER").as_deref() == Ok("1") {
        bindings.write_to_file(manifest_dir.join("include/psmesh.h"));
    }
}
