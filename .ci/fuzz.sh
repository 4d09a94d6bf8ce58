#!/usr/bin/env bash
# Runs every cargo-fuzz target of fuzz/ for a bounded time (FUZZ_SECONDS each, default 30).
# A crash, a failed property or a build error fails the script (set -e; no `|| true`).
# Needs the nightly toolchain (`cargo +nightly`); installs cargo-fuzz from crates.io if missing.
# Fuzzed builds have overflow checks and debug assertions on (-O --debug-assertions plus the
# fuzz/Cargo.toml release profile). The seed corpus is fuzz/corpus/<target>/seed-*; new inputs
# found by a run stay in fuzz/corpus (git-ignored); a crashing input goes to fuzz/artifacts.
set -euo pipefail
cd "$(dirname "$0")/.."
secs="${FUZZ_SECONDS:-30}"
start=$(date +%s)

if ! cargo +nightly --version >/dev/null 2>&1; then
    echo "=== installing the nightly toolchain (cargo-fuzz needs -Z sanitizer flags)"
    rustup toolchain install nightly --profile minimal
fi
if ! cargo fuzz --version >/dev/null 2>&1; then
    echo "=== installing cargo-fuzz"
    cargo install cargo-fuzz --locked
fi
cargo fuzz --version

cd fuzz
echo "=== fuzz crate: fmt and clippy ($(( $(date +%s) - start )) s)"
cargo fmt --check
cargo clippy --all-targets -- -D warnings
echo "=== building the fuzz targets ($(( $(date +%s) - start )) s)"
cargo +nightly fuzz build -O --debug-assertions
targets=$(cargo +nightly fuzz list)
for t in $targets; do
    echo "=== fuzzing $t for ${secs} s ($(( $(date +%s) - start )) s)"
    mkdir -p "corpus/$t"
    # -max_total_time bounds the run; libFuzzer exits non-zero on a crash or a panic.
    cargo +nightly fuzz run -O --debug-assertions "$t" -- \
        -max_total_time="$secs" -rss_limit_mb=2048 -print_final_stats=1
done
echo "fuzz.sh: all targets ($(echo $targets | wc -w)) ran ${secs} s each without a failure in $(( $(date +%s) - start )) s"
