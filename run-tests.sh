#!/usr/bin/env bash
# psmesh's one test command (the README's, and what .ci/run calls).
#
# Runs every Rust test (unit, integration, doc tests) in release mode, and
# with them the C drivers (c_tests/) and the Fortran driver (fortran/tests/),
# each linked against libpsmesh.a and against libpsmesh.so, the C drivers
# under valgrind, the check that libpsmesh.so exports only psm_ symbols, and
# the header compiled as C89 (gcc), C++98 (g++) and C99 under clang -Weverything.
# Nothing is skipped: a missing gcc, g++, clang, gfortran or valgrind is
# installed with apt-get when running as root, otherwise the script stops and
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
     "$(gfortran --version | head -n1); $(valgrind --version)"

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
grep -E '^test (c_|fortran_|valgrind_|docs_|shared_library_|every_extern|every_header|committed_header|header_compiles)' "$log" | sed 's/^test /  /' || true
grep -E '^     Running|^   Doc-tests' "$log" | sed 's/^ *//; s/^/  /' || true
passed=0
failed=0
while read -r p f; do
    passed=$((passed + p))
    failed=$((failed + f))
done < <(sed -nE 's/^test result: [A-Za-z]+\. ([0-9]+) passed; ([0-9]+) failed.*/\1 \2/p' "$log")
echo "run-tests: ${passed} passed, ${failed} failed"
exit "$status"
