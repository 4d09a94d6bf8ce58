#!/usr/bin/env bash
# CI for examples/firmware (called by .ci/run). Fails (non-zero) when any step fails.
#
# 1. installs what it needs: the Cortex-M rustup targets, nightly's rust-src (for the MIPS build),
#    QEMU unpacked into target/qemu and the instruction-counting plugin (tools/qemu/install.sh);
# 2. builds the board binary (NUCLEO-F411RE, feature `board`) and reports its flash/RAM, builds
#    the replay binaries (f32, I8F24) for Cortex-M4F, M3 and M0 (and, through replay.sh, for
#    MIPS32 4KEc with nightly -Zbuild-std=core), runs the firmware crate's host unit tests;
# 3. runs the host replay (`attitude replay --scalar S --mag-cal off`, from attitude-cli:
#    AhrsConfig::default(), as the firmware) and the QEMU replays on BROAD recordings and
#    compares their outputs byte for byte;
#    and, on the excerpt, the replays with the online magnetometer calibration (feature
#    mag-online-calibration) against the host replay's default (the calibration on);
# 4. checks the instructions per filter update against examples/firmware/budgets.txt.
#
# Recordings: ../shared/data/broad beside the checkout (override with ATTITUDE_SHARED=DIR);
# without it, the excerpt shipped in examples/firmware/data. FIRMWARE_QUICK=1 runs only the
# excerpt (a few seconds per replay).
set -euo pipefail
t0=$(date +%s)
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
fw="$repo/examples/firmware"
cd "$repo"
say() { printf '\n== firmware: %s (%ds)\n' "$*" "$(( $(date +%s) - t0 ))"; }

say "rustup targets"
targets=(thumbv7em-none-eabihf thumbv7m-none-eabi thumbv6m-none-eabi)
rustup target add "${targets[@]}"

say "nightly toolchain with rust-src (mipsel-unknown-none is tier 3: core is built from source)"
if ! rustup toolchain list | grep -q '^nightly'; then
    rustup toolchain install nightly --profile minimal
fi
rustup component add rust-src --toolchain nightly

say "QEMU and the instruction-count plugin"
export ATTITUDE_QEMU_DIR="$repo/target/qemu"
tools/qemu/install.sh "$ATTITUDE_QEMU_DIR"

say "board binary (thumbv7em-none-eabihf, --features board)"
(cd "$fw" && cargo build --release --target thumbv7em-none-eabihf --features board --bin board)
board="$fw/target/thumbv7em-none-eabihf/release/board"
size "$board"
size -A "$board" | awk '$1 ~ /^\.(vector_table|text|rodata|data|bss|uninit)$/ { print }'
flash=$(size -A "$board" | awk '$1 ~ /^\.(vector_table|text|rodata|data)$/ { s += $2 } END { print s }')
ram=$(size -A "$board" | awk '$1 ~ /^\.(data|bss|uninit)$/ { s += $2 } END { print s }')
echo "board: flash ${flash} B, static RAM ${ram} B (plus the stack)"

say "replay binaries"
for t in "${targets[@]}"; do
    (cd "$fw" && cargo build --release --target "$t" --bin replay-f32 --bin replay-i8f24)
done

say "firmware crate: fmt and clippy"
(cd "$fw" && cargo fmt --check)
(cd "$fw" && cargo clippy --release --target thumbv7em-none-eabihf --features board --bin board -- -D warnings)
(cd "$fw" && cargo clippy --release --target thumbv6m-none-eabi --bins --lib -- -D warnings)
(cd "$fw" && cargo clippy --release --target thumbv6m-none-eabi --bins --lib --features mag-online-calibration -- -D warnings)

say "firmware crate unit tests (host)"
(cd "$fw" && cargo test --lib)

say "host replay"
cargo build --release -p attitude-cli
host="$repo/target/release/attitude"

shared="${ATTITUDE_SHARED:-$repo/../shared}"
broad="$shared/data/broad"
declare -a runs=()
excerpt="$fw/data/broad02_rows10000-12999.csv.gz"
if [ "${FIRMWARE_QUICK:-0}" != 1 ] && [ -d "$broad" ]; then
    t02="$broad/02_undisturbed_slow_rotation_B.csv.gz"
    t16="$broad/16_undisturbed_fast_translation_B.csv.gz"
    t29="$broad/29_disturbed_stationary_magnet_B.csv.gz"
    # cpu scalar tag recording: every combination on trial 02, the headline ones on 16 and 29.
    runs+=("m4f f32 02 $t02" "m4f i8f24 02 $t02" "m3 f32 02 $t02" "m3 i8f24 02 $t02"
           "m0 f32 02 $t02" "m0 i8f24 02 $t02" "mips f32 02 $t02" "mips i8f24 02 $t02"
           "m4f f32 16 $t16" "m0 i8f24 16 $t16" "m4f f32 29 $t29" "m0 i8f24 29 $t29")
else
    echo "note: $broad not found (or FIRMWARE_QUICK=1): using the shipped excerpt only"
    for c in "m4f f32" "m4f i8f24" "m3 f32" "m3 i8f24" "m0 f32" "m0 i8f24" "mips f32" "mips i8f24"; do
        runs+=("$c ex $excerpt")
    done
fi

work="$repo/target/firmware-ci"
rm -rf "$work"; mkdir -p "$work"
passed=0; failed=0
declare -A host_done=()
for r in "${runs[@]}"; do
    read -r cpu scalar tag rec <<<"$r"
    hout="$work/host-$scalar-$tag.csv"
    if [ -z "${host_done[$scalar-$tag]:-}" ]; then
        "$host" replay --scalar "$scalar" --mag-cal off --out "$hout" "$rec"
        host_done[$scalar-$tag]=1
    fi
    say "QEMU replay: $cpu $scalar on $(basename "$rec")"
    fout="$work/fw-$cpu-$scalar-$tag.csv"
    count="$work/$cpu-$scalar-$tag.count"
    "$fw/replay.sh" "$rec" "$fout" --scalar "$scalar" --cpu "$cpu" --count "$count"
    cat "$count"
    if cmp "$hout" "$fout"; then
        echo "MATCH: $cpu $scalar $tag: $(($(wc -l < "$fout") - 1)) rows byte-identical to the host replay"
        passed=$((passed + 1))
    else
        echo "MISMATCH: $cpu $scalar $tag: QEMU output differs from the host replay (first difference above)"
        failed=$((failed + 1))
    fi
done

# The online magnetometer calibration (off in AhrsConfig::default(), on in the host replay's
# default): the replay binaries built with it (feature mag-online-calibration) against
# `attitude replay` without --mag-cal off, on the excerpt. Its learning runs on every block;
# the M0 run also checks that its stack fits the micro:bit's 16 KiB.
for c in "m4f f32" "m0 i8f24"; do
    read -r cpu scalar <<<"$c"
    say "QEMU replay with the online magnetometer calibration: $cpu $scalar on the excerpt"
    hout="$work/host-online-$scalar.csv"
    fout="$work/fw-online-$cpu-$scalar.csv"
    "$host" replay --scalar "$scalar" --out "$hout" "$excerpt"
    "$fw/replay.sh" "$excerpt" "$fout" --scalar "$scalar" --cpu "$cpu" --features mag-online-calibration
    if cmp "$hout" "$fout"; then
        echo "MATCH: $cpu $scalar online calibration: byte-identical to the host replay"
        passed=$((passed + 1))
    else
        echo "MISMATCH: $cpu $scalar online calibration: QEMU output differs from the host replay"
        failed=$((failed + 1))
    fi
done

say "instruction budgets"
budget_status=0
"$fw/check_budgets.sh" "$work"/*.count || budget_status=$?

say "done"
echo "firmware: $passed passed, $failed failed"
[ "$failed" -eq 0 ] && [ "$budget_status" -eq 0 ]
