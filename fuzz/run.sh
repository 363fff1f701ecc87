#!/usr/bin/env bash
# Runs every cargo-fuzz target of psmesh for a bounded time.
#
#   fuzz/run.sh [SECONDS]      (default 60 s per target)
#
# Needs the nightly toolchain and cargo-fuzz (`cargo install cargo-fuzz
# --locked`). Each target is built once (release, with debug assertions and
# overflow checks, so psmesh's own invariant check runs after every mesh and
# a broken invariant is a MeshError::Internal the target reports), then run
# with -max_total_time=SECONDS, -rss_limit_mb and -timeout; the corpus grows
# in fuzz/target/corpus/<target> (not committed), seeded from
# fuzz/corpus/<target> and, for json_reader, the shared geometry cases in
# ../shared/geometries, read in place. A finding (crash, panic, internal
# error, invalid mesh, timeout, out of memory) is written to
# fuzz/artifacts/<target>/; the script prints per target how long it ran
# and how many inputs it executed, and exits non-zero when any target found
# something. Environment: FUZZ_TARGETS (default: all), FUZZ_RSS_LIMIT_MB
# (2048), FUZZ_TIMEOUT (seconds per input, 20), FUZZ_TOOLCHAIN (nightly),
# FUZZ_SEED (libFuzzer's -seed; unset: a new seed each run; run-tests.sh
# sets 1, so that a run from a fresh corpus repeats the same inputs).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"

seconds="${1:-60}"
case "$seconds" in
    '' | *[!0-9]*) echo "fuzz/run.sh: SECONDS must be a whole number, not '$seconds'" >&2; exit 2 ;;
esac
toolchain="${FUZZ_TOOLCHAIN:-nightly}"
rss_limit_mb="${FUZZ_RSS_LIMIT_MB:-2048}"
timeout="${FUZZ_TIMEOUT:-20}"
targets="${FUZZ_TARGETS:-json_reader random_polygons}"
seed_flag=()
if [ -n "${FUZZ_SEED:-}" ]; then
    case "$FUZZ_SEED" in
        *[!0-9]*) echo "fuzz/run.sh: FUZZ_SEED must be a whole number, not '$FUZZ_SEED'" >&2; exit 2 ;;
    esac
    seed_flag=(-seed="$FUZZ_SEED")
fi
# Debug assertions and overflow checks on; no sanitizer: psmesh's core has
# no unsafe code (the FFI layer, the only unsafe, is not fuzzed here; the C
# drivers run under AddressSanitizer in tests/ffi_asan.rs), and without
# ASan every target runs about twice as many inputs.
build_flags=(--debug-assertions --sanitizer none)

if ! cargo "+$toolchain" --version >/dev/null 2>&1; then
    echo "fuzz/run.sh: the $toolchain toolchain is missing (cargo-fuzz needs nightly)" >&2
    exit 3
fi
if ! cargo "+$toolchain" fuzz --version >/dev/null 2>&1; then
    echo "fuzz/run.sh: cargo-fuzz is missing: cargo install cargo-fuzz --locked" >&2
    exit 3
fi

echo "== cargo +$toolchain fuzz build ${build_flags[*]}"
cargo "+$toolchain" fuzz build "${build_flags[@]}"

status=0
summary=()
for target in $targets; do
    work="target/corpus/$target"
    mkdir -p "$work" "artifacts/$target"
    corpora=("$work" "corpus/$target")
    extra=()
    if [ "$target" = json_reader ]; then
        [ -d ../../shared/geometries ] && corpora+=(../../shared/geometries)
        extra+=(-dict=json_reader.dict)
    fi
    log="target/fuzz-$target.log"
    echo "== $target: ${seconds} s (corpus ${corpora[*]})"
    started=$(date +%s.%N)
    rc=0
    cargo "+$toolchain" fuzz run "${build_flags[@]}" "$target" "${corpora[@]}" -- \
        -max_total_time="$seconds" -rss_limit_mb="$rss_limit_mb" -timeout="$timeout" \
        -print_final_stats=1 "${seed_flag[@]}" "${extra[@]}" >"$log" 2>&1 || rc=$?
    ended=$(date +%s.%N)
    wall=$(awk -v a="$started" -v b="$ended" 'BEGIN { printf "%.1f", b - a }')
    execs=$(sed -nE 's/^stat::number_of_executed_units: *([0-9]+).*/\1/p' "$log" | tail -n1)
    if [ -z "$execs" ]; then
        # A crash ends the run before the final stats: the last status line.
        execs=$(sed -nE 's/^#([0-9]+).*/\1/p' "$log" | tail -n1)
    fi
    corpus_size=$(find "$work" -type f | wc -l)
    if [ "$rc" -eq 0 ]; then
        verdict="no finding"
    else
        status=1
        artifact=$(sed -nE 's/.*Test unit written to (.*)$/\1/p' "$log" | tail -n1)
        verdict="FINDING (exit $rc): ${artifact:-see $PWD/$log}"
        grep -E "panicked at|^(internal error|mesh of)|ERROR: libFuzzer" -A4 "$log" | head -n 20 || true
    fi
    line="$target: ${wall} s wall, ${execs:-0} execs, corpus ${corpus_size} inputs: ${verdict}"
    echo "   $line"
    summary+=("$line")
done

echo "== fuzz summary"
for line in "${summary[@]}"; do
    echo "  $line"
done
exit "$status"
