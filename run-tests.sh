#!/usr/bin/env bash
# psmesh's one test command (the README's, and what .ci/run calls).
#
# Runs every Rust test (unit, integration, doc tests) in release mode, and
# with them the C drivers (c_tests/) and the Fortran drivers (fortran/tests/),
# each linked against libpsmesh.a and against libpsmesh.so, the C drivers
# under valgrind, the check that libpsmesh.so exports only psm_ symbols, and
# the header compiled as C89 (gcc), C++98 (g++) and C99 under clang
# -Weverything, and the export checks that other programs read psmesh's
# files (meshio, gmsh, FloPy: Python scripts in tests/python, run from
# tests/export_python.rs), and the MPI driver (c_tests/mpi_domains.c, built
# with mpicc, run on three ranks). Nothing is skipped: a missing gcc, g++,
# clang, gfortran, valgrind, python3 or MPI (Open MPI: openmpi-bin
# libopenmpi-dev) is installed with apt-get when running as
# root, missing Python packages with pip, otherwise the script stops and
# says so. The C drivers also run built with AddressSanitizer (LeakSanitizer
# included). After the tests, the fuzz targets run for FUZZ_SECONDS (45) each
# (fuzz/run.sh) when the nightly toolchain is there, cargo-fuzz installed if
# missing; without nightly the script says loudly that they did not run.
# Last, the ThreadSanitizer check (tsan/run.sh: psmesh and the standard
# library built with -Zsanitizer=thread -Zbuild-std, the multi-threaded C
# driver and the Rust domain tests run under it) when the nightly toolchain
# and its rust-src component are there (rust-src is added with rustup when
# missing); without them the script says loudly that it did not run.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"

have() { command -v "$1" >/dev/null 2>&1; }

# The shared geometry cases the tests mesh live beside the checkout, in
# ../shared/geometries (the team's shared folder); without them most tests
# would fail on a missing file, so stop and say so.
if [ ! -f ../shared/geometries/square.json ]; then
  echo "run-tests: ../shared/geometries (the shared geometry cases) not found beside this checkout ($(pwd)); clone psmesh next to the shared folder" >&2
  exit 1
fi

missing=()
{ have cc && have gcc; } || missing+=(gcc)
have g++ || missing+=(g++)
have clang || missing+=(clang)
have gfortran || missing+=(gfortran)
have valgrind || missing+=(valgrind)
{ have nm && have readelf; } || missing+=(binutils)
have python3 || missing+=(python3)
{ have mpicc && have mpirun; } || missing+=(openmpi-bin libopenmpi-dev)
{ have python3 && python3 -m pip --version >/dev/null 2>&1; } || missing+=(python3-pip)
if [ "${#missing[@]}" -gt 0 ]; then
    if [ "$(id -u)" -ne 0 ] || ! have apt-get; then
        echo "run-tests.sh: missing ${missing[*]}; install them (e.g. sudo apt-get install ${missing[*]})" \
             "or run this script as root on a Debian/Ubuntu machine. The C and Fortran tests are never skipped." >&2
        exit 1
    fi
    echo "== installing ${missing[*]} (apt-get)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
echo "== tools: $(cc --version | head -n1); $(g++ --version | head -n1); $(clang --version | head -n1);" \
     "$(gfortran --version | head -n1); $(valgrind --version); $(mpirun --version 2>&1 | head -n1)"

# Python packages of the export checks: meshio (VTU, MSH), gmsh (MSH),
# flopy (MODFLOW 6 DISV). The gmsh wheel needs a few X and OpenGL libraries.
py_missing=()
for package in numpy meshio gmsh flopy; do
    python3 -c "import $package" >/dev/null 2>&1 || py_missing+=("$package")
done
if [ "${#py_missing[@]}" -gt 0 ]; then
    echo "== installing Python packages ${py_missing[*]} (pip)"
    if ! python3 -m pip install -q "${py_missing[@]}"; then
        # Debian's system Python refuses plain pip installs (PEP 668).
        python3 -m pip install -q --break-system-packages "${py_missing[@]}" || {
            echo "run-tests.sh: cannot install the Python packages ${py_missing[*]}; install them" \
                 "(pip install ${py_missing[*]}). The export checks are never skipped." >&2
            exit 1
        }
    fi
fi
if ! python3 -c "import gmsh" >/dev/null 2>&1; then
    gmsh_libs=(libglu1-mesa libxrender1 libxcursor1 libxft2 libxinerama1)
    if [ "$(id -u)" -ne 0 ] || ! have apt-get; then
        echo "run-tests.sh: the gmsh Python package does not load; install ${gmsh_libs[*]}" \
             "(e.g. sudo apt-get install ${gmsh_libs[*]})." >&2
        exit 1
    fi
    echo "== installing ${gmsh_libs[*]} for gmsh (apt-get)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends "${gmsh_libs[@]}" >/dev/null
    python3 -c "import gmsh" || { echo "run-tests.sh: gmsh still does not load" >&2; exit 1; }
fi
echo "== python: $(python3 -c 'import meshio, gmsh, flopy, sys; print(sys.version.split()[0], "meshio", meshio.__version__, "gmsh", gmsh.__version__, "flopy", flopy.__version__)')"

# `cargo test` does not refresh the cdylib and staticlib the drivers link
# against: build them first, with the same profile as the tests.
stage_start=$SECONDS
stage_times=""
stage_done() { # name
    stage_times="${stage_times}${stage_times:+, }$1 $((SECONDS - stage_start)) s"
    echo "== $1 took $((SECONDS - stage_start)) s"
    stage_start=$SECONDS
}
stage_done "tools"

echo "== cargo build --release --lib (libpsmesh.a, libpsmesh.so)"
cargo build --release --lib
stage_done "library build"

log="$(mktemp)"
trap 'rm -f "$log"' EXIT
echo "== cargo test --release (Rust unit, integration and doc tests; C and Fortran drivers)"
export PSMESH_REQUIRE_VALGRIND=1
status=0
cargo test --release --no-fail-fast 2>&1 | tee "$log" || status=$?
stage_done "cargo test"

echo
echo "== what ran"
grep -E '^test (c_|fortran_|mpi_|valgrind_|asan_|docs_|json_reader_|random_polygons_|shared_library_|every_extern|every_header|committed_header|header_compiles|meshio_|flopy_)' "$log" | sed 's/^test /  /' || true
grep -E '^     Running|^   Doc-tests' "$log" | sed 's/^ *//; s/^/  /' || true
passed=0
failed=0
while read -r p f; do
    passed=$((passed + p))
    failed=$((failed + f))
done < <(sed -nE 's/^test result: [A-Za-z]+\. ([0-9]+) passed; ([0-9]+) failed.*/\1 \2/p' "$log")

# The fuzz smoke run: every cargo-fuzz target for a bounded time (fuzz/run.sh,
# FUZZ_SECONDS per target, 45 by default). cargo-fuzz needs the nightly
# toolchain; without it the run is not done, and this says so.
fuzz_seconds="${FUZZ_SECONDS:-45}"
fuzz_status=0
fuzz_note=""
if cargo +nightly --version >/dev/null 2>&1; then
    if ! cargo +nightly fuzz --version >/dev/null 2>&1; then
        echo "== installing cargo-fuzz (cargo install cargo-fuzz --locked)"
        cargo install cargo-fuzz --locked || {
            echo "run-tests.sh: cannot install cargo-fuzz (cargo install cargo-fuzz --locked);" \
                 "the fuzz smoke run is never skipped when nightly is present." >&2
            exit 1
        }
    fi
    echo "== fuzz smoke run: fuzz/run.sh ${fuzz_seconds} ($(cargo +nightly --version))"
    FUZZ_SEED="${FUZZ_SEED:-1}" fuzz/run.sh "$fuzz_seconds" || fuzz_status=$?
    if [ "$fuzz_status" -ne 0 ]; then
        fuzz_note="; FUZZ FINDING or fuzz failure (fuzz/run.sh exit ${fuzz_status}, see fuzz/artifacts/)"
        [ "$status" -eq 0 ] && status=$fuzz_status
    else
        fuzz_note="; fuzz smoke run: no finding (${fuzz_seconds} s per target)"
    fi
else
    fuzz_note="; FUZZ SMOKE RUN NOT DONE (no nightly toolchain)"
    echo
    echo "!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!" >&2
    echo "!!! run-tests.sh: the FUZZ SMOKE RUN WAS NOT DONE: \`cargo +nightly\` is not" >&2
    echo "!!! available, and cargo-fuzz (fuzz/run.sh) needs the nightly toolchain." >&2
    echo "!!! Install it (rustup toolchain install nightly) to run the fuzz targets;" >&2
    echo "!!! their stored findings still ran above (tests/fuzz_regressions.rs)." >&2
    echo "!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!" >&2
fi
stage_done "fuzz smoke run"
# The ThreadSanitizer check: needs nightly with rust-src (added here when
# nightly is there without it). tsan/run.sh exits 77, after saying so
# loudly, when either is missing; that does not fail the run.
if cargo +nightly --version >/dev/null 2>&1 &&
    [ ! -f "$(rustc +nightly --print sysroot)/lib/rustlib/src/rust/library/Cargo.lock" ]; then
    echo "== adding rust-src to nightly (rustup component add rust-src --toolchain nightly)"
    rustup component add rust-src --toolchain nightly ||
        echo "run-tests.sh: cannot add rust-src to the nightly toolchain (see above)" >&2
fi
tsan_status=0
tsan/run.sh || tsan_status=$?
case "$tsan_status" in
    0) tsan_note="; ThreadSanitizer: no report (tsan/run.sh)" ;;
    77) tsan_note="; THREADSANITIZER CHECK NOT RUN (no nightly toolchain with rust-src)" ;;
    *)
        tsan_note="; THREADSANITIZER REPORT or failure (tsan/run.sh exit ${tsan_status})"
        [ "$status" -eq 0 ] && status=$tsan_status
        ;;
esac
stage_done "ThreadSanitizer check"
echo "run-tests: stage times: ${stage_times}"
echo "run-tests: ${passed} passed, ${failed} failed${fuzz_note}${tsan_note}"
exit "$status"
