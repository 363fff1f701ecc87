#!/usr/bin/env bash
# ThreadSanitizer check of psmesh's worker threads, under an instrumented
# Rust standard library.
#
# A C host that builds its own program with -fsanitize=thread against the
# ordinary libpsmesh.a gets reports from psmesh's code, because the Rust
# standard library in it is not instrumented: its Mutex and its thread
# joins synchronise through futexes and atomics that ThreadSanitizer never
# sees. This script builds psmesh and the standard library with the
# instrumentation (nightly: -Zsanitizer=thread -Zbuild-std, which needs the
# rust-src component), then runs
#   - c_tests/threads.c (eight host threads calling psm_generate at once,
#     and eight threads querying one mesh handle) with 2, 4 and 8 worker
#     threads per call, linked against that libpsmesh.a;
#   - the Rust domain tests (tests/domains.rs: 1, 2, 4 and 8 worker
#     threads on every multi-domain case and on one domain's smoothing,
#     subsets, interfaces; and the C
#     ABI's per-domain unit tests, four threads querying one mesh handle
#     among them) built the same way;
# and fails on any ThreadSanitizer report or failed check. Two checks come
# first, so that a pass means something: the Rust code (psmesh and std) in
# the library must be instrumented, and a C program with a data race, built
# the same way as the driver, must be reported.
#
# Exit status: 0 passed, 1 a report or a failure, 77 not run because the
# nightly toolchain or its rust-src component is missing (said loudly).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

target="x86_64-unknown-linux-gnu"
workers=(2 4 8)

not_run() {
    {
        echo "!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!"
        echo "!!! tsan/run.sh: the THREADSANITIZER CHECK WAS NOT RUN: $1"
        echo "!!! It needs the nightly toolchain with rust-src:"
        echo "!!!   rustup toolchain install nightly"
        echo "!!!   rustup component add rust-src --toolchain nightly"
        echo "!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!!"
    } >&2
    exit 77
}

cargo +nightly --version >/dev/null 2>&1 || not_run "\`cargo +nightly\` is not available"
sysroot="$(rustc +nightly --print sysroot)"
[ -f "$sysroot/lib/rustlib/src/rust/library/Cargo.lock" ] ||
    not_run "the nightly toolchain has no rust-src component ($sysroot/lib/rustlib/src is missing)"
runtime="$sysroot/lib/rustlib/$target/lib/librustc-nightly_rt.tsan.a"
[ -f "$runtime" ] || not_run "the nightly toolchain has no ThreadSanitizer runtime ($runtime)"
command -v gcc >/dev/null 2>&1 || not_run "gcc is missing"

export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$PWD/target}/tsan"
export RUSTFLAGS="-Zsanitizer=thread"
export RUSTDOCFLAGS="-Zsanitizer=thread"
build=(-Zbuild-std --target "$target" --release)
echo "== tsan: $(cargo +nightly --version); RUSTFLAGS=$RUSTFLAGS cargo +nightly build ${build[*]} --lib"
cargo +nightly build "${build[@]}" --lib

# The C driver: compiled with gcc's instrumentation, linked (no
# -fsanitize at the link) with the nightly toolchain's own runtime, the one
# the Rust code was instrumented for; the driver's symbols and the
# runtime's interceptors come first in the executable.
out="$CARGO_TARGET_DIR/c"
mkdir -p "$out"
gcc -std=c99 -Wall -Wextra -Werror -pedantic -pthread -g -O1 -fsanitize=thread \
    -Iinclude -Ic_tests -c c_tests/threads.c -o "$out/threads.o"
gcc -pthread -g "$out/threads.o" -o "$out/threads" \
    "$CARGO_TARGET_DIR/$target/release/libpsmesh.a" \
    -Wl,--whole-archive "$runtime" -Wl,--no-whole-archive \
    -lstdc++ -lgcc_s -lutil -lrt -lpthread -lm -ldl -lc

export TSAN_OPTIONS="halt_on_error=1 exitcode=66 second_deadlock_stack=1 history_size=4"

# The instrumentation is there: psmesh's and the standard library's objects
# call the ThreadSanitizer runtime.
lib="$CARGO_TARGET_DIR/$target/release/libpsmesh.a"
for crate in psmesh std; do
    objects="$(nm -A "$lib" 2>/dev/null | grep -c "^[^:]*:${crate}[-.][^:]*:.* U __tsan_func_entry" || true)"
    if [ "$objects" -eq 0 ]; then
        echo "tsan: no object of ${crate} in $lib calls __tsan_func_entry: not instrumented" >&2
        exit 1
    fi
    echo "== tsan: $objects objects of ${crate} in libpsmesh.a are instrumented"
done

# The canary: two threads writing one variable without a lock, built and
# linked as the driver is; ThreadSanitizer must report the race.
cat >"$out/race_canary.c" <<'CANARY'
#include <pthread.h>
#include <stdio.h>
static int shared;
static void *bump(void *unused) { (void)unused; shared++; return NULL; }
int main(void) {
    pthread_t a, b;
    pthread_create(&a, NULL, bump, NULL);
    pthread_create(&b, NULL, bump, NULL);
    pthread_join(a, NULL);
    pthread_join(b, NULL);
    printf("%d\n", shared);
    return 0;
}
CANARY
gcc -pthread -g -O1 -fsanitize=thread -c "$out/race_canary.c" -o "$out/race_canary.o"
gcc -pthread -g "$out/race_canary.o" -o "$out/race_canary" \
    -Wl,--whole-archive "$runtime" -Wl,--no-whole-archive -lstdc++ -lpthread -lm -ldl
canary_status=0
canary_log="$("$out/race_canary" 2>&1)" || canary_status=$?
if [ "$canary_status" -eq 0 ] || ! grep -q "WARNING: ThreadSanitizer: data race" <<<"$canary_log"; then
    echo "tsan: the race canary was NOT reported (exit $canary_status): ThreadSanitizer does not work here" >&2
    echo "$canary_log" >&2
    exit 1
fi
echo "== tsan: the race canary is reported (ThreadSanitizer works)"

reports=0
check_log() { # what, log
    if grep -q "ThreadSanitizer" "$2"; then
        echo "tsan: $1: THREADSANITIZER REPORT" >&2
        cat "$2" >&2
        reports=$((reports + 1))
    fi
}
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
for w in "${workers[@]}"; do
    echo "== tsan: c_tests/threads $w (8 host threads, $w worker threads per call)"
    status=0
    "$out/threads" "$w" >"$log" 2>&1 || status=$?
    sed 's/^/  /' "$log"
    check_log "c_tests/threads $w" "$log"
    if [ "$status" -ne 0 ] || ! grep -q "threads: all checks passed" "$log"; then
        echo "tsan: c_tests/threads $w FAILED (exit $status)" >&2
        reports=$((reports + 1))
    fi
done

echo "== tsan: Rust domain tests (cargo +nightly test ${build[*]} --test domains)"
# (tests/domains.rs's test that meshes all twelve shared cases with 1, 2, 4
# and 8 threads is left out: under ThreadSanitizer it takes far too long;
# two_four_and_eight_worker_threads_on_every_multi_domain_case runs its
# multi-domain part, where the domains share the worker threads, and
# one_domain_smooths_on_spare_threads_with_the_one_thread_mesh the threads
# a single domain's smoothing shares.)
for selection in "--test domains -- --skip one_two_four_and_eight_threads"; do
    status=0
    # shellcheck disable=SC2086
    cargo +nightly test "${build[@]}" $selection >"$log" 2>&1 || status=$?
    grep -E "^test |^test result|ThreadSanitizer" "$log" | sed 's/^/  /' || true
    check_log "cargo test $selection" "$log"
    if ! grep -qE "^test result: ok\. [1-9][0-9]* passed" "$log"; then
        echo "tsan: cargo test $selection ran no test" >&2
        reports=$((reports + 1))
    fi
    if [ "$status" -ne 0 ]; then
        echo "tsan: cargo test $selection FAILED (exit $status)" >&2
        tail -n 40 "$log" >&2
        reports=$((reports + 1))
    fi
done

if [ "$reports" -ne 0 ]; then
    echo "tsan: ${reports} run(s) with a ThreadSanitizer report or a failure"
    exit 1
fi
echo "tsan: no ThreadSanitizer report (c_tests/threads with ${workers[*]} worker threads, 8 host threads; Rust domain tests)"
