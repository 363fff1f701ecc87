//! Builds the C drivers (c_tests/) and the Fortran driver (fortran/tests/)
//! against the real built library, once statically (libpsmesh.a) and once
//! dynamically (libpsmesh.so), runs them and fails on a non-zero exit or a
//! missing compiler. The C drivers also run under valgrind against the shared
//! library when valgrind is installed (required when PSMESH_REQUIRE_VALGRIND=1,
//! as run-tests.sh sets it), and once more built with AddressSanitizer
//! (`-fsanitize=address`, LeakSanitizer included where it works) against
//! libpsmesh.a. A last test checks that libpsmesh.so exports only
//! `psm_` symbols, and every function the header declares.
//!
//! The libraries are looked up next to this test executable (target/<profile>/):
//! `cargo test` does not refresh the cdylib and staticlib, so run
//! `cargo build --release --lib` first (run-tests.sh does).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant, SystemTime};

const MANIFEST_DIR: &str = env!("CARGO_MANIFEST_DIR");
/// Native libraries a Rust staticlib needs on Linux (`rustc --print native-static-libs`).
const STATIC_LINK_LIBS: &[&str] = &[
    "-lgcc_s",
    "-lutil",
    "-lrt",
    "-lpthread",
    "-lm",
    "-ldl",
    "-lc",
];
/// No driver may run longer than this (they take well under a second natively).
const RUN_LIMIT: Duration = Duration::from_secs(600);

#[derive(Clone, Copy, Debug, PartialEq)]
enum Linkage {
    Static,
    Shared,
}

/// target/<profile>/, where cargo puts libpsmesh.a and libpsmesh.so.
fn library_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    // target/<profile>/deps/ffi_drivers-<hash>
    exe.parent()
        .and_then(Path::parent)
        .expect("test executable lives in target/<profile>/deps")
        .to_path_buf()
}

fn newest_source_time(dir: &Path) -> SystemTime {
    let mut newest = SystemTime::UNIX_EPOCH;
    let mut pending = vec![dir.to_path_buf()];
    while let Some(current) = pending.pop() {
        for entry in std::fs::read_dir(&current)
            .expect("readable source dir")
            .flatten()
        {
            let path = entry.path();
            // The command-line program (src/bin) is not part of the libraries:
            // a change there leaves them as they are.
            if path.is_dir() && path.file_name() == Some(std::ffi::OsStr::new("bin")) {
                continue;
            }
            if path.is_dir() {
                pending.push(path);
            } else if let Ok(modified) = entry.metadata().and_then(|m| m.modified()) {
                newest = newest.max(modified);
            }
        }
    }
    newest
}

/// The library file, checked to exist and to be newer than every Rust source.
fn library(linkage: Linkage) -> PathBuf {
    let name = match linkage {
        Linkage::Static => "libpsmesh.a",
        Linkage::Shared => "libpsmesh.so",
    };
    let path = library_dir().join(name);
    let profile_flag = if library_dir().ends_with("release") {
        " --release"
    } else {
        ""
    };
    let modified = std::fs::metadata(&path)
        .and_then(|m| m.modified())
        .unwrap_or_else(|_| {
            panic!(
                "{} is missing: `cargo test` does not build the C libraries; run \
                 `cargo build{profile_flag} --lib` first (./run-tests.sh does)",
                path.display()
            )
        });
    let sources = newest_source_time(&Path::new(MANIFEST_DIR).join("src"));
    assert!(
        modified >= sources,
        "{} is older than the Rust sources: run `cargo build{profile_flag} --lib` first \
         (./run-tests.sh does)",
        path.display()
    );
    path
}

fn scratch_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("ffi-drivers")
        .join(name);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// Link arguments for one library kind.
fn link_args(linkage: Linkage) -> Vec<String> {
    let lib = library(linkage);
    match linkage {
        Linkage::Static => {
            let mut args = vec![lib.display().to_string()];
            args.extend(STATIC_LINK_LIBS.iter().map(|s| s.to_string()));
            args
        }
        Linkage::Shared => {
            let dir = library_dir().display().to_string();
            vec![
                format!("-L{dir}"),
                "-l:libpsmesh.so".to_owned(),
                format!("-Wl,-rpath,{dir}"),
            ]
        }
    }
}

/// The C compiler as the `cc` crate finds and configures it (CC, CFLAGS,
/// target flags), set up explicitly since this is not a build script.
fn c_compiler() -> Command {
    let tool = cc::Build::new()
        .target(env!("PSMESH_BUILD_TARGET"))
        .host(env!("PSMESH_BUILD_HOST"))
        .opt_level(1)
        .debug(true)
        .cargo_metadata(false)
        .cargo_warnings(false)
        .try_get_compiler()
        .unwrap_or_else(|e| panic!("no C compiler found by the cc crate: {e}"));
    tool.to_command()
}

fn run_checked(command: Command, what: &str) -> String {
    run_checked_within(command, what, RUN_LIMIT)
}

/// As [`run_checked`], with the run killed and reported after `limit`.
fn run_checked_within(mut command: Command, what: &str, limit: Duration) -> String {
    // The program and its arguments (not the environment the cc crate sets).
    let printed = std::iter::once(command.get_program())
        .chain(command.get_args())
        .map(|part| part.to_string_lossy().into_owned())
        .collect::<Vec<String>>()
        .join(" ");
    let mut child = command
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("{what}: cannot start {printed}: {e}"));
    let started = Instant::now();
    // Bounded wait: a hung driver is killed and reported, never waited on forever.
    loop {
        match child.try_wait().expect("wait on child") {
            Some(_) => break,
            None if started.elapsed() > limit => {
                let _ = child.kill();
                let _ = child.wait();
                panic!("{what}: {printed} ran longer than {limit:?}");
            }
            None => std::thread::sleep(Duration::from_millis(20)),
        }
    }
    let output = child.wait_with_output().expect("child output");
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(
        output.status.success(),
        "{what} failed ({}):\n{printed}\n--- stdout\n{stdout}\n--- stderr\n{stderr}",
        output.status
    );
    print!("{stdout}");
    format!("{stdout}{stderr}")
}

/// Compiles and links one C driver (c_tests/<driver>.c); returns the executable.
fn build_c_driver(driver: &str, linkage: Linkage, tag: &str) -> PathBuf {
    let source = PathBuf::from(format!("{MANIFEST_DIR}/c_tests/{driver}.c"));
    build_c_program(&source, &format!("{driver}-{tag}"), linkage)
}

/// Compiles `source` with the house C flags and links it against psmesh.
fn build_c_program(source: &Path, name: &str, linkage: Linkage) -> PathBuf {
    build_c_program_with(source, name, linkage, &[])
}

/// [`build_c_program`] with `extra` compiler flags (a sanitizer's).
fn build_c_program_with(source: &Path, name: &str, linkage: Linkage, extra: &[&str]) -> PathBuf {
    let out = scratch_dir("c").join(name);
    let mut command = c_compiler();
    command
        .args([
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
            "-pthread",
        ])
        .args(extra)
        .arg(format!("-I{MANIFEST_DIR}/include"))
        .arg(format!("-I{MANIFEST_DIR}/c_tests"))
        .arg(source)
        .arg("-o")
        .arg(&out)
        .args(link_args(linkage))
        // the drivers' own use of <math.h>
        .arg("-lm");
    run_checked(
        command,
        &format!("compiling {} ({linkage:?})", source.display()),
    );
    check_linkage(&out, linkage);
    out
}

/// The executable really uses the library kind it was linked against.
fn check_linkage(executable: &Path, linkage: Linkage) {
    let output = Command::new("readelf")
        .arg("-d")
        .arg(executable)
        .output()
        .expect("readelf (binutils) is needed to check the linkage");
    let dynamic = String::from_utf8_lossy(&output.stdout);
    let needs_shared = dynamic.contains("[libpsmesh.so]");
    assert_eq!(
        needs_shared,
        linkage == Linkage::Shared,
        "{} linked {linkage:?} but its dynamic section says otherwise:\n{dynamic}",
        executable.display()
    );
}

fn driver_args(driver: &str) -> Vec<String> {
    match driver {
        "concave_slots" => vec![format!(
            "{MANIFEST_DIR}/../shared/geometries/concave_slots.json"
        )],
        "domains" | "mpi_domains" => vec![nine_domains()],
        "quality" => vec![nested_three()],
        "errors" => vec![scratch_dir(&format!("errors-{}", std::process::id()))
            .display()
            .to_string()],
        "write" => vec![
            format!("{MANIFEST_DIR}/../shared/geometries/nested_three.json"),
            scratch_dir(&format!("write-{}-{}", std::process::id(), unique()))
                .display()
                .to_string(),
        ],
        "order2" => order2_args(),
        _ => Vec::new(),
    }
}

/// The annulus of the order-2 drivers and the area its two B-splines
/// enclose (psmesh's curves are SciPy's, tests/data/bspline): the outer
/// curve's area less the hole's, by 8-point Gauss-Legendre on 16 pieces of
/// every span between data points.
fn order2_args() -> Vec<String> {
    use glam::DVec2;
    use psmesh::bspline::BSpline;
    let path = format!("{MANIFEST_DIR}/tests/data/annulus.json");
    let geometry = psmesh::Geometry::from_json_file(path.as_ref()).expect("annulus.json");
    let (x, w) = gauss_legendre_8();
    let mut area = 0.0;
    for ring in &geometry.domains[0].rings {
        let points: Vec<DVec2> = ring
            .points
            .iter()
            .map(|&i| DVec2::new(geometry.points[i as usize].x, geometry.points[i as usize].y))
            .collect();
        let curve = BSpline::interpolate_closed(&points, 3).expect("closed spline");
        let mut ends = curve.parameters().to_vec();
        let (_, end) = curve.domain();
        if ends.last() < Some(&end) {
            ends.push(end);
        }
        let mut twice = 0.0;
        for span in ends.windows(2) {
            for piece in 0..16 {
                let lo = span[0] + (span[1] - span[0]) * f64::from(piece) / 16.0;
                let hi = span[0] + (span[1] - span[0]) * f64::from(piece + 1) / 16.0;
                for (xk, wk) in x.iter().zip(&w) {
                    let u = 0.5 * (lo + hi) + 0.5 * (hi - lo) * xk;
                    let [c, d, _] = curve.derivatives(u);
                    twice += 0.5 * (hi - lo) * wk * c.perp_dot(d);
                }
            }
        }
        // The hole runs clockwise: its signed area is negative.
        area += 0.5 * twice;
    }
    assert!(
        (area - std::f64::consts::PI * (1.0 - 0.16)).abs() < 1e-2,
        "{area}"
    );
    vec![path, format!("{area:.17e}")]
}

/// Nodes and weights of 8-point Gauss-Legendre quadrature on [-1, 1].
fn gauss_legendre_8() -> ([f64; 8], [f64; 8]) {
    let x = [
        0.183_434_642_495_649_8,
        0.525_532_409_916_329,
        0.796_666_477_413_626_7,
        0.960_289_856_497_536_3,
    ];
    let w = [
        0.362_683_783_378_362,
        0.313_706_645_877_887_3,
        0.222_381_034_453_374_5,
        0.101_228_536_290_376_3,
    ];
    (
        [-x[3], -x[2], -x[1], -x[0], x[0], x[1], x[2], x[3]],
        [w[3], w[2], w[1], w[0], w[0], w[1], w[2], w[3]],
    )
}

/// The shared three nested squares (domains 1, 2, 3) of the quality drivers.
fn nested_three() -> String {
    format!("{MANIFEST_DIR}/../shared/geometries/nested_three.json")
}

/// The shared nine-domain case (3 x 3 blocks) of the domain drivers.
fn nine_domains() -> String {
    format!("{MANIFEST_DIR}/../shared/geometries/nine_domains.json")
}

/// A number distinct for every call in this process: the write driver's
/// runs (static, shared, valgrind) each get their own scratch directory.
fn unique() -> usize {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    NEXT.fetch_add(1, Ordering::Relaxed)
}

fn run_c_driver(driver: &str, linkage: Linkage) {
    let tag = format!("{linkage:?}").to_lowercase();
    let executable = build_c_driver(driver, linkage, &tag);
    let mut command = Command::new(&executable);
    command.args(driver_args(driver));
    let output = run_checked(command, &format!("c_tests/{driver} ({linkage:?})"));
    assert!(output.contains("all checks passed"), "{driver}: {output}");
}

fn valgrind_available() -> bool {
    let found = Command::new("valgrind")
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !found {
        assert!(
            std::env::var("PSMESH_REQUIRE_VALGRIND").as_deref() != Ok("1"),
            "valgrind is required (PSMESH_REQUIRE_VALGRIND=1) but not installed"
        );
        println!("valgrind not installed: memory check not run");
    }
    found
}

/// valgrind's options for a host program, as README.md gives them (before
/// the `--suppressions` file): any leak report but "still reachable" is an
/// error.
const VALGRIND_FLAGS: &[&str] = &[
    "--error-exitcode=1",
    "--leak-check=full",
    "--errors-for-leak-kinds=definite,indirect,possible",
];

/// Whether valgrind runs with c_tests/valgrind.supp.
#[derive(Clone, Copy, PartialEq)]
enum Suppressions {
    Psmesh,
    None,
}

fn run_c_driver_under_valgrind(driver: &str) {
    run_under_valgrind(driver, &driver_args(driver), Suppressions::Psmesh);
}

/// c_tests/<driver>.c against libpsmesh.so, run with `args` under valgrind
/// (VALGRIND_FLAGS, and the suppression file if asked): it must pass its
/// checks with no error and no leak report.
fn run_under_valgrind(driver: &str, args: &[String], suppressions: Suppressions) {
    if !valgrind_available() {
        return;
    }
    // Each test its own executable: tests run in parallel.
    let tag = match suppressions {
        Suppressions::Psmesh => "valgrind",
        Suppressions::None => "valgrind-unsuppressed",
    };
    let executable = build_c_driver(driver, Linkage::Shared, tag);
    let mut command = Command::new("valgrind");
    command.args(VALGRIND_FLAGS);
    if suppressions == Suppressions::Psmesh {
        command.arg(format!(
            "--suppressions={MANIFEST_DIR}/c_tests/valgrind.supp"
        ));
    }
    command.arg(&executable).args(args);
    let output = run_checked(command, &format!("valgrind c_tests/{driver} (shared)"));
    assert!(output.contains("all checks passed"), "{driver}: {output}");
    assert!(
        output.contains("ERROR SUMMARY: 0 errors from 0 contexts (suppressed: 0 from 0)")
            || suppressions == Suppressions::Psmesh && output.contains("ERROR SUMMARY: 0 errors"),
        "{driver} under valgrind:\n{output}"
    );
}

/// Flags of the AddressSanitizer builds: the C driver is instrumented (its
/// own accesses, and every malloc / free through the interceptors, the Rust
/// library's allocations included); the Rust code itself is not.
const ASAN_FLAGS: &[&str] = &["-fsanitize=address", "-fno-omit-frame-pointer", "-g"];

/// What the sanitizer runs are told: stop at the first error, leak
/// detection on or off (see [`leak_sanitizer_works`]), reports to stderr.
fn asan_options(detect_leaks: bool) -> String {
    format!(
        "detect_leaks={}:halt_on_error=1:abort_on_error=0:strict_string_checks=1:\
         detect_stack_use_after_return=1:check_initialization_order=1",
        u8::from(detect_leaks)
    )
}

/// Whether LeakSanitizer (which ASan runs at exit) works here: it stops the
/// process's threads with ptrace, which a container without the ptrace
/// capability, or a process already being traced (strace, gdb), refuses
/// ("LeakSanitizer has encountered a fatal error" / "does not work under
/// ptrace"). A canary that leaks on purpose must be caught; when
/// LeakSanitizer cannot run at all, the drivers run under ASan without
/// leak detection and the test says so loudly. Checked once per process.
fn leak_sanitizer_works() -> bool {
    static WORKS: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *WORKS.get_or_init(|| {
        let dir = scratch_dir("asan-canary");
        let source = dir.join("leak_canary.c");
        std::fs::write(
            &source,
            "#include <stdlib.h>\n#include <stdio.h>\n\
             int main(void) { char *volatile p = malloc(77); p[0] = 1;\n\
             printf(\"%d\\n\", p[0]); p = NULL; return 0; }\n",
        )
        .expect("write the canary");
        let out = dir.join("leak_canary");
        let mut command = c_compiler();
        command.args(ASAN_FLAGS).arg(&source).arg("-o").arg(&out);
        run_checked(command, "compiling the LeakSanitizer canary");
        // AddressSanitizer itself, first: a read past a heap block is caught.
        let overflow = dir.join("overflow_canary.c");
        std::fs::write(
            &overflow,
            "#include <stdlib.h>\n\
             int main(void) { char *volatile p = malloc(4); int r = p[4]; free(p); return r; }\n",
        )
        .expect("write the canary");
        let overflow_out = dir.join("overflow_canary");
        let mut command = c_compiler();
        command
            .args(ASAN_FLAGS)
            .arg(&overflow)
            .arg("-o")
            .arg(&overflow_out);
        run_checked(command, "compiling the AddressSanitizer canary");
        let output = Command::new(&overflow_out)
            .env("ASAN_OPTIONS", asan_options(false))
            .output()
            .expect("run the canary");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(
            !output.status.success() && stderr.contains("heap-buffer-overflow"),
            "AddressSanitizer missed a heap overflow ({}):\n{stderr}",
            output.status
        );
        let output = Command::new(&out)
            .env("ASAN_OPTIONS", asan_options(true))
            .output()
            .expect("run the canary");
        let stderr = String::from_utf8_lossy(&output.stderr);
        if stderr.contains("ERROR: LeakSanitizer: detected memory leaks")
            && !output.status.success()
        {
            println!("LeakSanitizer works here: the leak checks run");
            return true;
        }
        assert!(
            stderr.contains("LeakSanitizer has encountered a fatal error")
                || stderr.contains("does not work under ptrace"),
            "the leaking canary was neither caught nor refused by LeakSanitizer \
             ({}):\n{stderr}",
            output.status
        );
        eprintln!(
            "\n!!! LeakSanitizer cannot run in this environment (ptrace refused):\n\
             !!! the C drivers run under AddressSanitizer WITHOUT leak detection\n\
             !!! (valgrind's leak check still runs: valgrind_c_* tests).\n{stderr}"
        );
        false
    })
}

/// c_tests/<driver>.c built with AddressSanitizer against libpsmesh.a, run:
/// it must pass its checks with no sanitizer report (leaks included where
/// LeakSanitizer works).
fn run_c_driver_under_asan(driver: &str) {
    let detect_leaks = leak_sanitizer_works();
    let source = PathBuf::from(format!("{MANIFEST_DIR}/c_tests/{driver}.c"));
    let executable = build_c_program_with(
        &source,
        &format!("{driver}-asan"),
        Linkage::Static,
        ASAN_FLAGS,
    );
    let mut command = Command::new(&executable);
    command
        .env("ASAN_OPTIONS", asan_options(detect_leaks))
        .env(
            "LSAN_OPTIONS",
            format!("suppressions={MANIFEST_DIR}/c_tests/lsan.supp:print_suppressions=0"),
        )
        .args(driver_args(driver));
    let output = run_checked(command, &format!("ASan c_tests/{driver} (static)"));
    assert!(output.contains("all checks passed"), "{driver}: {output}");
    assert!(
        !output.contains("Sanitizer"),
        "{driver} under AddressSanitizer:\n{output}"
    );
}

/// gfortran (or $FC), checked to be there: a missing compiler fails the test.
fn fortran_compiler() -> String {
    let compiler = std::env::var("FC").unwrap_or_else(|_| "gfortran".to_owned());
    let works = Command::new(&compiler)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        works,
        "the Fortran compiler `{compiler}` is missing: install gfortran \
         (./run-tests.sh does, with apt-get) or set FC"
    );
    compiler
}

/// Compiles fortran/psmesh.f90 with `program` (f2008, -Wall -Werror) and
/// links it against psmesh; returns the executable.
fn build_fortran_program(program: &Path, name: &str, linkage: Linkage) -> PathBuf {
    let tag = format!("{linkage:?}").to_lowercase();
    let dir = scratch_dir(&format!("fortran-{name}-{tag}"));
    let out = dir.join(name);
    let mut command = Command::new(fortran_compiler());
    command
        .args(["-std=f2008", "-Wall", "-Werror", "-g"])
        .arg("-J")
        .arg(&dir)
        .arg(format!("{MANIFEST_DIR}/fortran/psmesh.f90"))
        .arg(program)
        .arg("-o")
        .arg(&out)
        .args(link_args(linkage));
    run_checked(
        command,
        &format!("compiling {} ({linkage:?})", program.display()),
    );
    check_linkage(&out, linkage);
    out
}

fn run_fortran_driver(linkage: Linkage) {
    run_fortran_program("groundwater", &[], linkage);
}

/// Builds fortran/tests/<name>.f90 against psmesh, runs it with `args` and
/// checks it reports success.
fn run_fortran_program(name: &str, args: &[String], linkage: Linkage) {
    let program = PathBuf::from(format!("{MANIFEST_DIR}/fortran/tests/{name}.f90"));
    let out = build_fortran_program(&program, name, linkage);
    let mut command = Command::new(&out);
    command.args(args);
    let output = run_checked(command, &format!("fortran/tests/{name} ({linkage:?})"));
    assert!(output.contains("all checks passed"), "{output}");
}

fn fortran_write_args() -> Vec<String> {
    vec![
        format!("{MANIFEST_DIR}/../shared/geometries/nested_three.json"),
        scratch_dir(&format!(
            "fortran-write-{}-{}",
            std::process::id(),
            unique()
        ))
        .display()
        .to_string(),
    ]
}

#[test]
fn fortran_write_static() {
    run_fortran_program("write", &fortran_write_args(), Linkage::Static);
}

#[test]
fn fortran_write_shared() {
    run_fortran_program("write", &fortran_write_args(), Linkage::Shared);
}

/// The first fenced block of `language` in README.md, written to a
/// scratch file with `extension`.
fn docs_example(language: &str, extension: &str) -> PathBuf {
    let docs = include_str!("../README.md");
    let fence = format!("```{language}\n");
    let start = docs
        .find(&fence)
        .unwrap_or_else(|| panic!("README.md has no {language} example"))
        + fence.len();
    let length = docs[start..].find("```").expect("closed code fence");
    let path = scratch_dir("docs").join(format!("example.{extension}"));
    std::fs::write(&path, &docs[start..start + length]).expect("write the example");
    path
}

#[test]
fn docs_c_example() {
    let source = docs_example("c", "c");
    for linkage in [Linkage::Static, Linkage::Shared] {
        let name = format!("docs-example-{linkage:?}").to_lowercase();
        let out = build_c_program(&source, &name, linkage);
        let output = run_checked(Command::new(&out), "the C example of README.md");
        assert!(output.contains("triangles; the first is"), "{output}");
    }
}

#[test]
fn docs_fortran_example() {
    let source = docs_example("fortran", "f90");
    for linkage in [Linkage::Static, Linkage::Shared] {
        let out = build_fortran_program(&source, "docs_example", linkage);
        let output = run_checked(Command::new(&out), "the Fortran example of README.md");
        assert!(
            output.contains(" nodes, ") && output.contains(" triangles"),
            "{output}"
        );
    }
}

#[test]
fn c_square_hole_static() {
    run_c_driver("square_hole", Linkage::Static);
}

#[test]
fn c_square_hole_shared() {
    run_c_driver("square_hole", Linkage::Shared);
}

#[test]
fn c_concave_slots_static() {
    run_c_driver("concave_slots", Linkage::Static);
}

#[test]
fn c_concave_slots_shared() {
    run_c_driver("concave_slots", Linkage::Shared);
}

#[test]
fn c_topology_static() {
    run_c_driver("topology", Linkage::Static);
}

#[test]
fn c_topology_shared() {
    run_c_driver("topology", Linkage::Shared);
}

#[test]
fn c_errors_static() {
    run_c_driver("errors", Linkage::Static);
}

#[test]
fn c_errors_shared() {
    run_c_driver("errors", Linkage::Shared);
}

#[test]
fn c_threads_static() {
    run_c_driver("threads", Linkage::Static);
}

#[test]
fn c_threads_shared() {
    run_c_driver("threads", Linkage::Shared);
}

#[test]
fn c_write_static() {
    run_c_driver("write", Linkage::Static);
}

#[test]
fn c_write_shared() {
    run_c_driver("write", Linkage::Shared);
}

#[test]
fn valgrind_c_write_shared() {
    run_c_driver_under_valgrind("write");
}

#[test]
fn valgrind_c_square_hole_shared() {
    run_c_driver_under_valgrind("square_hole");
}

#[test]
fn valgrind_c_concave_slots_shared() {
    run_c_driver_under_valgrind("concave_slots");
}

#[test]
fn valgrind_c_errors_shared() {
    run_c_driver_under_valgrind("errors");
}

#[test]
fn valgrind_c_threads_shared() {
    run_c_driver_under_valgrind("threads");
}

/// With one worker thread psmesh meshes every domain on the calling thread
/// (no `std::thread::scope`, so no thread handle of Rust's standard library
/// is made): valgrind reports nothing without the suppression file, eight
/// host threads and the four-domain case included.
#[test]
fn valgrind_c_threads_one_worker() {
    run_under_valgrind("threads", &["1".to_owned()], Suppressions::None);
}

/// The valgrind line README.md gives hosts is the one these tests run, and
/// it names the suppression file; the README's C example, built as the
/// README says, passes under it.
#[test]
fn valgrind_docs_c_example() {
    let docs = include_str!("../README.md");
    let line = format!(
        "valgrind {} --suppressions=c_tests/valgrind.supp ./app",
        VALGRIND_FLAGS.join(" ")
    );
    assert!(docs.contains(&line), "README.md lacks `{line}`");
    for part in [
        "c_tests/valgrind.supp",
        "init_current",
        "std::thread::scope",
    ] {
        assert!(
            docs.contains(part),
            "README.md's valgrind section lacks {part}"
        );
    }
    if !valgrind_available() {
        return;
    }
    let source = docs_example("c", "c");
    let out = build_c_program(&source, "docs-example-valgrind", Linkage::Shared);
    let mut command = Command::new("valgrind");
    command
        .args(VALGRIND_FLAGS)
        .arg(format!(
            "--suppressions={MANIFEST_DIR}/c_tests/valgrind.supp"
        ))
        .arg(&out);
    let output = run_checked(command, "valgrind, the C example of README.md");
    assert!(output.contains("triangles; the first is"), "{output}");
    assert!(output.contains("ERROR SUMMARY: 0 errors"), "{output}");
}

#[test]
fn asan_c_square_hole_static() {
    run_c_driver_under_asan("square_hole");
}

#[test]
fn asan_c_concave_slots_static() {
    run_c_driver_under_asan("concave_slots");
}

#[test]
fn asan_c_errors_static() {
    run_c_driver_under_asan("errors");
}

#[test]
fn asan_c_threads_static() {
    run_c_driver_under_asan("threads");
}

#[test]
fn asan_c_write_static() {
    run_c_driver_under_asan("write");
}

#[test]
fn asan_c_curved_static() {
    run_c_driver_under_asan("curved");
}

#[test]
fn asan_c_domains_static() {
    run_c_driver_under_asan("domains");
}

#[test]
fn asan_c_quality_static() {
    run_c_driver_under_asan("quality");
}

#[test]
fn c_order2_static() {
    run_c_driver("order2", Linkage::Static);
}

#[test]
fn c_order2_shared() {
    run_c_driver("order2", Linkage::Shared);
}

#[test]
fn valgrind_c_order2_shared() {
    run_c_driver_under_valgrind("order2");
}

#[test]
fn asan_c_order2_static() {
    run_c_driver_under_asan("order2");
}

#[test]
fn fortran_order2_static() {
    run_fortran_program("order2", &order2_args(), Linkage::Static);
}

#[test]
fn fortran_order2_shared() {
    run_fortran_program("order2", &order2_args(), Linkage::Shared);
}

#[test]
fn c_curved_static() {
    run_c_driver("curved", Linkage::Static);
}

#[test]
fn c_curved_shared() {
    run_c_driver("curved", Linkage::Shared);
}

#[test]
fn valgrind_c_curved_shared() {
    run_c_driver_under_valgrind("curved");
}

#[test]
fn c_domains_static() {
    run_c_driver("domains", Linkage::Static);
}

#[test]
fn c_domains_shared() {
    run_c_driver("domains", Linkage::Shared);
}

#[test]
fn valgrind_c_domains_shared() {
    run_c_driver_under_valgrind("domains");
}

#[test]
fn c_quality_static() {
    run_c_driver("quality", Linkage::Static);
}

#[test]
fn c_quality_shared() {
    run_c_driver("quality", Linkage::Shared);
}

#[test]
fn valgrind_c_quality_shared() {
    run_c_driver_under_valgrind("quality");
}

#[test]
fn fortran_quality_static() {
    run_fortran_program("quality", &[nested_three()], Linkage::Static);
}

#[test]
fn fortran_quality_shared() {
    run_fortran_program("quality", &[nested_three()], Linkage::Shared);
}

#[test]
fn fortran_domains_static() {
    run_fortran_program("domains", &[nine_domains()], Linkage::Static);
}

#[test]
fn fortran_domains_shared() {
    run_fortran_program("domains", &[nine_domains()], Linkage::Shared);
}

#[test]
fn fortran_groundwater_static() {
    run_fortran_driver(Linkage::Static);
}

#[test]
fn fortran_groundwater_shared() {
    run_fortran_driver(Linkage::Shared);
}

/// The MPI drivers may take this long in all (three ranks on a shared machine
/// take about a second).
const MPI_RUN_LIMIT: Duration = Duration::from_secs(120);
/// What to install when an MPI tool is missing.
const MPI_PACKAGES: &str = "install an MPI: apt-get install openmpi-bin libopenmpi-dev \
     (or mpich libmpich-dev); ./run-tests.sh does";

/// An MPI compiler wrapper (`mpicc`, `mpif90`), checked to be there: a
/// missing one fails the test, never skips it.
fn mpi_tool(name: &str) -> String {
    let works = Command::new(name)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(works, "`{name}` is missing: {MPI_PACKAGES}");
    name.to_owned()
}

/// `mpirun -np <ranks>` with the options its flavour needs: Open MPI runs
/// more ranks than cores only with --oversubscribe, and as root only with
/// --allow-run-as-root; MPICH needs neither.
fn mpirun(ranks: usize) -> Command {
    let version = Command::new("mpirun")
        .arg("--version")
        .output()
        .unwrap_or_else(|e| panic!("`mpirun` is missing ({e}): {MPI_PACKAGES}"));
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&version.stdout),
        String::from_utf8_lossy(&version.stderr)
    );
    let mut command = Command::new("mpirun");
    if text.contains("Open MPI") || text.contains("OpenRTE") {
        command.args(["--oversubscribe", "--allow-run-as-root"]);
    }
    command.args(["-np", &ranks.to_string()]);
    command
}

/// c_tests/mpi_domains.c, built with mpicc against libpsmesh.so, run on
/// three ranks: each meshes its own domains of nine_domains.json, rank 0
/// checks them bitwise against its whole-model run.
#[test]
fn mpi_domains_three_ranks() {
    let source = format!("{MANIFEST_DIR}/c_tests/mpi_domains.c");
    let out = scratch_dir("mpi").join("mpi_domains");
    let mut command = Command::new(mpi_tool("mpicc"));
    command
        .args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-g"])
        .arg(format!("-I{MANIFEST_DIR}/include"))
        .arg(format!("-I{MANIFEST_DIR}/c_tests"))
        .arg(&source)
        .arg("-o")
        .arg(&out)
        .args(link_args(Linkage::Shared))
        .arg("-lm");
    run_checked(command, "compiling c_tests/mpi_domains.c with mpicc");
    check_linkage(&out, Linkage::Shared);
    let mut run = mpirun(3);
    run.arg(&out).args(driver_args("mpi_domains"));
    let output = run_checked_within(run, "mpirun -np 3 c_tests/mpi_domains", MPI_RUN_LIMIT);
    assert!(
        output.contains("mpi_domains: all checks passed"),
        "{output}"
    );
    for rank in 0..3 {
        assert!(
            output.contains(&format!("rank {rank} meshed 3 domains")),
            "{output}"
        );
    }
}

/// fortran/tests/mpi_domains.f90 (mpi_f08), built with mpif90 with
/// fortran/psmesh.f90 against libpsmesh.so, run on two shared multi-domain
/// cases: nine_domains.json on three ranks, nested_three.json on two (one
/// rank gets two domains, the other one). The ranks take the geometry's
/// domains round-robin, each sends its domains' own meshes
/// (psm_mesh_domain), rank 0 checks them bitwise against its whole-model
/// run and counts one build per domain.
#[test]
fn mpi_fortran_domains_from_the_geometry() {
    let dir = scratch_dir("mpi-fortran");
    let out = dir.join("mpi_domains");
    let mut command = Command::new(mpi_tool("mpif90"));
    command
        .args(["-std=f2008", "-Wall", "-Werror", "-g"])
        .arg("-J")
        .arg(&dir)
        .arg(format!("{MANIFEST_DIR}/fortran/psmesh.f90"))
        .arg(format!("{MANIFEST_DIR}/fortran/tests/mpi_domains.f90"))
        .arg("-o")
        .arg(&out)
        .args(link_args(Linkage::Shared));
    run_checked(
        command,
        "compiling fortran/tests/mpi_domains.f90 with mpif90",
    );
    check_linkage(&out, Linkage::Shared);
    for (geometry, ranks, domains, shares) in [
        (nine_domains(), 3, 9, &[3, 3, 3][..]),
        (nested_three(), 2, 3, &[2, 1][..]),
    ] {
        let mut run = mpirun(ranks);
        run.arg(&out).arg(&geometry);
        let output = run_checked_within(
            run,
            &format!("mpirun -np {ranks} fortran/tests/mpi_domains {geometry}"),
            MPI_RUN_LIMIT,
        );
        assert!(
            output.contains("mpi_domains: all checks passed"),
            "{output}"
        );
        for (rank, share) in shares.iter().enumerate() {
            assert!(
                output.contains(&format!("rank {rank} meshed {share} domains")),
                "{geometry}: {output}"
            );
        }
        assert!(
            output.contains(&format!(
                "rank 0 read {domains} domains of the whole model: {domains} builds"
            )),
            "{geometry}: {output}"
        );
    }
}

/// `nm -D libpsmesh.so`: every defined function is a `psm_` one, and every
/// function the header declares is there.
#[test]
fn shared_library_exports_only_psm_symbols() {
    let lib = library(Linkage::Shared);
    let output = Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(&lib)
        .output()
        .expect("nm (binutils) is needed");
    assert!(output.status.success(), "nm failed on {}", lib.display());
    let listing = String::from_utf8_lossy(&output.stdout);
    let mut exported = Vec::new();
    for line in listing.lines() {
        let fields: Vec<&str> = line.split_whitespace().collect();
        let (kind, name) = match fields.as_slice() {
            [_, kind, name] => (*kind, *name),
            [kind, name] => (*kind, *name),
            _ => continue,
        };
        // Absolute symbols such as version nodes are not code or data.
        if kind == "A" {
            continue;
        }
        assert!(
            name.starts_with("psm_"),
            "libpsmesh.so exports `{name}` ({kind}):\n{listing}"
        );
        exported.push(name.to_owned());
    }
    let header = include_str!("../include/psmesh.h");
    let code = without_comments(header);
    let declared: Vec<&str> = code
        .lines()
        .filter(|line| line.contains(" psm_") && line.contains('('))
        .filter_map(|line| {
            let before_arguments = &line[..line.find('(')?];
            let name = before_arguments.rsplit([' ', '*']).next()?;
            name.starts_with("psm_").then_some(name)
        })
        .collect();
    assert!(declared.len() >= 30, "header functions: {declared:?}");
    for name in declared {
        assert!(
            exported.iter().any(|e| e == name),
            "`{name}` is declared but not exported"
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

// The adaptive loop with the caller's background mesh, and the caller
// fields' errors (c_tests/adapt.c, fortran/tests/adapt.f90); under valgrind
// the quick loop (a coarser target, two rounds) with every error case.

#[test]
fn c_adapt_static() {
    run_c_driver("adapt", Linkage::Static);
}

#[test]
fn c_adapt_shared() {
    run_c_driver("adapt", Linkage::Shared);
}

#[test]
fn valgrind_c_adapt_shared() {
    run_under_valgrind("adapt", &["quick".to_string()], Suppressions::Psmesh);
}

#[test]
fn asan_c_adapt_static() {
    run_c_driver_under_asan("adapt");
}

#[test]
fn fortran_adapt_static() {
    run_fortran_program("adapt", &[], Linkage::Static);
}

#[test]
fn fortran_adapt_shared() {
    run_fortran_program("adapt", &[], Linkage::Shared);
}
