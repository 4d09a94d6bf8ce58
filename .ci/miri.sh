#!/usr/bin/env bash
# A reduced test set under Miri (nightly): the 32-bit fixed-point kernels and arithmetic on raw
# bit patterns (tests/scalar/properties.rs, few proptest cases; about 100 s). The crate has
# no `unsafe`; Miri checks the dependencies' unsafe code on these paths (nalgebra, fixed) and
# catches arithmetic overflow as UB-free panics with exact semantics.
#
# Not covered: anything that runs the f32/f64 `Real` implementation (the library's unit tests,
# the so3/filter/drift suites, whose metrics use f64), because `libm` evaluates `sqrt` with
# inline assembly on x86-64, which Miri does not support. Needs `rustup component add miri rust-src --toolchain nightly`.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
if ! cargo +nightly --version >/dev/null 2>&1; then
    rustup toolchain install nightly --profile minimal
fi
if ! cargo +nightly miri --version >/dev/null 2>&1; then
    echo "=== installing miri"
    rustup component add miri rust-src --toolchain nightly
fi
cargo +nightly miri setup
# isolation off: proptest reads PROPTEST_CASES and its regression files
export MIRIFLAGS="${MIRIFLAGS:--Zmiri-disable-isolation}"
export PROPTEST_CASES="${PROPTEST_CASES:-4}"
echo "=== miri: fixed-point kernels on raw bit patterns (PROPTEST_CASES=$PROPTEST_CASES)"
# The 64-bit formats are skipped: Miri's own f64 `sin` of large arguments (the oracle's, not the
# library's) is off by ~5e-12, i.e. ~1500 LSB of I16F48 (measured), so their 16-LSB checks
# cannot be judged under Miri; they run natively in `cargo test`.
cargo +nightly miri test --test scalar -- properties:: --skip edge_pairs_all_formats \
    --skip i16f48_raw_bits --skip i32f32_raw_bits
echo "miri.sh passed in $(( $(date +%s) - start )) s"
