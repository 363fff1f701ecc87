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
# says so.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"

have() { command -v "$1" >/dev/null 2>&1; }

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
echo "== cargo build --release --lib (libpsmesh.a, libpsmesh.so)"
cargo build --release --lib

log="$(mktemp)"
trap 'rm -f "$log"' EXIT
echo "== cargo test --release (Rust unit, integration and doc tests; C and Fortran drivers)"
export PSMESH_REQUIRE_VALGRIND=1
status=0
cargo test --release --no-fail-fast 2>&1 | tee "$log" || status=$?

echo
echo "== what ran"
grep -E '^test (c_|fortran_|mpi_|valgrind_|docs_|shared_library_|every_extern|every_header|committed_header|header_compiles|meshio_|flopy_)' "$log" | sed 's/^test /  /' || true
grep -E '^     Running|^   Doc-tests' "$log" | sed 's/^ *//; s/^/  /' || true
passed=0
failed=0
while read -r p f; do
    passed=$((passed + p))
    failed=$((failed + f))
done < <(sed -nE 's/^test result: [A-Za-z]+\. ([0-9]+) passed; ([0-9]+) failed.*/\1 \2/p' "$log")
echo "run-tests: ${passed} passed, ${failed} failed"
exit "$status"
